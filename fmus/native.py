"""Compiling the FMUs' C code with the system C compiler against the FMI 2.0 and 3.0 headers that fmpy ships."""

from __future__ import annotations

import os
import platform
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Mapping, Sequence


def fmi2_headers_dir() -> Path:
    """fmpy's ``c-code`` folder: ``fmi2Functions.h``, ``fmi2FunctionTypes.h``, ``fmi2TypesPlatform.h``."""
    import fmpy

    headers = Path(fmpy.__file__).parent / "c-code"
    if not (headers / "fmi2Functions.h").is_file():
        raise FileNotFoundError(f"fmpy at {Path(fmpy.__file__).parent} ships no c-code/fmi2Functions.h")
    return headers


def fmi2_header_files() -> list[Path]:
    return sorted(fmi2_headers_dir().glob("fmi2*.h"))


def fmi3_header_files() -> list[Path]:
    """fmpy's FMI 3.0 headers (``fmi3Functions.h``, ``fmi3FunctionTypes.h``, ``fmi3PlatformTypes.h``)."""
    return sorted(fmi2_headers_dir().glob("fmi3*.h"))


def fmi_platform() -> str:
    """The FMI 2.0 binaries folder for this machine; only Linux x86-64 is built here."""
    if sys.platform.startswith("linux") and platform.machine() in ("x86_64", "AMD64"):
        return "linux64"
    raise RuntimeError(
        f"building the FMUs' C code is supported on Linux x86-64 only, not {sys.platform}/{platform.machine()}"
    )


def fmi3_platform() -> str:
    """The FMI 3.0 binaries folder for this machine (a platform tuple)."""
    return {"linux64": "x86_64-linux"}[fmi_platform()]


def c_compiler() -> str:
    compiler = os.environ.get("CC") or shutil.which("gcc") or shutil.which("cc")
    if compiler is None:
        raise RuntimeError("no C compiler found: install gcc (Debian: apt-get install gcc) or set CC")
    return compiler


#: ``FSI_FMI_SANITIZE=address`` compiles the FMUs' C code with AddressSanitizer (see :func:`sanitizer`)
SANITIZE_ENV = "FSI_FMI_SANITIZE"
_SANITIZER_FLAGS = {"address": ("-fsanitize=address", "-fno-omit-frame-pointer", "-g")}


def sanitizer() -> str:
    """The sanitizer the C code is built with: ``""`` (none) or ``"address"`` (``$FSI_FMI_SANITIZE``).

    An AddressSanitizer build needs the ASan runtime loaded first in the host process; for a
    Python host: ``LD_PRELOAD=$(gcc -print-file-name=libasan.so) ASAN_OPTIONS=detect_leaks=0``
    (``benchmarks/fmus/asan_check.py`` runs the FMU and master tests so).
    """
    name = os.environ.get(SANITIZE_ENV, "").strip()
    if name and name not in _SANITIZER_FLAGS:
        raise RuntimeError(
            f"{SANITIZE_ENV} = {name!r} is not allowed: allowed values are {', '.join(_SANITIZER_FLAGS)} or empty"
        )
    return name


def compiler_identity() -> str:
    """First line of ``$CC --version`` (and the sanitizer, if any): part of the content hash, so a
    new compiler or a sanitizer build rebuilds."""
    compiler = c_compiler()
    out = subprocess.run([compiler, "--version"], capture_output=True, text=True, check=True).stdout
    name = sanitizer()
    return f"{compiler}: {out.splitlines()[0] if out else ''}" + (f" -fsanitize={name}" if name else "")


def compile_shared_library(sources: Mapping[str, bytes], main: str, libraries: Sequence[str] = ()) -> bytes:
    """Compile the C file ``main`` of ``sources`` (file name -> content, headers included) into a
    shared library and return its bytes.

    The sources are written to a fresh folder whose path is mapped away (``-ffile-prefix-map``)
    and no debug information is emitted, so the same sources and compiler give the same bytes
    (a sanitizer build, :func:`sanitizer`, adds its instrumentation and debug information).
    """
    with tempfile.TemporaryDirectory(prefix="fsi_fmu_cc_") as tmp:
        work = Path(tmp)
        for name, content in sources.items():
            (work / name).write_bytes(content)
        output = work / "out.so"
        command = [
            c_compiler(),
            "-std=c99",
            "-O2",
            "-fPIC",
            "-shared",
            "-Wall",
            "-Wextra",
            "-D_POSIX_C_SOURCE=200809L",
            f"-ffile-prefix-map={work}=.",
            "-I",
            str(work),
            "-I",
            str(fmi2_headers_dir()),
            *_SANITIZER_FLAGS.get(sanitizer(), ()),
            str(work / main),
            "-o",
            str(output),
            "-lm",
            *[f"-l{lib}" for lib in libraries],
        ]
        result = subprocess.run(command, capture_output=True, text=True, cwd=work)
        if result.returncode != 0:
            raise RuntimeError(f"compiling {main} failed ({' '.join(command)}):\n{result.stderr}")
        return output.read_bytes()
