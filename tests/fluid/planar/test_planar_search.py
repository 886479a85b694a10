"""The planar pair list finds exactly the pairs of the O(N^2) reference, reused or searched."""

import numpy as np
import pytest

from fluid.kernels import KERNELS
from fluid.planar.effect_kernels import make_mirror_ghosts
from fluid.planar.pair_list import PlanarPairList
from fluid.planar.search import PERIOD_TOO_SHORT, _wrap, brute_force_pairs, candidate_pairs

PAIR_RULES = {"arithmetic": 0, "eq25": 1, "harmonic": 2}
SUPPORT = KERNELS["gaussian"].SUPPORT


def as_matrix(i, j, n_total):
    out = np.zeros((n_total, n_total), dtype=bool)
    out[i, j] = True
    out[j, i] = True
    return out


@pytest.mark.parametrize("period", [(0.0, 0.0), (0.0, 0.35), (0.5, 0.35)])
def test_candidates_are_the_pairs_within_the_larger_radius(period):
    rng = np.random.default_rng(3)
    n = 500
    x = rng.uniform(0.0, 0.5, n)
    y = rng.uniform(0.0, 0.35, n) + 0.35 * rng.integers(-1, 2, n)  # unwrapped positions
    h = rng.uniform(0.004, 0.04, n)  # a factor 10 between neighbours
    period = np.array(period)
    cand_i, cand_j = np.empty(4, dtype=np.int32), np.empty(4, dtype=np.int32)
    chunks = np.zeros(2, dtype=np.int64)
    needed, _ = candidate_pairs(x, y, h, n, 3.0, np.zeros(2), period, 0.5, 4 * n, cand_i, cand_j, chunks)
    assert needed < -16  # the arrays are too short: the search says how long they must be
    cand_i, cand_j = np.empty(-needed, dtype=np.int32), np.empty(-needed, dtype=np.int32)
    count, bands = candidate_pairs(x, y, h, n, 3.0, np.zeros(2), period, 0.5, 4 * n, cand_i, cand_j, chunks)
    assert bands == 1 and list(chunks) == [0, count]  # one chunk unless asked for more
    assert count == -needed
    dx = np.array([[_wrap(a - b, period[0]) for b in x] for a in x])
    dy = np.array([[_wrap(a - b, period[1]) for b in y] for a in y])
    within = np.hypot(dx, dy) < 3.0 * np.maximum.outer(h, h)
    np.fill_diagonal(within, False)
    assert np.array_equal(as_matrix(cand_i[:count], cand_j[:count], n), within)
    assert count == np.triu(within).sum()  # each pair once


def gas_with_walls(rng, n_real, periodic_y):
    """Real particles in [0, 0.5] x [0, 0.35] with walls at x = 0 and x = 0.5 and, unless
    periodic across, at y = 0 (corners with the end walls) and y = 0.35."""
    walls = [(0.0, 0.0, 1.0, 0.0, 0.0), (0.5, 0.0, -1.0, 0.0, 0.0)]
    corners = []
    if not periodic_y:
        walls += [(0.0, 0.0, 0.0, 1.0, 0.0), (0.0, 0.35, 0.0, -1.0, 0.0)]
        corners = [(0, 2), (0, 3), (1, 2), (1, 3)]
    capacity = 4 * n_real
    arrays = {k: np.zeros(n_real + capacity) for k in ("x", "y", "vx", "vy", "m", "e", "h", "rho")}
    arrays["x"][:n_real] = rng.uniform(0.001, 0.499, n_real)
    arrays["y"][:n_real] = rng.uniform(0.001, 0.349, n_real)
    arrays["h"][:n_real] = rng.uniform(0.004, 0.02, n_real)
    return arrays, np.array(walls), np.array(corners, dtype=np.int64).reshape(-1, 2), capacity


