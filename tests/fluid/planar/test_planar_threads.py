"""Threads (PlanarConfig.threads > 1, fluid.planar.threads): the serial results to round-off, the
bands of the pair list writing into disjoint particles by colour, a restored state repeating bit
for bit, bad thread counts refused."""

import numba
import numpy as np
import pytest

from fluid import WallPath
from fluid.params import ConfigError
from fluid.planar import PlanarSolver
from fluid.planar.problems import closed_box, end_walls, noh, sod_channel

needs_two_threads = pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="numba has a single thread here")
FIELDS = ("x", "y", "u", "v", "rho", "e", "h")  # velocities relative to the largest speed


def piston_box(threads):
    """A closed box whose left wall moves in (ghosts, corners, wall loads), 40 x 40."""
    config = closed_box(40, threads=threads)
    walls = end_walls(0.0, 1.0, moving_left=True) + config.walls[2:]
    return PlanarSolver(type(config)(**{**vars(config), "walls": walls}))


PISTON = {"left": WallPath.linear(0.0, 0.02, 0.0, 0.004, 0.2, 0.2)}


def assert_equal_to_round_off(serial, threaded, rtol):
    assert threaded.steps == serial.steps
    a, b = serial.fields(), threaded.fields()
    speed = np.max(np.hypot(a["u"], a["v"]))
    for name in FIELDS:
        scale = speed if name in "uv" else np.max(np.abs(a[name]))
        assert np.max(np.abs(a[name] - b[name])) <= rtol * scale, name


@needs_two_threads
def test_one_right_hand_side_with_threads_is_the_serial_one_to_round_off():
    solvers = [PlanarSolver(*noh(80, threads=threads)) for threads in (1, 2)]
    for solver in solvers:
        solver.advance(0.1)
    state = solvers[0].save_state()
    rates = []
    for solver in solvers:
        solver.restore_state(state)
        solver._ws.pairs.valid = False  # each searches anew (the serial state holds one band)
        solver._particle_set()
        solver._rates()
        ws = solver._ws
        rates.append({k: getattr(ws, k)[: ws.n_real].copy() for k in ("rho", "ax", "ay", "dedt", "signal")})
    assert solvers[1]._ws.pairs.n_chunks >= 4  # both colours and several seams
    for name, serial in rates[0].items():
        assert np.max(np.abs(rates[1][name] - serial)) <= 1e-14 * np.max(np.abs(serial)), name


@needs_two_threads
@pytest.mark.parametrize(
    "make, t_end, walls",
    [
        (lambda threads: PlanarSolver(sod_channel(100, height_cells=40, threads=threads)), 0.02, None),
        (piston_box, 0.02, PISTON),
        (lambda threads: PlanarSolver(*noh(50, threads=threads)), 0.3, None),
    ],
    ids=["sod_channel", "piston_box", "noh"],
)
def test_threads_give_the_serial_results_to_round_off(make, t_end, walls):
    serial, threaded = make(1), make(2)
    for solver in (serial, threaded):
        solver.advance(t_end, walls)
    assert threaded._ws.pairs.n_chunks >= 2
    assert_equal_to_round_off(serial, threaded, 1e-12)  # measured: up to 4.2e-15
    for key, value in serial.diagnostics().items():
        if key.startswith("wall_work") or key.startswith("wall_impulse"):
            assert threaded.diagnostics()[key] == pytest.approx(value, rel=1e-10, abs=1e-14)


@needs_two_threads
def test_the_bands_of_one_colour_write_into_disjoint_particles():
    solver = piston_box(2)
    solver.advance(0.01, {"left": PISTON["left"]})
    pairs, n_real = solver._ws.pairs, solver._ws.n_real
    bounds = pairs.chunk_pairs[: pairs.n_chunks + 1]
    assert pairs.n_chunks >= 4
    for colour in (0, 1):
        seen = np.zeros(n_real, dtype=int)
        for c in range(colour, pairs.n_chunks, 2):
            i, j = pairs.i[bounds[c] : bounds[c + 1]], pairs.j[bounds[c] : bounds[c + 1]]
            written = np.unique(np.concatenate([i, j[j < n_real]]))
            seen[written] += 1
        assert seen.max() == 1, colour
    assert np.all(pairs.j[bounds[-1] : pairs.count] >= n_real)  # then the ghost pairs alone


@needs_two_threads
def test_a_restored_threaded_state_repeats_bit_for_bit():
    solver = PlanarSolver(*noh(40, threads=2))
    solver.advance(0.05)
    state = solver.save_state()
    solver.advance(0.1)
    first = solver.fields()
    solver.restore_state(state)
    solver.advance(0.1)
    for name, values in solver.fields().items():
        assert np.array_equal(values, first[name]), name


@pytest.mark.parametrize("threads", [0, -1, True, 2.0, numba.config.NUMBA_NUM_THREADS + 1])
def test_bad_thread_counts_are_refused(threads):
    with pytest.raises(ConfigError, match="threads"):
        PlanarSolver(sod_channel(50, threads=threads))
