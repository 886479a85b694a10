"""The compiled functions the solver calls from Python, and where their machine code comes from.

The kernels are written once, as numba ``@njit(cache=True)`` functions in the kernel modules of
:data:`KERNEL_MODULES`.  Their machine code comes from one of two places:

- an ahead-of-time (AOT) extension module, built by numba's ``pycc`` from those same functions
  with the signatures of :data:`ENTRY_POINTS` (the functions a Python-level module calls; the
  kernels they call are compiled into them).  Importing it needs neither numba nor LLVM, so a
  fresh process goes from ``import fluid`` to its first step without the ~0.5 s of CPU that
  importing numba costs and the ~0.6 s of loading some thirty kernels from numba's cache
  (docs/measurements/fluid.md, "Cold start");
- numba's just-in-time compiler with its disk cache, the fallback.

Both compile the same Python source through the same numba pipeline with the same options
(error model per function), for this machine's CPU: their results are the same bit for bit
(tested).  ``FSI_FMI_KERNELS`` chooses:

- ``auto`` (default): the AOT module built for these sources, this numba, numpy and Python and
  this CPU; if there is none, it is built once (a subprocess, under a file lock, like a first
  JIT compilation: tens of seconds) and used; if it cannot be built (no C compiler), the JIT.
- ``jit``: numba's JIT only (while editing kernels: the JIT recompiles only what changed).
- ``aot``: the AOT module (built if needed), or an error saying why there is none.

The AOT module lives in the kernel cache, :func:`kernel_cache_dir`; ``python -m fluid.aot_build``
builds it (if needed) and prints where it is.

The parallel kernels (:mod:`fluid.parallel_kernels`, :mod:`fluid.parallel_pairs`,
:mod:`fluid.parallel_conservative`; ``FluidConfig.threads > 1``) are always numba's JIT: pycc
compiles no parallel loops.
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib
import importlib.machinery
import importlib.util
import os
import platform
import subprocess
import sys
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING, Any, Callable, Iterator

MODE_ENV = "FSI_FMI_KERNELS"
DIR_ENV = "FSI_FMI_KERNEL_DIR"
MODES = ("auto", "jit", "aot")
PACKAGE_DIR = Path(__file__).resolve().parent

#: the modules whose numba functions make up the kernels (every one's source is hashed)
KERNEL_MODULES = (
    "kernel_functions",
    "neighbour_kernels",
    "verlet_kernels",
    "core_kernels",
    "step_kernels",
    "effect_kernels",
    "conservative_kernels",
    "stage_kernels",
)

# Types of the signatures below: F / I / B contiguous 1-D float64 / int64 / bool arrays, F2 / I2
# their 2-D forms, f / i / b the scalars.
_TYPES = {
    "F": "float64[::1]",
    "I": "int64[::1]",
    "B": "boolean[::1]",
    "F2": "float64[:, ::1]",
    "I2": "int64[:, ::1]",
    "f": "float64",
    "i": "int64",
    "b": "boolean",
    "v": "void",
}

#: every compiled function a Python-level module calls: module -> {name: "result(arguments)"}
ENTRY_POINTS = {
    "kernel_functions": {
        "kernel_values": "v(i, F, F, i, F, F)",
    },
    "neighbour_kernels": {
        "sort_by_position": "I(F, i, f)",
        "build_pairs": "i(F, F, i, i, i, f, i, I, I, F, F, F)",
    },
    "verlet_kernels": {
        "count_ranges": "i(F, F, I, i, f, I, I, I, I)",
        "pairs_from_kept_ranges": "(b, i)(F, F, I, b, I, I, I, I, i, i, i, f, i, I, I, F, F, F)",
    },
    "core_kernels": {
        "copy_to_ghosts": "v(F, I, i, i)",
        "summation_density": "v(F, F, F, I, i, i, i, i, I, I, F, i)",
        "shepard_normalise": "v(F, F, F, I, i, i, i, i, I, I, F, i, F)",
        "continuity_rate": "v(F, F, F, i, I, I, F, i)",
        "equation_of_state": "v(F, F, f, I, i, i, F, F, F, F)",
        "pressure_force": "v(F, F, F, F, F, f, i, I, I, F, i, I, F, F, F, F)",
        "pressure_and_artificial_viscosity": (
            "v(F, F, F, F, F, F, F, F, F, f, i, I, I, F, F, i, i, f, f, f, I, F, F, F, F)"
        ),
    },
    "step_kernels": {
        "largest": "f(F, i)",
        "time_step": "(f, i, i)(F, F, F, b, F, F, i, f, f, f)",
        "cfl_step": "f(F, F, i, f)",
        "nearest_to_wall": "(i, f, f)(F, F, i, f, i)",
        "rk_stage": "i(f, f, i, F, F, F, F, F, F, F, F, F, F, F, b, b, f, F, F, F, F, b, b)",
    },
    "effect_kernels": {
        "artificial_viscosity": "v(F, F, F, F, F, F, F, F, i, I, I, F, F, i, i, f, f, f, I, F, F, F, F)",
        "strain_rate": "v(F, F, F, F, i, I, I, F, i, I, i)",
        "viscous_stress": "v(F, F, F, F, F, F, F, F, f, i, I, I, F, i, I, F, F, F, F)",
        "wall_repulsion": "v(F, F, F, F, F, F, i, F, F, B, F, f, f, f, F, F)",
        "make_mirror_ghosts": "i(F, F, F, F, F, F, i, F, F, B, f, I, I)",
        "variable_smoothing_length": "v(F, F, F, F, i, i, f)",
        "wall_interpolation": "f(F, F, F, F, F, i, f, i, f, b)",
        "artificial_conduction": "v(F, F, F, F, F, F, F, F, i, I, I, F, F, i, f, f)",
        "body_force": "v(F, F, F, i, f)",
        "ghost_pressure_push": "(f, f)(F, F, F, i, I, I, F, i, I, i)",
    },
    "conservative_kernels": {
        "keep_stage": "v(i, F, I, I, i, i, F2, I2, I2, I, b, i, I, I, F, F, I2, I2, F2, F2)",
        "conserve_step": "i(F, F, F, F2, F2, I, I2, I2, F2, F2, I, I, F, F, i, I2, I2, I, F, F, F)",
    },
    "stage_kernels": {
        "particle_set_and_pressure": (
            "(i, i)(b, f, F, F, F, F, F, F, F, F, i, F, F, B, I, I, I, b, I, I, I, I, i, f, i, "
            "I, I, F, F, F, f, F, F, F, F, F, F, f, f, f, f, F, F, F, F)"
        ),
    },
}


def numba_signature(compact: str) -> str:
    """``"(f, i)(F, i)"`` -> ``"Tuple((float64, int64))(float64[::1], int64)"``."""

    def types(text: str) -> list[str]:
        return [_TYPES[t.strip()] for t in text.split(",") if t.strip()]

    if compact.startswith("("):  # a tuple result
        close = compact.index(")")
        result, arguments = f"Tuple(({', '.join(types(compact[1:close]))}))", compact[close + 1 :]
    else:
        head, _, tail = compact.partition("(")
        result, arguments = _TYPES[head], "(" + tail
    return f"{result}({', '.join(types(arguments[1:-1]))})"


def _mode() -> str:
    mode = os.environ.get(MODE_ENV, "auto")
    if mode not in MODES:
        raise ValueError(f"{MODE_ENV} = {mode!r}: allowed are {', '.join(MODES)}")
    return mode


def kernel_cache_dir() -> Path:
    """Where the AOT module is built: ``$FSI_FMI_KERNEL_DIR``; else beside numba's cache
    (``$NUMBA_CACHE_DIR/fsi_fmi_fluid`` when that is set, else ``fluid/__pycache__`` when
    writable); else ``${XDG_CACHE_HOME:-~/.cache}/fsi-fmi/kernels``."""
    configured = os.environ.get(DIR_ENV)
    if configured:
        return Path(configured).expanduser()
    numba_cache = os.environ.get("NUMBA_CACHE_DIR")
    if numba_cache:
        return Path(numba_cache).expanduser() / "fsi_fmi_fluid"
    here = PACKAGE_DIR / "__pycache__"
    if os.access(here if here.is_dir() else PACKAGE_DIR, os.W_OK):
        return here
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "fsi-fmi" / "kernels"


def _version_file(package: str) -> bytes:
    """A package's ``_version.py`` (its version), read without importing the package: numba's
    import alone costs 0.5 s, importlib.metadata 25 ms."""
    spec = importlib.util.find_spec(package)
    if spec is None or not spec.origin:
        return b"none"
    return (Path(spec.origin).parent / "_version.py").read_bytes()


def _cpu_identity() -> str:
    """This CPU's model and instruction-set flags: the AOT code is compiled for the host CPU."""
    with contextlib.suppress(OSError):
        lines = Path("/proc/cpuinfo").read_text().splitlines()
        wanted = [line for line in lines if line.startswith(("model name", "flags"))][:2]
        if wanted:
            return "\n".join(wanted)
    return f"{platform.machine()} {platform.processor()}"