def make_ghosts(arrays, walls, corners, n_real, capacity):
    src, wall, wall2 = (np.zeros(capacity, dtype=np.int64) for _ in range(3))
    reach = SUPPORT * arrays["h"][:n_real].max()
    n_ghosts = make_mirror_ghosts(
        arrays["x"],
        arrays["y"],
        arrays["vx"],
        arrays["vy"],
        arrays["m"],
        arrays["e"],
        arrays["h"],
        arrays["rho"],
        n_real,
        walls,
        np.array([(-np.inf, np.inf, np.inf, np.nan, np.nan)] * len(walls)),  # whole walls
        np.zeros(2),
        corners,
        reach,
        src,
        wall,
        wall2,
    )
    assert 0 < n_ghosts <= capacity
    return n_ghosts, src


@pytest.mark.parametrize("rule", sorted(PAIR_RULES))
@pytest.mark.parametrize("periodic_y", [False, True])
def test_pair_list_matches_brute_force_with_ghosts_when_reused_and_searched_again(rule, periodic_y):
    rng = np.random.default_rng(5)
    n_real = 400
    arrays, walls, corners, capacity = gas_with_walls(rng, n_real, periodic_y)
    period = np.array([0.0, 0.35 if periodic_y else 0.0])
    pairs = PlanarPairList(n_real, 16)  # too small on purpose: it must grow
    for step, move in enumerate((0.0, 2e-4, 2e-4, 5e-3)):
        arrays["x"][:n_real] += rng.uniform(-move, move, n_real)
        arrays["y"][:n_real] += rng.uniform(-move, move, n_real)
        arrays["x"][:n_real] = np.clip(arrays["x"][:n_real], 1e-4, 0.5 - 1e-4)
        if not periodic_y:
            arrays["y"][:n_real] = np.clip(arrays["y"][:n_real], 1e-4, 0.35 - 1e-4)
        n_ghosts, src = make_ghosts(arrays, walls, corners, n_real, capacity)
        n_total = n_real + n_ghosts
        x, y, h = arrays["x"], arrays["y"], arrays["h"]
        n = pairs.build(x, y, h, n_total, n_real, src, 1, SUPPORT, PAIR_RULES[rule], np.zeros(2), period)
        reference = brute_force_pairs(x, y, h, n_total, n_real, SUPPORT, PAIR_RULES[rule], period)
        assert n == np.triu(reference).sum()
        assert np.array_equal(as_matrix(pairs.i[:n], pairs.j[:n], n_total), reference)
        assert np.all(pairs.i[:n] < n_real)  # a ghost is always j; no ghost-ghost pairs
        # one search for the small moves (the candidates held), a new one for the large move
        assert pairs.searches == (1 if step < 3 else 2)
    i, j = pairs.i[:n], pairs.j[:n]
    dx = x[i] - x[j]
    dy = y[i] - y[j]
    if periodic_y:
        dy -= 0.35 * np.round(dy / 0.35)
    assert np.allclose(pairs.dx[:n], dx, atol=1e-14) and np.allclose(pairs.dy[:n], dy, atol=1e-14)
    hij = {
        "arithmetic": 0.5 * (h[i] + h[j]),
        "eq25": h[i] * h[j] / (h[i] + h[j]),
        "harmonic": 2 * h[i] * h[j] / (h[i] + h[j]),
    }[rule]
    r = np.hypot(dx, dy)
    w, dw = KERNELS["gaussian"].evaluate(r, hij, dim=2)
    scale, _ = KERNELS["gaussian"].evaluate(np.zeros_like(r), hij, dim=2)
    assert np.allclose(pairs.w[:n], w, rtol=0, atol=1e-12 * scale.max())
    assert np.allclose(pairs.f[:n] * r, dw, rtol=1e-12, atol=1e-12 * np.abs(dw).max())


def test_a_search_radius_reaching_half_a_period_is_refused():
    x, y, h = np.array([0.0, 0.1]), np.array([0.0, 0.0]), np.array([0.1, 0.1])
    cand = np.empty(16, dtype=np.int32)
    chunks = np.zeros(2, dtype=np.int64)
    n, _ = candidate_pairs(x, y, h, 2, 3.0, np.zeros(2), np.array([0.0, 0.5]), 0.5, 16, cand, cand.copy(), chunks)
    assert n == PERIOD_TOO_SHORT
