"""Building the project's FMUs, reproducibly and on demand.

Public API
----------
``build_python_fmu(script, out_dir, spec)``  a pythonfmu adapter -> FMU with a fixed model description
``build_structure_fmu(out_dir)``, ``build_fluid_fmu(out_dir)``, ``build_c_structure_fmu(out_dir)``,
``build_c_structure3_fmu(out_dir)`` (the same C model as an FMI 3.0 FMU)
``build_all(out_dir=None) -> {name: path}``   what ``cosim build-fmus`` runs
``ensure_fmu(name, build_dir=None) -> Path``  an up-to-date FMU, built only when its sources changed
``default_build_dir()``                       where FMUs go when no folder is given

Where FMUs go
-------------
1. ``$FSI_FMI_BUILD_DIR`` when set;
2. ``<checkout>/build/fmus/`` for a source checkout (editable install; ``build/`` is git-ignored),
   recognised by ``pyproject.toml`` beside the ``fmus`` package and a writable checkout;
3. otherwise (a regular install into site-packages) the user cache,
   ``${XDG_CACHE_HOME:-~/.cache}/fsi-fmi/fmus/``.

With ``FSI_FMI_SANITIZE=address`` the C code (the shim; the C structure FMUs: ``c_structure/model.h``
behind ``fmi2.c`` and ``fmi3.c``) is compiled with AddressSanitizer into ``fmus-address/`` beside
``fmus/`` (:func:`fmus.native.sanitizer`).

Up to date means: the FMU's GUID equals the one derived from the content hash of everything the
FMU is made of (:func:`content_hash`: the adapter or C source, the build code, the interface
tables, the shim, pythonfmu's version and files, fmpy's FMI headers, the C compiler's version).
The same sources give the same bytes: the model description carries no date, zip entries have
fixed timestamps and order, and the C code is compiled without debug information.
"""

from __future__ import annotations

import contextlib
import fcntl
import hashlib
import os
import shutil
import sys
import tempfile
import zipfile
from pathlib import Path
from typing import Callable, Iterator
from xml.etree import ElementTree as ET

from . import specs
from .archive import read_zip, write_reproducible_zip
from .c_header import render_c_header
from .interface import FmuSpec
from .model_description import check_against_spec, guid_for, render
from .model_description3 import render3
from .native import (
    compile_shared_library,
    compiler_identity,
    fmi2_header_files,
    fmi3_header_files,
    fmi3_platform,
    fmi_platform,
    sanitizer,
)

PACKAGE_DIR = Path(__file__).resolve().parent
BUILD_DIR_ENV = "FSI_FMI_BUILD_DIR"
FMU_NAMES = ("fsi_structure", "fsi_fluid", "fsi_planar_fluid", "c_structure", "c_structure3")

_BUILD_CODE = (
    "build.py",
    "archive.py",
    "native.py",
    "c_header.py",
    "model_description.py",
    "model_description3.py",
    "interface.py",
    *sorted(f"specs/{table.name}" for table in (PACKAGE_DIR / "specs").glob("*.py")),
)
_SHIM_SOURCE = "c_shim/pythonfmu_shim.c"
#: the C structure FMUs: their FMI layer (the main file) over the shared model core
_C_STRUCTURE_SOURCES = {"c_structure": "c_structure/fmi2.c", "c_structure3": "c_structure/fmi3.c"}
_C_STRUCTURE_CORE = "c_structure/model.h"
_PYTHON_ADAPTERS = {
    "fsi_structure": ("structure_fmu.py", specs.STRUCTURE),
    "fsi_fluid": ("fluid_fmu.py", specs.FLUID),
    "fsi_planar_fluid": ("planar_fluid_fmu.py", specs.PLANAR_FLUID),
}
_ADAPTER_SUPPORT = ("adapter_support.py", "snapshots.py")


def default_build_dir() -> Path:
    """The folder FMUs are built into when none is given (see the module docstring)."""
    configured = os.environ.get(BUILD_DIR_ENV)
    if configured:
        return Path(configured).expanduser().resolve()
    folder = "fmus" + (f"-{sanitizer()}" if sanitizer() else "")  # a sanitizer build lives apart
    checkout = PACKAGE_DIR.parent
    if (checkout / "pyproject.toml").is_file() and os.access(checkout, os.W_OK):
        return checkout / "build" / folder
    cache = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return cache / "fsi-fmi" / folder


def _pythonfmu_files() -> list[Path]:
    import pythonfmu

    root = Path(pythonfmu.__file__).parent
    return sorted(root.glob("*.py")) + [root / "resources" / "binaries" / fmi_platform() / "libpythonfmu-export.so"]


