"""The compiled kernels' two sources (fluid.compiled): the AOT module and numba's JIT agree bit for
bit, the signature table matches what the solver passes, and an AOT process never imports numba."""

import ast
import importlib
import json
import os
import subprocess
import sys
from pathlib import Path

import numba
import pytest

import fluid
from fluid import compiled

ROOT = Path(__file__).resolve().parents[2]
#: runs the solver in a fresh process: Sod, and a moving wall with every effect and the MLS load
RUN = r"""
import json, sys
from fluid import FluidConfig, GasRegion, SPHSolver, WallPath
import fluid
sod = SPHSolver(FluidConfig(regions=(GasRegion(-0.5, 0, 1, 0, 1), GasRegion(0, 0.5, 0.125, 0, 0.1)),
                            n_particles=300))
sod.advance(0.05)
every = {"artificial_viscosity": {}, "physical_viscosity": {"mu": 1e-3}, "wall_repulsion": {},
         "mirror_particles": {}, "variable_smoothing_length": {}, "heat_conduction": {"alpha_pressure": 0.5},
         "body_force": {}}
moving = SPHSolver(FluidConfig(regions=(GasRegion(0.0, 1.0, 1.0, 0.0, 1.0),), n_particles=150,
                               left_wall="moving", effects=every, wall_pressure="mls", density="continuity"))
moving.advance(0.02, left=WallPath.linear(0, 0.02, 0, 0.004, 0.2, 0.2))
out = {"source": fluid.compiled.SOURCE, "numba_imported": "numba" in sys.modules,
       "wall_pressure": moving.wall_pressure("left")}
for name, solver in (("sod", sod), ("moving", moving)):
    out[name] = {k: v.tolist() for k, v in solver.fields().items()}
print(json.dumps(out))
"""


def run_fresh(mode: str) -> dict:
    done = subprocess.run(
        [sys.executable, "-c", RUN],
        capture_output=True,
        text=True,
        check=True,
        env={**os.environ, compiled.MODE_ENV: mode},
        cwd=ROOT,
    )
    return json.loads(done.stdout.strip().splitlines()[-1])


@pytest.mark.slow
def test_the_aot_module_and_the_jit_give_the_same_results_bit_for_bit():
    aot, jit = run_fresh("aot"), run_fresh("jit")
    assert aot["source"] == "aot" and jit["source"] == "jit"
    for case in ("sod", "moving"):
        for field, values in aot[case].items():
            assert values == jit[case][field], (case, field)
    assert aot["wall_pressure"] == jit["wall_pressure"]


def test_a_process_on_the_aot_module_never_imports_numba():
    assert run_fresh("aot")["numba_imported"] is False


#: in a JIT process: run the solver over configurations that reach every entry point, then compare
#: what each entry point was compiled for with its declared signature
SIGNATURES = r"""
import json, sys
import numba, numpy as np
sys.path.insert(0, sys.argv[1])
import fluid
from fluid import compiled
from fluid_test_support import sod_config
every = {"artificial_viscosity": {}, "physical_viscosity": {"mu": 1e-3}, "wall_repulsion": {},
         "mirror_particles": {}, "variable_smoothing_length": {}, "heat_conduction": {"alpha_pressure": 0.5},
         "body_force": {}}
configs = [{}, {"effects": every}, {"density": "continuity"}, {"density": "normalised"}, {"kernel": "quartic"},
           {"integrator": "ssp_rk2"}, {"conservative_energy_step": False}, {"wall_pressure": "mls"},
           {"effects": {"mirror_particles": {}, "physical_viscosity": {}, "artificial_viscosity": {}}}]
for overrides in configs:
    solver = fluid.SPHSolver(sod_config(60, **overrides))
    solver.advance(0.01)
    solver.wall_pressure("left")
fluid.KERNELS["gaussian"].evaluate([0.1, 0.2], 1.0)
fluid.neighbours.PairList(16).build(np.linspace(0, 1, 8), np.full(8, 0.2), 8, 8, 1, 3.0, 0)
problems = []
for names in compiled.ENTRY_POINTS.values():
    for name, compact in names.items():
        seen = getattr(compiled, name).signatures
        declared = numba.core.sigutils.normalize_signature(compiled.numba_signature(compact))[0]
        if not seen:
            problems.append(f"{name}: never called from Python by these runs")
        problems += [f"{name}: called with {s}, declared {declared}" for s in seen if tuple(s) != tuple(declared)]
print(json.dumps({"source": compiled.SOURCE, "problems": problems}))
"""


