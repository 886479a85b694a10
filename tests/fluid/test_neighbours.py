import numpy as np
import pytest

from fluid.kernels import KERNELS
from fluid.neighbours import PairList, brute_force_pair_count, pair_kernel

PAIR_RULES = {"arithmetic": 0, "eq25": 1, "harmonic": 2}


@pytest.mark.slow
@pytest.mark.parametrize("rule", sorted(PAIR_RULES))
def test_pairs_match_brute_force_with_varying_h_and_ghosts(rule):
    rng = np.random.default_rng(7)
    n_real, n_ghost = 300, 40
    x = np.concatenate([rng.uniform(0.0, 1.0, n_real), rng.uniform(-0.1, 0.0, n_ghost)])
    h = rng.uniform(0.002, 0.02, n_real + n_ghost)  # a factor 10 between neighbours
    pairs = PairList(4)  # too small on purpose: the search must grow it
    n = pairs.build(x, h, n_real + n_ghost, n_real, 0, 2.0, PAIR_RULES[rule])
    assert n == brute_force_pair_count(x, h, n_real + n_ghost, n_real, 2.0, PAIR_RULES[rule])
    i, j = pairs.i[:n], pairs.j[:n]
    assert np.all(i < j) and np.all(i < n_real)  # a ghost is always j, ghost pairs excluded
    assert len(set(zip(i.tolist(), j.tolist()))) == n  # each pair once
    assert np.allclose(pairs.dx[:n], x[i] - x[j])
    r = np.abs(x[i] - x[j])
    hij = {
        "arithmetic": 0.5 * (h[i] + h[j]),
        "eq25": h[i] * h[j] / (h[i] + h[j]),
        "harmonic": 2 * h[i] * h[j] / (h[i] + h[j]),
    }[rule]
    w, dw = KERNELS["quartic"].evaluate(r, hij)
    # The pair list evaluates the unit kernel, W(r/h, 1)/h: equal up to round-off of the
    # kernel's terms, whose scale is W(0, h) (near the support edge W is a difference of O(1)
    # terms, so a relative comparison there would measure the cancellation, not the method).
    scale, _ = KERNELS["quartic"].evaluate(np.zeros_like(r), hij)
    assert np.all(np.abs(pairs.w[:n] - w) <= 1e-14 * scale)
    assert np.all(np.abs(pairs.gw[:n] - dw * (x[i] - x[j]) / r) <= 1e-14 * scale / hij)


def test_pairs_of_a_lattice():
    n = 1000
    x = (np.arange(n) + 0.5) / n
    h = np.full(n, 1.3 / n)
    pairs = PairList(8 * n)
    count = pairs.build(x, h, n, n, 0, 2.0, 0)
    # support 2.6 dx: two neighbours on each side, fewer at the ends
    assert count == 2 * n - 3


@pytest.mark.parametrize("name", sorted(KERNELS))
def test_pair_kernel_is_the_kernel_and_its_gradient_along_x(name):
    kernel = KERNELS[name]
    rng = np.random.default_rng(3)
    h = rng.uniform(1e-4, 10.0, 400)
    dx = rng.uniform(-1.0, 1.0, 400) * kernel.SUPPORT * h
    dx[:3] = 0.0  # coincident particles: no gradient
    w, gw = np.array([pair_kernel(kernel.KERNEL_ID, d, hh) for d, hh in zip(dx, h)]).T
    w_ref, dw_ref = kernel.evaluate(np.abs(dx), h)
    scale, _ = kernel.evaluate(np.zeros_like(h), h)  # round-off of the kernel's terms
    assert np.all(np.abs(w - w_ref) <= 1e-14 * scale)
    assert np.all(np.abs(gw - dw_ref * np.sign(dx)) <= 1e-14 * scale / h)
    assert np.all(gw[:3] == 0.0)
    clear = np.abs(dw_ref) > 1e-10 * scale / h  # the direction is that of dW/dr x_ij / r
    assert np.all(np.sign(gw[clear]) == np.sign(dw_ref * dx)[clear])
