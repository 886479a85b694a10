"""The planar kernels' annotations (what mypy checks their calls against; numba ignores them) are
the types the solver compiles them for.  The kernels only other kernels call are compiled inside
their callers, whose typed bodies mypy checks those calls against."""

import numba
import numpy as np

from fluid import WallPath
from fluid.planar import (
    PLANAR_WALL_PRESSURES,
    GasBlock,
    PlanarSolver,
    effect_kernels,
    kernels,
    obstacle_walls,
    pair_filter,
    pair_kernels,
    pair_list,
    search,
    segments,
    threads,
)
from fluid.planar.problems import closed_box, end_walls

#: the annotation of each numba type the planar kernels take or return
SCALARS = {numba.float64: "float", numba.int64: "int", numba.boolean: "bool"}
ARRAYS = {numba.float64: "FloatArray", numba.int64: "IntArray", numba.int32: "Int32Array", numba.boolean: "BoolArray"}
EVERY_EFFECT = {
    "artificial_viscosity": {},
    "mirror_particles": {},
    "variable_smoothing_length": {},
    "wall_repulsion": {},
    "heat_conduction": {"alpha_pressure": 0.5},
    "body_force": {"gx": 0.5, "gy": -1.0},
}
#: the kernels called only from other kernels
INNER = {
    "add_wall_load",
    "_mirror",
    "_wrap",
    "_into_period",
    "_axis_cells",
    "_cell_index",
    "pair_kernel_values",
    "self_density",
    "density_in",
    "reset_rates",
    "pair_rates_in",
    "select_pairs",
    "rk_in",
    "is_finite",
    "tangent_coordinate",
    "nearest_image",
    "segment_distance",
    "inside_solid",
    "crosses",
    "hidden",
    "nearest_point",
    "_wall_gap",
}


def annotation(numba_type) -> str:
    if isinstance(numba_type, numba.types.Array):
        return ARRAYS[numba_type.dtype]
    if isinstance(numba_type, numba.types.BaseTuple):
        return f"tuple[{', '.join(annotation(t) for t in numba_type.types)}]"
    return "None" if numba_type == numba.void else SCALARS[numba_type]


def run_every_kernel() -> None:
    """A closed box with a moving wall and every effect (perpendicular walls: corner ghosts) under
    every wall-load estimate, once with an obstacle (finite walls), once with threads, and the
    brute-force reference search."""
    gas = {"rho": 1.0, "p": 1.0}
    around = [(0.0, 0.4, 0.0, 1.0), (0.6, 1.0, 0.0, 1.0), (0.4, 0.6, 0.0, 0.4), (0.4, 0.6, 0.6, 1.0)]
    runs = [(load, 1, False) for load in PLANAR_WALL_PRESSURES]
    runs += [("ghost_pressure", 1, True), ("ghost_pressure", 2, False)]
    for load, count, obstacle in runs:
        config = closed_box(10, effects=EVERY_EFFECT, wall_pressure=load, threads=count)
        walls = end_walls(0.0, 1.0, moving_left=True) + config.walls[2:]
        changes = {"walls": walls}
        if obstacle:
            changes["walls"] = walls + obstacle_walls("b", 0.4, 0.6, 0.4, 0.6)
            changes["blocks"] = tuple(GasBlock(*b, **gas) for b in around)
        solver = PlanarSolver(type(config)(**{**vars(config), **changes}))
        solver.advance(0.01, {"left": WallPath.linear(0.0, 0.01, 0.0, 0.001, 0.1, 0.1)})
        solver.wall_load("left")
        solver.diagnostics()
    x = np.linspace(0.0, 1.0, 8)
    search.brute_force_pairs(x, x.copy(), np.full(8, 0.2), 8, 8, 3.0, 0, np.zeros(2))


def test_every_planar_kernel_is_annotated_with_the_types_it_is_compiled_for():
    run_every_kernel()
    problems = []
    for module in (kernels, pair_kernels, effect_kernels, search, pair_filter, threads, pair_list, segments):
        for name, kernel in vars(module).items():
            if (
                not isinstance(kernel, numba.core.registry.CPUDispatcher)
                or kernel.py_func.__module__ != module.__name__
            ):
                continue
            if name in INNER:  # typed inside its callers (a constant argument is a literal there)
                continue
            declared = dict(kernel.py_func.__annotations__)
            returned = declared.pop("return")
            if not kernel.signatures:
                problems.append(f"{module.__name__}.{name}: never compiled by these runs")
            for signature in kernel.signatures:
                seen = [annotation(t) for t in signature]
                result = annotation(kernel.overloads[signature].signature.return_type)
                if seen != list(declared.values()) or result != returned:
                    problems.append(
                        f"{module.__name__}.{name}: compiled for {seen} -> {result}, "
                        f"annotated {list(declared.values())} -> {returned}"
                    )
    assert problems == []