@pytest.mark.slow
def test_every_entry_point_is_declared_with_the_types_the_solver_passes():
    done = subprocess.run(
        [sys.executable, "-c", SIGNATURES, str(Path(__file__).parent)],
        capture_output=True,
        text=True,
        check=True,
        env={**os.environ, compiled.MODE_ENV: "jit"},
        cwd=ROOT,
    )
    result = json.loads(done.stdout.strip().splitlines()[-1])
    assert result["source"] == "jit" and result["problems"] == []


def test_numba_signature_expands_the_compact_form():
    assert compiled.numba_signature("(f, i)(F, i)") == "Tuple((float64, int64))(float64[::1], int64)"
    assert compiled.numba_signature("v(F2, B, b)") == "void(float64[:, ::1], boolean[::1], boolean)"


def test_an_unknown_kernel_mode_is_refused_naming_the_variable_and_the_choices():
    done = subprocess.run(
        [sys.executable, "-c", "import fluid"],
        capture_output=True,
        text=True,
        env={**os.environ, compiled.MODE_ENV: "fast"},
        cwd=ROOT,
    )
    assert done.returncode != 0
    assert "FSI_FMI_KERNELS = 'fast': allowed are auto, jit, aot" in done.stderr


def test_the_module_name_follows_the_sources():
    digest = compiled.source_hash()
    assert compiled.module_path(digest).name.startswith(compiled.module_name(digest))
    assert compiled.module_name(digest) != compiled.module_name("0" * 64)


def test_the_moved_functions_are_still_found_under_their_old_modules():
    from fluid.conservative_step import keep_stage
    from fluid.integrators import rk_stage
    from fluid.kernels import kernel_w_dw
    from fluid.neighbours import build_pairs

    assert all(
        isinstance(f, numba.core.registry.CPUDispatcher) for f in (keep_stage, rk_stage, kernel_w_dw, build_pairs)
    )
    with pytest.raises(AttributeError, match="has no attribute 'no_such_kernel'"):
        fluid.neighbours.no_such_kernel  # noqa: B018


#: the Python annotation of each compact type of compiled.ENTRY_POINTS (numba ignores the
#: annotations; mypy reads them through numba's typed Dispatcher)
ANNOTATIONS = {
    "F": "FloatArray",
    "F2": "FloatArray",
    "I": "IntArray",
    "I2": "IntArray",
    "B": "BoolArray",
    "f": "float",
    "i": "int",
    "b": "bool",
    "v": "None",
}


def _compact_parts(compact: str) -> tuple[list[str], list[str]]:
    if compact.startswith("("):
        close = compact.index(")")
        results, arguments = compact[1:close].split(","), compact[close + 2 : -1]
    else:
        head, _, tail = compact.partition("(")
        results, arguments = [head], tail[:-1]
    return [r.strip() for r in results], [a.strip() for a in arguments.split(",") if a.strip()]


@pytest.mark.parametrize("module, name", [(m, n) for m, names in compiled.ENTRY_POINTS.items() for n in names])
def test_every_entry_point_is_annotated_with_its_declared_signature(module, name):
    function = getattr(importlib.import_module(f"fluid.{module}"), name).py_func
    results, arguments = _compact_parts(compiled.ENTRY_POINTS[module][name])
    annotations = dict(function.__annotations__)
    returned = annotations.pop("return")
    assert list(annotations.values()) == [ANNOTATIONS[a] for a in arguments]
    expected = [ANNOTATIONS[r] for r in results]
    assert returned == (expected[0] if len(expected) == 1 else f"tuple[{', '.join(expected)}]")


def test_the_type_checker_sees_every_entry_point_and_nothing_else():
    tree = ast.parse(Path(compiled.__file__).read_text())
    guarded = [
        node
        for node in tree.body
        if isinstance(node, ast.If) and isinstance(node.test, ast.Name) and node.test.id == "TYPE_CHECKING"
    ]
    seen = {
        (imp.module, alias.name)
        for block in guarded
        for imp in block.body
        if isinstance(imp, ast.ImportFrom)
        for alias in imp.names
    }
    assert seen == {(m, n) for m, names in compiled.ENTRY_POINTS.items() for n in names}
