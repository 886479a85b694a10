import math

import numpy as np
import pytest
from scipy.integrate import quad

from fluid.kernels import KERNELS


@pytest.mark.parametrize("name", sorted(KERNELS))
@pytest.mark.parametrize("dim", [1, 2, 3])
def test_kernel_is_normalised(name, dim):
    kernel = KERNELS[name]
    h = 0.37
    surface = {1: 2.0, 2: 2.0 * math.pi, 3: 4.0 * math.pi}[dim]
    integral, _ = quad(
        lambda r: surface * r ** (dim - 1) * kernel.evaluate(r, h, dim)[0], 0.0, kernel.SUPPORT * h, limit=200
    )
    # the Gaussian is truncated at 3h: its mass outside is erfc-like, ~1e-4 in 3D
    assert integral == pytest.approx(1.0, abs=1e-12 if name == "quartic" else 5e-4)


@pytest.mark.parametrize("name", sorted(KERNELS))
def test_kernel_derivative_matches_finite_difference(name):
    kernel = KERNELS[name]
    h = 0.5
    r = np.linspace(0.01, kernel.SUPPORT * h - 0.01, 57)
    step = 1e-6
    _, dw = kernel.evaluate(r, h)
    numeric = (kernel.evaluate(r + step, h)[0] - kernel.evaluate(r - step, h)[0]) / (2 * step)
    assert np.max(np.abs(dw - numeric)) < 1e-6 * np.max(np.abs(dw))


@pytest.mark.parametrize("name", sorted(KERNELS))
def test_kernel_has_compact_support(name):
    kernel = KERNELS[name]
    w, dw = kernel.evaluate(np.array([0.5 * kernel.SUPPORT, kernel.SUPPORT, 5.0]), 1.0)
    assert w[0] > 0.0 and w[1] == 0.0 and w[2] == 0.0 and dw[1] == 0.0


def test_quartic_as_printed_dips_below_zero_near_its_edge():
    # (12) has W = dW/dr = 0 and d2W/dr2 < 0 at r = 2h, so it is slightly negative just inside:
    # a property of the paper's kernel, kept as printed.
    w, _ = KERNELS["quartic"].evaluate(np.array([1.8]), 1.0)
    assert -2e-3 < w[0] < 0.0


def test_quartic_is_equation_12():
    w, _ = KERNELS["quartic"].evaluate(np.array([0.0, 1.0]), 2.0, 1)
    q = 0.5
    assert w[0] == pytest.approx(0.5 * 2.0 / 3.0)
    assert w[1] == pytest.approx(0.5 * (2 / 3 - 9 / 8 * q**2 + 19 / 24 * q**3 - 5 / 32 * q**4))


def test_kernel_rejects_bad_dimension():
    with pytest.raises(ValueError, match="dim = 4"):
        KERNELS["quartic"].evaluate(0.1, 1.0, 4)


def test_the_vectorisable_exponential_is_libm_s_to_two_ulp():
    from fluid.kernel_functions import exp_negative

    for t in np.concatenate([np.linspace(0.0, 9.0, 4001), np.linspace(9.0, 43.0, 301)]):
        assert exp_negative(t) == pytest.approx(math.exp(-t), rel=5e-16, abs=0.0), t
