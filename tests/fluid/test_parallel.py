"""Threads (FluidConfig.threads > 1, fluid.parallel_kernels): the same results as the serial solver
to round-off, every chunk wider than the longest neighbour span, bad thread counts refused."""

import numba
import numpy as np
import pytest
from fluid_test_support import fig7_config, sod_config

from fluid import ConfigError, SPHSolver, WallPath

needs_two_threads = pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="numba has a single thread here")


#: how far a whole run with threads may be from the serial one, relative (measured: up to 1e-9)
RUN_RTOL = 1e-8


def run_both(config_of, t_end, path=None, **overrides):
    solvers = {}
    for threads in (1, 2):
        solver = SPHSolver(config_of(threads=threads, **overrides))
        solver.advance(t_end, left=path)
        solvers[threads] = solver
    return solvers[1], solvers[2]


def assert_equal_to_round_off(serial, threaded, rtol):
    assert threaded.steps == serial.steps
    a, b = serial.fields(), threaded.fields()
    for name in ("x", "rho", "u", "e", "h"):
        scale = np.max(np.abs(a[name]))
        assert np.max(np.abs(a[name] - b[name])) <= rtol * scale, name


@pytest.mark.slow
@needs_two_threads
def test_one_right_hand_side_with_threads_is_the_serial_one_to_round_off():
    # 2000 particles: 7 chunks of ~285, so both colours and the chunk seams are exercised
    solvers = [SPHSolver(sod_config(2000, threads=threads)) for threads in (1, 2)]
    for solver in solvers:
        solver.advance(0.02)  # the waves have formed: shock, contact, rarefaction
    state = solvers[0].save_state()
    rates = []
    for solver in solvers:
        solver.restore_state(state)
        solver._particle_set()
        solver._rates()
        ws = solver._ws
        rates.append({k: getattr(ws, k)[: ws.n_real].copy() for k in ("rho", "acc", "dedt", "signal")})
    assert solvers[1]._ws.pairs.chunk_ranks.size - 1 >= 5
    for name, serial in rates[0].items():
        scale = np.max(np.abs(serial))
        assert np.max(np.abs(rates[1][name] - serial)) <= 1e-14 * scale, name


@pytest.mark.slow
@needs_two_threads
@pytest.mark.parametrize("integrator", ["ssp_rk3", "ssp_rk2"])
def test_threads_give_the_serial_results_to_round_off(integrator):
    serial, threaded = run_both(lambda **kw: sod_config(2000, **kw), 0.02, integrator=integrator)
    # the differences of one stage's sums, carried through a few hundred steps and the shock
    assert_equal_to_round_off(serial, threaded, RUN_RTOL)


@pytest.mark.slow
@needs_two_threads
def test_threads_keep_the_conservative_step_exact_with_a_moving_wall():
    path = WallPath.hermite(0.0, 2e-4, 0.0, 4e-3, 0.0, 25.0)
    serial, threaded = run_both(lambda **kw: fig7_config(1500, left_wall="moving", **kw), 2e-4, path)
    assert_equal_to_round_off(serial, threaded, RUN_RTOL)
    e0 = SPHSolver(fig7_config(1500, left_wall="moving")).diagnostics()["total_energy"]
    d = threaded.diagnostics()
    # the gas's energy change is the wall's work on it, to round-off (as without threads)
    assert abs(d["total_energy"] - e0 - d["wall_work_left"]) < 1e-12 * e0
    assert d["wall_pressure_work_left"] == pytest.approx(serial.diagnostics()["wall_pressure_work_left"], rel=RUN_RTOL)


@needs_two_threads
def test_every_chunk_is_wider_than_the_longest_neighbour_span():
    solver = SPHSolver(sod_config(3000, threads=2))
    solver.advance(0.005)
    pairs = solver._ws.pairs
    assert np.all(np.diff(pairs.chunk_ranks) > pairs.span.max())
    assert pairs.chunk_ranks[0] == 0 and pairs.chunk_ranks[-1] == 3000
    assert np.all(np.diff(pairs.chunk_pairs) >= 0) and pairs.chunk_pairs[-1] <= pairs.count


@pytest.mark.parametrize("threads", [0, -2, 1.5, True])
def test_a_bad_thread_count_is_refused(threads):
    with pytest.raises(ConfigError, match=r"threads = .*: allowed is an integer in \[1, inf\)"):
        sod_config(100, threads=threads)


def test_more_threads_than_numba_has_are_refused_naming_the_limit():
    with pytest.raises(ConfigError, match=r"threads = .*NUMBA_NUM_THREADS"):
        SPHSolver(sod_config(100, threads=numba.config.NUMBA_NUM_THREADS + 1))