def source_hash() -> str:
    """SHA-256 over everything the AOT module is made of: the sources of the kernel modules, of
    this module (the signatures), of the builder and of the constants the kernels import; the
    numba, llvmlite and numpy versions, the Python version and the CPU."""
    digest = hashlib.sha256()
    for name in (*KERNEL_MODULES, "compiled", "aot_build", "kernels", "neighbours"):
        digest.update(name.encode() + b"\0" + (PACKAGE_DIR / f"{name}.py").read_bytes())
    import numpy

    for part in (
        _version_file("numba"),
        _version_file("llvmlite"),
        numpy.__version__.encode(),
        sys.version.encode(),
        _cpu_identity().encode(),
    ):
        digest.update(part + b"\0")
    return digest.hexdigest()


def module_name(digest: str) -> str:
    return f"fluid_kernels_{digest[:16]}"


def module_path(digest: str) -> Path:
    return kernel_cache_dir() / (module_name(digest) + importlib.machinery.EXTENSION_SUFFIXES[0])


def _import_extension(name: str, path: Path) -> ModuleType:
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise ImportError(f"{path} is not an extension module this Python can load")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


class AotUnavailable(RuntimeError):
    """The AOT module cannot be built or loaded here (the message says why)."""


def ensure_aot_module(build: bool = True) -> ModuleType:
    """The AOT module for the current sources, built first (under a lock) if needed."""
    digest = source_hash()
    path = module_path(digest)
    if not path.is_file():
        if not build:
            raise AotUnavailable(f"no AOT kernel module at {path}")
        if not Path(sys.executable or "-").name.startswith("python"):
            raise AotUnavailable(
                f"no AOT kernel module at {path}, and this process "
                f"({sys.executable!r}) is not a Python interpreter to build it"
            )
        path.parent.mkdir(parents=True, exist_ok=True)
        python_path = os.pathsep.join(filter(None, (str(PACKAGE_DIR.parent), os.environ.get("PYTHONPATH"))))
        with _locked(path.parent / "build.lock"):
            if not path.is_file():  # another process may have built it meanwhile
                print(f"fluid: compiling the kernels once, into {path} (~30 s)", file=sys.stderr, flush=True)
                done = subprocess.run(
                    [sys.executable, "-m", "fluid.aot_build", str(path)],
                    capture_output=True,
                    text=True,
                    env={**os.environ, MODE_ENV: "jit", "PYTHONPATH": python_path},
                )
                if done.returncode != 0 or not path.is_file():
                    tail = "\n".join((done.stderr or done.stdout).strip().splitlines()[-12:])
                    raise AotUnavailable(
                        f"building the AOT kernel module {path} failed (status {done.returncode}):\n{tail}"
                    )
    return _import_extension(module_name(digest), path)