def _hash_inputs(name: str) -> list[tuple[str, bytes]]:
    if name not in FMU_NAMES:
        raise ValueError(f"FMU name {name!r} is not known: allowed names are {', '.join(FMU_NAMES)}")
    own = list(_BUILD_CODE)
    if name in _C_STRUCTURE_SOURCES:
        own += [_C_STRUCTURE_SOURCES[name], _C_STRUCTURE_CORE]
    else:
        own += [_PYTHON_ADAPTERS[name][0], *_ADAPTER_SUPPORT, _SHIM_SOURCE]
    inputs = [(f"fmus/{rel}", (PACKAGE_DIR / rel).read_bytes()) for rel in own]
    headers = fmi3_header_files() if name == "c_structure3" else fmi2_header_files()
    inputs += [(f"fmpy/c-code/{h.name}", h.read_bytes()) for h in headers]
    if name not in _C_STRUCTURE_SOURCES:
        import pythonfmu

        inputs.append(("pythonfmu.__version__", pythonfmu.__version__.encode()))
        inputs += [(f"pythonfmu/{p.name}", p.read_bytes()) for p in _pythonfmu_files()]
    inputs.append(("compiler", compiler_identity().encode()))
    return inputs


def content_hash(name: str) -> str:
    """SHA-256 over everything FMU ``name`` is built from (file names and contents)."""
    digest = hashlib.sha256()
    for label, content in _hash_inputs(name):
        digest.update(label.encode() + b"\0" + len(content).to_bytes(8, "little") + content)
    return digest.hexdigest()


def _generation_tool() -> str:
    return "fsi-fmi fmus.build"


def build_python_fmu(script: Path, out_dir: Path, spec: FmuSpec, source_hash: str | None = None) -> Path:
    """Build the pythonfmu adapter ``script`` into ``out_dir/<spec.name>.fmu``.

    pythonfmu's builder is run as a library call on a copy of the script; its archive is then
    rewritten: the model description is replaced by :func:`fmus.model_description.render` of
    ``spec`` (after :func:`check_against_spec` confirmed that the adapter registered exactly the
    spec's variables), pythonfmu's binary moves to ``resources/pythonfmu-export.so`` and the
    compiled shim (``c_shim/pythonfmu_shim.c``) becomes the FMU's binary.

    Parameters
    ----------
    script
        Python file defining one ``Fmi2Slave`` subclass whose ``modelName`` is ``spec.name``.
    out_dir
        Destination folder (created).
    spec
        The FMU's interface table.
    source_hash
        Content hash the GUID is derived from; by default the hash of ``script`` and the build.
    """
    from pythonfmu import FmuBuilder

    script = Path(script).resolve()
    if not script.is_file():
        raise FileNotFoundError(f"script = {script}: no such file")
    if source_hash is None:
        source_hash = hashlib.sha256(script.read_bytes()).hexdigest()
    with tempfile.TemporaryDirectory(prefix="fsi_fmu_build_") as tmp:
        staged = Path(tmp) / "src" / script.name
        staged.parent.mkdir()
        shutil.copyfile(script, staged)
        with _isolated_import(script.stem):
            built = Path(FmuBuilder.build_FMU(staged, dest=Path(tmp) / "out"))
        entries = read_zip(built)
    check_against_spec(entries["modelDescription.xml"], spec)
    entries = install_shim(entries, spec.name)
    entries["modelDescription.xml"] = render(spec, guid_for(source_hash), _generation_tool())
    return write_reproducible_zip(Path(out_dir) / f"{spec.name}.fmu", entries)


def install_shim(entries: dict[str, bytes], model_identifier: str) -> dict[str, bytes]:
    """The entries of a pythonfmu FMU with the C shim as its binary and pythonfmu's binary moved to
    ``resources/pythonfmu-export.so`` (what :func:`build_python_fmu` ships)."""
    platform_dir = f"binaries/{fmi_platform()}"
    pythonfmu_binary = entries.get(f"{platform_dir}/{model_identifier}.so")
    if pythonfmu_binary is None:
        raise RuntimeError(
            f"pythonfmu built no {platform_dir}/{model_identifier}.so: is modelName {model_identifier!r}?"
        )
    # binaries for other platforms would run without the shim: leave them out rather than ship
    # an FMU that behaves differently there
    entries = {n: c for n, c in entries.items() if not n.startswith("binaries/")}
    entries["resources/pythonfmu-export.so"] = pythonfmu_binary
    shim_source = (PACKAGE_DIR / _SHIM_SOURCE).read_bytes()
    entries[f"{platform_dir}/{model_identifier}.so"] = compile_shared_library(
        {"pythonfmu_shim.c": shim_source}, "pythonfmu_shim.c", libraries=("dl",)
    )
    return entries


@contextlib.contextmanager
def _isolated_import(module_name: str) -> Iterator[None]:
    """pythonfmu's builder imports the script as a top-level module and prepends its folder to
    ``sys.path``; undo both so builds do not see each other's copies."""
    saved_path = list(sys.path)
    sys.modules.pop(module_name, None)
    try:
        yield
    finally:
        sys.path[:] = saved_path
        sys.modules.pop(module_name, None)


