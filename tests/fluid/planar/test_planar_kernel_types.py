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
    pair_list,
    search,
    segments,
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
    """A closed box with a moving wall, an obstacle (finite walls) and every effect
    (perpendicular walls: corner ghosts) under every wall-load estimate, and the brute-force
    reference search."""
    for load in PLANAR_WALL_PRESSURES:
        config = closed_box(10, effects=EVERY_EFFECT, wall_pressure=load)
        walls = end_walls(0.0, 1.0, moving_left=True) + config.walls[2:] + obstacle_walls("b", 0.4, 0.6, 0.4, 0.6)
        gas = {"rho": 1.0, "p": 1.0}
        blocks = [(0.0, 0.4, 0.0, 1.0), (0.6, 1.0, 0.0, 1.0), (0.4, 0.6, 0.0, 0.4), (0.4, 0.6, 0.6, 1.0)]
        blocks = tuple(GasBlock(*b, **gas) for b in blocks)
        solver = PlanarSolver(type(config)(**{**vars(config), "walls": walls, "blocks": blocks}))
        solver.advance(0.01, {"left": WallPath.linear(0.0, 0.01, 0.0, 0.001, 0.1, 0.1)})
        solver.wall_load("left")
        solver.diagnostics()
    x = np.linspace(0.0, 1.0, 8)
    search.brute_force_pairs(x, x.copy(), np.full(8, 0.2), 8, 8, 3.0, 0, np.zeros(2))


def test_every_planar_kernel_is_annotated_with_the_types_it_is_compiled_for():
    run_every_kernel()
    problems = []
    for module in (kernels, effect_kernels, search, pair_list, segments):
        for name, kernel in vars(module).items():
            if (
                not isinstance(kernel, numba.core.registry.CPUDispatcher)
                or kernel.py_func.__module__ != module.__name__
            ):
                continue
            declared = dict(kernel.py_func.__annotations__)
            returned = declared.pop("return")
            if not kernel.signatures and name not in INNER:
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
