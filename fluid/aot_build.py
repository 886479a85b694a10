"""Build the ahead-of-time kernel module of :mod:`fluid.compiled` (run as a subprocess).

Run:  python -m fluid.aot_build [PATH]   (PATH: the extension module's file, as
:func:`fluid.compiled.module_path` names it; without it: build the current one if needed and
print where it is)

numba's ``pycc`` compiles every function of :data:`fluid.compiled.ENTRY_POINTS` with its
signature, for the host CPU, into one extension module.  pycc compiles every export with one
set of options; the kernels declare their error model (``error_model="numpy"`` where a division
by zero may give inf instead of raising), so each export is compiled here with the options of
its own ``@njit`` (the JIT's): the same code either way.
"""

from __future__ import annotations

import importlib
import sys
import tempfile
from pathlib import Path
from typing import Any


def build(path: Path) -> Path:
    import numba.pycc.compiler as pycc_compiler
    from numba.core.compiler import Compiler
    from numba.pycc import CC

    from . import compiled

    error_models: dict[object, str] = {}
    cc = CC(path.name.split(".")[0])
    cc.target_cpu = "host"
    cc.verbose = False
    for module, names in compiled.ENTRY_POINTS.items():
        source = importlib.import_module(f"fluid.{module}")
        for name, compact in names.items():
            dispatcher = getattr(source, name)
            error_models[dispatcher.py_func] = dispatcher.targetoptions.get("error_model", "python")
            cc.export(name, compiled.numba_signature(compact))(dispatcher.py_func)
    original = pycc_compiler.compile_extra

    # numba's signature of compile_extra (pipeline_class included); numba leaves it unannotated
    def with_own_options(
        typingctx: Any,
        targetctx: Any,
        func: Any,
        args: Any,
        return_type: Any,
        flags: Any,
        locals: Any,
        library: Any = None,
        pipeline_class: Any = Compiler,
    ) -> Any:
        own = flags.copy()
        own.error_model = error_models[func]
        return original(
            typingctx,
            targetctx,
            func,
            args,
            return_type,
            own,
            locals=locals,
            library=library,
            pipeline_class=pipeline_class,
        )

    pycc_compiler.compile_extra = with_own_options
    try:
        with tempfile.TemporaryDirectory(dir=path.parent) as scratch:
            cc.output_dir = scratch
            cc.output_file = path.name
            cc.compile()
            built = Path(scratch) / path.name
            for stale in path.parent.glob("fluid_kernels_*"):  # earlier sources' modules
                if stale.name != path.name:
                    stale.unlink(missing_ok=True)
            built.replace(path)  # atomic: a concurrent import sees the whole file or none
    finally:
        pycc_compiler.compile_extra = original
    return path


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) > 1:
        print("usage: python -m fluid.aot_build [PATH]", file=sys.stderr)
        return 2
    if args:
        build(Path(args[0]))
        return 0
    from . import compiled

    digest = compiled.source_hash()
    compiled.ensure_aot_module()
    print(compiled.module_path(digest))
    return 0


if __name__ == "__main__":
    sys.exit(main())