@contextlib.contextmanager
def _locked(lock_path: Path) -> Iterator[None]:
    import fcntl

    with open(lock_path, "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)


def _jit_functions() -> dict[str, Callable[..., Any]]:
    functions = {}
    for module, names in ENTRY_POINTS.items():
        source = importlib.import_module(f"{__package__}.{module}")
        functions.update({name: getattr(source, name) for name in names})
    return functions


def _load() -> tuple[dict[str, Callable[..., Any]], str]:
    """``({name: function}, source)``: source is ``"aot"`` or ``"jit"``."""
    mode = _mode()
    if mode != "jit":
        try:
            module = ensure_aot_module()
            return {name: getattr(module, name) for names in ENTRY_POINTS.values() for name in names}, "aot"
        except (AotUnavailable, ImportError, OSError) as exc:
            if mode == "aot":
                raise AotUnavailable(f"{MODE_ENV}=aot: {exc}") from exc
            import warnings

            warnings.warn(f"fluid: using numba's JIT kernels ({exc})", RuntimeWarning, stacklevel=2)
    return _jit_functions(), "jit"


_FUNCTIONS, SOURCE = _load()
globals().update(_FUNCTIONS)

if TYPE_CHECKING:  # the names bound above from _load(), with the kernels' own signatures
    from .conservative_kernels import conserve_step as conserve_step
    from .conservative_kernels import keep_stage as keep_stage
    from .core_kernels import continuity_rate as continuity_rate
    from .core_kernels import copy_to_ghosts as copy_to_ghosts
    from .core_kernels import equation_of_state as equation_of_state
    from .core_kernels import pressure_and_artificial_viscosity as pressure_and_artificial_viscosity
    from .core_kernels import pressure_force as pressure_force
    from .core_kernels import shepard_normalise as shepard_normalise
    from .core_kernels import summation_density as summation_density
    from .effect_kernels import artificial_conduction as artificial_conduction
    from .effect_kernels import artificial_viscosity as artificial_viscosity
    from .effect_kernels import body_force as body_force
    from .effect_kernels import ghost_pressure_push as ghost_pressure_push
    from .effect_kernels import make_mirror_ghosts as make_mirror_ghosts
    from .effect_kernels import strain_rate as strain_rate
    from .effect_kernels import variable_smoothing_length as variable_smoothing_length
    from .effect_kernels import viscous_stress as viscous_stress
    from .effect_kernels import wall_interpolation as wall_interpolation
    from .effect_kernels import wall_repulsion as wall_repulsion
    from .kernel_functions import kernel_values as kernel_values
    from .neighbour_kernels import build_pairs as build_pairs
    from .neighbour_kernels import sort_by_position as sort_by_position
    from .stage_kernels import particle_set_and_pressure as particle_set_and_pressure
    from .step_kernels import cfl_step as cfl_step
    from .step_kernels import largest as largest
    from .step_kernels import nearest_to_wall as nearest_to_wall
    from .step_kernels import rk_stage as rk_stage
    from .step_kernels import time_step as time_step
    from .verlet_kernels import count_ranges as count_ranges
    from .verlet_kernels import pairs_from_kept_ranges as pairs_from_kept_ranges