def build_structure_fmu(out_dir: Path) -> Path:
    """``fsi_structure.fmu``: :mod:`fmus.structure_fmu` (HHT-α, paper §4)."""
    return build_python_fmu(PACKAGE_DIR / "structure_fmu.py", out_dir, specs.STRUCTURE, content_hash("fsi_structure"))


def build_fluid_fmu(out_dir: Path) -> Path:
    """``fsi_fluid.fmu``: :mod:`fmus.fluid_fmu` (SPH, paper §2–3)."""
    return build_python_fmu(PACKAGE_DIR / "fluid_fmu.py", out_dir, specs.FLUID, content_hash("fsi_fluid"))


def build_planar_fluid_fmu(out_dir: Path) -> Path:
    """``fsi_planar_fluid.fmu``: :mod:`fmus.planar_fluid_fmu` (planar SPH, :mod:`fluid.planar`)."""
    return build_python_fmu(
        PACKAGE_DIR / "planar_fluid_fmu.py", out_dir, specs.PLANAR_FLUID, content_hash("fsi_planar_fluid")
    )


def build_c_structure_fmu(out_dir: Path) -> Path:
    """``c_structure.fmu``: ``c_structure/fmi2.c`` over ``c_structure/model.h``, compiled with the
    system C compiler."""
    return _build_c_structure(specs.C_STRUCTURE, out_dir, render, f"binaries/{fmi_platform()}")


def build_c_structure3_fmu(out_dir: Path) -> Path:
    """``c_structure3.fmu``: the same model through ``c_structure/fmi3.c``, an FMI 3.0 FMU."""
    return _build_c_structure(specs.C_STRUCTURE3, out_dir, render3, f"binaries/{fmi3_platform()}")


def _build_c_structure(
    spec: FmuSpec, out_dir: Path, render_description: Callable[[FmuSpec, str, str], bytes], binaries: str
) -> Path:
    guid = guid_for(content_hash(spec.name))
    main = Path(_C_STRUCTURE_SOURCES[spec.name]).name
    sources = {
        main: (PACKAGE_DIR / _C_STRUCTURE_SOURCES[spec.name]).read_bytes(),
        "model.h": (PACKAGE_DIR / _C_STRUCTURE_CORE).read_bytes(),
        "c_structure_model.h": render_c_header(spec, guid),
    }
    entries = {
        "modelDescription.xml": render_description(spec, guid, _generation_tool()),
        f"{binaries}/{spec.name}.so": compile_shared_library(sources, main),
    }
    # shipped like an exporter's source FMU would, for a reader who wants to see what runs
    entries.update({f"sources/{name}": content for name, content in sources.items()})
    return write_reproducible_zip(Path(out_dir) / f"{spec.name}.fmu", entries)


_BUILDERS = {
    "fsi_structure": build_structure_fmu,
    "fsi_fluid": build_fluid_fmu,
    "fsi_planar_fluid": build_planar_fluid_fmu,
    "c_structure": build_c_structure_fmu,
    "c_structure3": build_c_structure3_fmu,
}


def _fmu_guid(path: Path) -> str | None:
    try:
        with zipfile.ZipFile(path) as archive:
            return ET.fromstring(archive.read("modelDescription.xml")).get("guid")
    except (OSError, KeyError, zipfile.BadZipFile, ET.ParseError):
        return None


@contextlib.contextmanager
def _build_lock(build_dir: Path) -> Iterator[None]:
    """One builder at a time per folder (parallel workers may ask for the same FMU)."""
    build_dir.mkdir(parents=True, exist_ok=True)
    with open(build_dir / ".build.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)


def is_up_to_date(name: str, build_dir: Path | None = None) -> bool:
    """Whether ``build_dir/<name>.fmu`` exists and was built from the current sources."""
    path = Path(build_dir or default_build_dir()) / f"{name}.fmu"
    return path.is_file() and _fmu_guid(path) == guid_for(content_hash(name))


def ensure_fmu(name: str, build_dir: Path | None = None) -> Path:
    """Path of an up-to-date ``<name>.fmu``, building it when missing or outdated.

    Parameters
    ----------
    name
        One of :data:`FMU_NAMES`.
    build_dir
        Folder of the built FMUs; :func:`default_build_dir` when omitted.
    """
    if name not in FMU_NAMES:
        raise ValueError(f"FMU name {name!r} is not known: allowed names are {', '.join(FMU_NAMES)}")
    build_dir = Path(build_dir or default_build_dir())
    path = build_dir / f"{name}.fmu"
    expected = guid_for(content_hash(name))
    if path.is_file() and _fmu_guid(path) == expected:
        return path
    with _build_lock(build_dir):
        if not (path.is_file() and _fmu_guid(path) == expected):  # another process may have built it
            _BUILDERS[name](build_dir)
    return path


def build_all(out_dir: Path | None = None) -> dict[str, Path]:
    """Build every FMU into ``out_dir`` (default :func:`default_build_dir`), unconditionally."""
    out_dir = Path(out_dir or default_build_dir())
    with _build_lock(out_dir):
        return {name: _BUILDERS[name](out_dir) for name in FMU_NAMES}
