"""Interface accelerators (cosim.acceleration): convergence on exact linear maps, the secant
property of IQN-ILS, reuse, unit invariance of the scalings, rollback by copy, bad input, and the
same iterates as KratosCoSimulation's accelerators on the same fixed-point problems.

Run as a script (``python tests/cosim/test_acceleration.py``) it prints the iteration-count table
of the README (ours vs Kratos).
"""

import copy
import json

import numpy as np
import pytest

from cosim.acceleration import (
    ACCELERATIONS,
    SCALINGS,
    AccelerationInputError,
    ConvergenceCriterion,
    InterfaceLayout,
    Quantity,
    Tolerance,
    create,
    filtered_qr,
    independent_columns,
    solve_step,
)
from cosim.errors import DivergenceError
from cosim.scenario import reference_table
from cosim.spec import Problems, Scalar

ALL = list(ACCELERATIONS)
#: the accelerators that must converge where the plain iteration diverges
STABILISING = ["aitken", "iqn-ils"]


# --- test problems ------------------------------------------------------------------------------
def symmetric_map(n, low, high, seed):
    """``x -> A x + b`` with ``A`` symmetric, eigenvalues evenly spread in ``[low, high]``."""
    rng = np.random.default_rng(seed)
    Q, _ = np.linalg.qr(rng.standard_normal((n, n)))
    return Q @ np.diag(np.linspace(low, high, n)) @ Q.T, rng.standard_normal(n)


def fixed_point(A, b):
    return np.linalg.solve(np.eye(len(b)) - A, b)


class GasSpringPiston:
    """A light piston on an adiabatic gas spring with an acoustic impedance: one Gauss–Seidel step.

    Structure: ``m q'' + k q = F`` (the seed paper's eq. (28) with one coordinate), trapezoidal
    rule over ``dt``. Gas: ``F(q, v) = -A (p_g (L0/(L0 - q))^gamma - p_amb + rho_c v)``, the
    piston-face load of a gas column with its acoustic impedance ``rho c`` — the term whose added
    mass ``rho c A dt`` makes the plain iteration diverge for a light piston (van Brummelen 2009).
    The interface input is the wall motion given to the gas, ``x = (q_end, v_end)``; ``H(x)`` is the
    structure's motion under the gas force of ``x``. Here ``dH/dx`` has the eigenvalue ≈ -2: plain
    iteration diverges. ``unit`` multiplies the displacement (1e3: millimetres).
    """

    def __init__(self, m=0.05, k=1e5, A=0.4, L0=0.2, p_gas=1.1e5, p_amb=1e5, gamma=1.4, rho_c=374.0, dt=1e-3, unit=1.0):
        self.m, self.k, self.A, self.L0, self.p_gas, self.p_amb = m, k, A, L0, p_gas, p_amb
        self.gamma, self.rho_c, self.dt, self.unit = gamma, rho_c, dt, unit
        self.q, self.v = 0.0, 0.0
        self.a = self.gas_force(0.0, 0.0) / m
        self.layout = InterfaceLayout((Quantity("displacement", 1, 1e-3 * unit), Quantity("velocity", 1, 1.0)))

    def gas_force(self, q, v):
        return -self.A * (self.p_gas * (self.L0 / (self.L0 - q)) ** self.gamma - self.p_amb + self.rho_c * v)

    def _structure(self, force):
        c = self.dt**2 / (4 * self.m)
        q = (self.q + self.dt * self.v + self.dt**2 / 4 * self.a + c * force) / (1 + self.k * c)
        a = (force - self.k * q) / self.m
        return q, self.v + self.dt / 2 * (self.a + a), a

    def __call__(self, x):
        q, v, _ = self._structure(self.gas_force(x[0] / self.unit, x[1]))
        return np.array([q * self.unit, v])

    def accept(self, x):
        self.q, self.v, self.a = self._structure(self.gas_force(x[0] / self.unit, x[1]))

    def start(self):
        return np.array([self.q * self.unit, self.v])


def run_piston(acceleration, steps=8, rtol=1e-10, unit=1.0, max_evaluations=200, require_convergence=True):
    """Every evaluated input over ``steps`` coupling steps, and the evaluations per step."""
    piston = GasSpringPiston(unit=unit)
    criterion = ConvergenceCriterion(piston.layout, Tolerance(atol=1e-300, rtol=rtol))
    inputs, counts = [], []
    x = piston.start()
    for _ in range(steps):

        def operator(y):
            inputs.append(y.copy())
            return piston(y)

        result = solve_step(operator, x, acceleration, criterion, max_evaluations)
        assert result.converged or not require_convergence
        x = result.x_tilde
        piston.accept(x)
        counts.append(result.evaluations)
    return inputs, counts


def run_linear(acceleration, A, b, x0=None, rtol=1e-10, max_evaluations=500):
    layout = InterfaceLayout.single(len(b))
    criterion = ConvergenceCriterion(layout, Tolerance(atol=0.0, rtol=rtol))
    x0 = np.zeros(len(b)) if x0 is None else x0
    return solve_step(lambda x: A @ x + b, x0, acceleration, criterion, max_evaluations)


# --- registry -----------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ALL)
def test_registry_entry_declares_its_options_as_data(name):
    cls = ACCELERATIONS[name]
    assert cls.name == name and cls.summary
    for key, spec in cls.options.items():
        assert isinstance(spec, Scalar) and spec.doc, key
        problems = Problems()
        assert spec.check(spec.default, key, problems) == spec.default and not problems
    acc = create(name)
    assert set(acc.settings()) == set(cls.options)
    assert f"coupling.acceleration.name: {name})" in reference_table() or not cls.options


@pytest.mark.parametrize("name", ALL)
def test_update_neither_mutates_nor_aliases_its_arguments(name):
    acc = create(name)
    acc.begin_step()
    x, x_tilde = np.array([1.0, 2.0]), np.array([3.0, 5.0])
    out = acc.update(x, x_tilde)
    out2 = acc.update(out, out + np.array([0.5, -0.25]))
    assert np.array_equal(x, [1.0, 2.0]) and np.array_equal(x_tilde, [3.0, 5.0])
    assert not np.shares_memory(out, x) and not np.shares_memory(out, x_tilde) and not np.shares_memory(out2, out)


# --- linear maps: exact solutions ---------------------------------------------------------------
@pytest.mark.parametrize("name", ALL)
def test_contractive_linear_map_converges_to_the_exact_fixed_point(name):
    A, b = symmetric_map(8, -0.8, 0.8, seed=3)
    result = run_linear(create(name), A, b, rtol=1e-10)
    exact = fixed_point(A, b)
    assert result.converged
    assert np.linalg.norm(result.x_tilde - exact) <= 1e-8 * np.linalg.norm(exact)


@pytest.mark.filterwarnings("ignore:overflow:RuntimeWarning", "ignore:invalid value:RuntimeWarning")
def test_plain_iteration_diverges_on_the_divergent_map():
    A, b = symmetric_map(8, -5.0, 0.3, seed=4)  # spectral radius 5: the light-piston regime
    with pytest.raises(DivergenceError, match="not finite"):
        run_linear(create("none"), A, b, max_evaluations=1000)


@pytest.mark.parametrize("name", STABILISING)
def test_divergent_linear_map_converges_with_acceleration(name):
    A, b = symmetric_map(8, -5.0, 0.3, seed=4)
    result = run_linear(create(name), A, b, rtol=1e-10)
    exact = fixed_point(A, b)
    assert result.converged
    assert np.linalg.norm(result.x_tilde - exact) <= 1e-8 * np.linalg.norm(exact)


@pytest.mark.filterwarnings("ignore:overflow:RuntimeWarning", "ignore:invalid value:RuntimeWarning")
@pytest.mark.parametrize("omega, converges", [(0.3, True), (0.4, False)])
def test_constant_relaxation_converges_exactly_when_omega_below_the_stability_bound(omega, converges):
    # eigenvalues of (1 - omega) I + omega A are 1 + omega (lambda - 1): stable iff omega < 2 / (1 - lambda_min)
    A, b = symmetric_map(8, -5.0, 0.3, seed=4)
    assert (omega < 2 / (1 - (-5.0))) == converges
    if converges:
        result = run_linear(create("constant", omega=omega), A, b, rtol=1e-9, max_evaluations=400)
        assert result.converged
    else:
        with pytest.raises(DivergenceError):
            run_linear(create("constant", omega=omega), A, b, max_evaluations=5000)


def test_aitken_is_the_secant_method_in_one_dimension():
    # x -> a x + b, a = -4: the second Aitken update lands on the fixed point b / (1 - a)
    a, b = -4.0, 3.0
    result = run_linear(create("aitken", initial_relaxation=0.5), np.array([[a]]), np.array([b]), rtol=1e-13)
    assert result.converged and result.evaluations == 3
    assert result.x_tilde[0] == pytest.approx(b / (1 - a), rel=1e-14)


@pytest.mark.parametrize("filter_", ["qr", "none"])
@pytest.mark.parametrize("seed", range(6))
def test_iqn_ils_reaches_the_fixed_point_after_n_plus_one_updates(seed, filter_):
    # secant property: n independent columns span R^n, and the least-squares step is then exact
    n = 6
    rng = np.random.default_rng(seed)
    A, b = 1.5 * rng.standard_normal((n, n)), rng.standard_normal(n)  # non-symmetric, spectral radius > 1
    assert max(abs(np.linalg.eigvals(A))) > 1
    exact = fixed_point(A, b)
    acc = create("iqn-ils", filter=filter_)
    acc.begin_step()
    x, errors = np.zeros(n), []
    for _ in range(n + 1):
        x = acc.update(x, A @ x + b)
        errors.append(np.linalg.norm(x - exact) / np.linalg.norm(exact))
    assert errors[n] <= 1e-11  # x_{n+1}
    assert errors[n - 1] > 1e-8  # ... and not one update earlier: the bound is sharp here


def slowly_changing_evaluations(reuse, filter_="qr", n=20, steps=30):
    """Total evaluations of IQN-ILS over ``steps`` slowly changing divergent linear problems."""
    A0, b0 = symmetric_map(n, -8.0, 0.5, seed=7)
    rng = np.random.default_rng(8)
    B = rng.standard_normal((n, n))
    B = (B + B.T) / np.linalg.norm(B + B.T, 2)
    db = rng.standard_normal(n)
    acc = create("iqn-ils", reuse=reuse, max_columns=100, filter=filter_)
    x, total = np.zeros(n), 0
    for t in range(steps):
        A, b = A0 + 0.01 * t * B, b0 + 0.01 * t * db
        result = run_linear(acc, A, b, x0=x, rtol=1e-8, max_evaluations=100)
        assert result.converged
        x, total = result.x_tilde, total + result.evaluations
    return total


def test_iqn_ils_reuse_needs_fewer_iterations_over_slowly_changing_problems():
    # without reuse every step rebuilds its secant model from nothing (measured: 631 vs 191 evaluations)
    assert slowly_changing_evaluations(4) < 0.5 * slowly_changing_evaluations(0)


@pytest.mark.parametrize(
    "include_final_iterate, converged, stored", [(True, True, 3), (False, True, 2), (True, False, 0)]
)
def test_what_a_step_leaves_for_reuse(include_final_iterate, converged, stored):
    A, b = symmetric_map(6, -3.0, 0.5, seed=9)
    acc = create("iqn-ils", reuse=1, include_final_iterate=include_final_iterate)
    acc.begin_step()
    x = np.zeros(6)
    for _ in range(3):  # three updates: two columns, the third pair adds one more at end_step
        x = acc.update(x, A @ x + b)
    acc.end_step(converged, x, A @ x + b)
    assert acc.column_count == stored


def test_filter_drops_dependent_columns_newest_first():
    v1, v2 = np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])
    columns = np.column_stack([v1, v2, v1 + v2 + 1e-9 * np.array([0, 0, 1.0]), np.zeros(3), 2 * v2])
    assert independent_columns(columns, 1e-6) == [0, 1]
    assert independent_columns(columns, 1e-12) == [0, 1, 2]


def test_filtered_qr_factorises_the_kept_columns():
    rng = np.random.default_rng(5)
    columns = rng.standard_normal((7, 4)) * [1e-3, 1.0, 1e3, 1.0]
    columns = np.column_stack([columns, columns[:, 1] - 2 * columns[:, 3]])  # a dependent fifth
    kept, Q, R = filtered_qr(columns, 1e-10)
    assert kept == [0, 1, 2, 3]
    assert np.allclose(Q.T @ Q, np.eye(4), atol=1e-15) and np.array_equal(R, np.triu(R))
    assert np.allclose(Q @ R, columns[:, kept], rtol=0, atol=1e-14 * np.abs(columns).max())


# --- scaling ------------------------------------------------------------------------------------
@pytest.mark.parametrize("scaling", ["value", "residual", "constant"])
@pytest.mark.parametrize("name", STABILISING)
def test_scaled_iterates_do_not_depend_on_the_unit_of_one_quantity(name, scaling):
    # invariance, not convergence, is the point: Aitken with residual scaling stagnates on this problem
    run = dict(steps=5, max_evaluations=60, require_convergence=False)
    metres, _ = run_piston(create(name, GasSpringPiston().layout, scaling=scaling), **run)
    millimetres, _ = run_piston(create(name, GasSpringPiston(unit=1e3).layout, scaling=scaling), unit=1e3, **run)
    assert len(metres) == len(millimetres)
    converted = np.array(millimetres) / [1e3, 1.0]
    assert np.allclose(converted, metres, rtol=1e-9, atol=0)


@pytest.mark.parametrize("name", STABILISING)
def test_unscaled_iterates_do_depend_on_the_unit(name):
    # the counterpart of the invariance test: without scaling the force of the unit change shows
    metres, _ = run_piston(create(name, GasSpringPiston().layout, scaling="none"), steps=3)
    millimetres, _ = run_piston(create(name, GasSpringPiston(unit=1e3).layout, scaling="none"), steps=3, unit=1e3)
    n = min(len(metres), len(millimetres))
    converted = np.array(millimetres[:n]) / [1e3, 1.0]
    assert np.max(np.abs(converted - np.array(metres[:n])) / np.abs(np.array(metres[:n])).max(axis=0)) > 1e-3


def test_value_scaling_keeps_the_largest_magnitude_and_ignores_zero():
    layout = InterfaceLayout((Quantity("displacement", 2, 1e-3), Quantity("force", 1, 1e3)))
    scaling = SCALINGS["value"](layout)
    for x_tilde in ([3e-3, 4e-3, 0.0], [0.0, 1e-4, 2e3], [0.0, 0.0, 0.0]):
        scaling.begin_step()
        scaling.observe(np.zeros(3), np.array(x_tilde))
    assert scaling.scales.tolist() == pytest.approx([5e-3, 2e3])
    assert scaling.weights.tolist() == pytest.approx([200.0, 200.0, 5e-4])


# --- convergence criterion ----------------------------------------------------------------------
def test_criterion_is_per_quantity_with_absolute_and_relative_parts():
    layout = InterfaceLayout((Quantity("displacement", 2), Quantity("force", 1)))
    criterion = ConvergenceCriterion(
        layout, {"displacement": Tolerance(atol=1e-9, rtol=0.0), "force": {"atol": 0.0, "rtol": 1e-6}}
    )
    x_tilde = np.array([3e-3, 4e-3, 1000.0])
    converged, norms = criterion.check(x_tilde - [3e-10, 4e-10, 9.9e-4], x_tilde)
    assert converged and norms["displacement"] == pytest.approx(5e-10) and norms["force"] == pytest.approx(9.9e-4)
    outcome = criterion.check(x_tilde - [3e-10, 4e-10, 1.01e-3], x_tilde)  # only the force misses
    assert not outcome.converged and outcome.limits["force"] == pytest.approx(1e-3)
    assert not criterion.check(x_tilde - [1e-9, 1e-9, 0.0], x_tilde).converged  # only the displacement misses


def test_criterion_does_not_overflow_on_huge_values():
    layout = InterfaceLayout.single(2)
    outcome = ConvergenceCriterion(layout, Tolerance(rtol=1e-6)).check([0.0, 0.0], [1e300, 1e300])
    assert not outcome.converged and outcome.residual_norms["x"] == pytest.approx(np.sqrt(2) * 1e300)


@pytest.mark.parametrize(
    "make, fragments",
    [
        (lambda L: ConvergenceCriterion(L, {"forse": Tolerance()}), ["forse", "force"]),
        (lambda L: ConvergenceCriterion(L, {"force": {"atol": 1.0, "reltol": 1.0}}), ["force", "atol, rtol"]),
        (lambda L: Tolerance(atol=0.0, rtol=0.0), ["can never be met"]),
        (lambda L: Tolerance(atol=-1.0), ["atol = -1.0", ">= 0"]),
    ],
)
def test_bad_tolerances_name_the_problem(make, fragments):
    layout = InterfaceLayout((Quantity("displacement"), Quantity("force")))
    with pytest.raises(AccelerationInputError) as info:
        make(layout)
    for fragment in fragments:
        assert fragment in str(info.value)


# --- rollback by copy ---------------------------------------------------------------------------
@pytest.mark.filterwarnings("ignore:overflow:RuntimeWarning", "ignore:invalid value:RuntimeWarning")
@pytest.mark.parametrize("name", ALL)
def test_a_copy_taken_before_a_step_replays_it_bit_identically(name):
    options = {"omega": 0.25} if name == "constant" else {}
    if name == "iqn-ils":
        options["reuse"] = 2
    piston = GasSpringPiston()
    acc = create(name, piston.layout, **options)
    criterion = ConvergenceCriterion(piston.layout, Tolerance(atol=1e-300, rtol=1e-10))
    x = piston.start()
    for step in range(4):
        saved = copy.deepcopy(acc)
        if name == "none":  # the plain iteration diverges on this problem: one evaluation is a step
            first = solve_step(piston, x, acc, criterion, 1)
            again = solve_step(piston, x, saved, criterion, 1)
        else:
            first = solve_step(piston, x, acc, criterion, 300)
            again = solve_step(piston, x, saved, criterion, 300)
            assert first.converged
        assert first.evaluations == again.evaluations
        assert np.array_equal(first.x_tilde, again.x_tilde) and first.history == again.history
        acc = saved if step % 2 else acc  # go on with either: they are the same state
        x = first.x_tilde
        piston.accept(x)


# --- bad input ----------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "name, options, fragments",
    [
        ("constant", {"omega": 1.5}, ["omega", "1.5", "> 0 and <= 1"]),
        ("constant", {"omega": 0.0}, ["omega", "0.0", "> 0"]),
        ("aitken", {"initial_relaxation": -0.1}, ["initial_relaxation", "-0.1", "> 0 and <= 1"]),
        ("aitken", {"relaxation_min": 1.0, "relaxation_max": 0.5}, ["relaxation_min = 1.0", "relaxation_max = 0.5"]),
        ("aitken", {"first_iteration": "kratoss"}, ["first_iteration", "'kratoss'", "did you mean 'kratos'"]),
        ("iqn-ils", {"max_columns": 0}, ["max_columns", "0", ">= 1"]),
        ("iqn-ils", {"reuse": 1.5}, ["reuse", "1.5", "an integer"]),
        ("iqn-ils", {"filter_tolerance": 1.0}, ["filter_tolerance", "1.0", "< 1"]),
        ("iqn-ils", {"scaling": "units"}, ["scaling", "'units'", "'value'"]),
        ("iqn-ils", {"max_colums": 5}, ["max_colums", "did you mean 'max_columns'"]),
        ("none", {"omega": 0.5}, ["omega", "unknown option"]),
    ],
)
def test_bad_options_name_option_value_and_allowed_range(name, options, fragments):
    with pytest.raises(AccelerationInputError) as info:
        create(name, **options)
    assert f"'{name}'" in str(info.value)
    for fragment in fragments:
        assert fragment in str(info.value)


def test_unknown_acceleration_suggests_the_nearest_name():
    with pytest.raises(AccelerationInputError, match="did you mean 'iqn-ils'"):
        create("iqn_ils")


@pytest.mark.parametrize(
    "make, fragments",
    [
        (lambda: Quantity("force", 0), ["size = 0", ">= 1"]),
        (lambda: Quantity("force", 1, -1.0), ["scale = -1.0", "> 0"]),
        (lambda: InterfaceLayout((Quantity("q"), Quantity("q"))), ["['q']", "unique"]),
    ],
)
def test_bad_layouts_name_the_problem(make, fragments):
    with pytest.raises(AccelerationInputError) as info:
        make()
    for fragment in fragments:
        assert fragment in str(info.value)


def test_vectors_are_checked_against_the_layout():
    layout = InterfaceLayout((Quantity("displacement", 1), Quantity("force", 2)))
    acc = create("aitken", layout)
    with pytest.raises(RuntimeError, match="begin_step"):
        acc.update(np.zeros(3), np.ones(3))
    acc.begin_step()
    with pytest.raises(RuntimeError, match="twice"):
        acc.begin_step()
    with pytest.raises(AccelerationInputError, match=r"x_tilde has shape \(2,\).*3 components.*force\[2\]"):
        acc.update(np.zeros(3), np.ones(2))
    with pytest.raises(DivergenceError, match="x_tilde is not finite in quantity force"):
        acc.update(np.zeros(3), [0.0, 1.0, np.nan])


# --- peers: KratosCoSimulation ------------------------------------------------------------------
def kratos_accelerator(kind, settings=None):
    KM = pytest.importorskip("KratosMultiphysics")
    pytest.importorskip("KratosMultiphysics.CoSimulationApplication")
    import importlib

    module = importlib.import_module(f"KratosMultiphysics.CoSimulationApplication.convergence_accelerators.{kind}")
    acc = module.Create(KM.Parameters(json.dumps({"type": kind, **(settings or {})})))
    acc.Initialize()
    return acc


class KratosProtocol:
    """Drives a Kratos accelerator through our protocol, as Kratos's gauss_seidel_strong solver does."""

    def __init__(self, kratos):
        self.kratos = kratos

    def begin_step(self):
        self.kratos.InitializeSolutionStep()

    def update(self, x, x_tilde):
        return x + self.kratos.UpdateSolution(x_tilde - x, x)

    def end_step(self, converged, x=None, x_tilde=None):
        self.kratos.FinalizeSolutionStep()


#: (label, ours: (name, options), kratos: (module, settings), problems) — the same algorithm on both sides.
#: Not on the linear map with reuse: there old and new columns span the same directions, so the
#: unfiltered least squares (Kratos's, and ours with filter "none") is rank-deficient and its SVD
#: minimum-norm solution depends on round-off at the rcond cutoff — measured: iterates equal to
#: 1e-16 up to the first reused step, 2e-7 apart one update later, 39 vs 16 evaluations that step.
SAME_ALGORITHM = [
    ("constant", ("constant", {"omega": 0.25}), ("constant_relaxation", {"alpha": 0.25}), ("linear", "piston")),
    (
        "aitken",
        (
            "aitken",
            {
                "first_iteration": "kratos",
                "initial_relaxation": 0.1,
                "first_iteration_max": 0.45,
                "relaxation_min": -2.0,
                "relaxation_max": 2.0,
                "scaling": "none",
            },
        ),
        ("aitken", {"init_alpha": 0.1, "init_alpha_max": 0.45, "alpha_min": -2.0, "alpha_max": 2.0}),
        ("linear", "piston"),
    ),
    (
        "iqn-ils",
        (
            "iqn-ils",
            {
                "initial_relaxation": 0.1,
                "max_columns": 19,
                "filter": "none",
                "scaling": "none",
                "include_final_iterate": False,
            },
        ),
        ("iqnils", {"alpha": 0.1, "iteration_horizon": 20}),
        ("linear", "piston"),
    ),
    (
        "iqn-ils reuse 2",
        (
            "iqn-ils",
            {
                "initial_relaxation": 0.1,
                "max_columns": 100,
                "reuse": 2,
                "filter": "none",
                "scaling": "none",
                "include_final_iterate": False,
            },
        ),
        ("iqnils", {"alpha": 0.1, "iteration_horizon": 20, "timestep_horizon": 3}),
        ("piston",),
    ),
]

#: relaxations repeat Kratos's arithmetic; the least squares amplify round-off by cond(V) (~1e4..1e6
#: near convergence, where the residual differences are tiny)
AGREEMENT = {"constant": 1e-14, "aitken": 1e-14, "iqn-ils": 1e-9, "iqn-ils reuse 2": 1e-9}


def max_relative_difference(ours, theirs):
    """Largest difference over all iterates, per quantity relative to its largest magnitude."""
    ours, theirs = np.array(ours), np.array(theirs)
    return float(np.max(np.abs(ours - theirs) / np.abs(theirs).max(axis=0)))


def linear_sequence(acceleration, steps=6):
    """A slowly changing divergent linear map over several steps: every evaluated input."""
    A0, b0 = symmetric_map(6, -2.5, 0.5, seed=11)
    B = symmetric_map(6, -1.0, 1.0, seed=12)[0]
    inputs, counts, x = [], [], np.zeros(6)
    criterion = ConvergenceCriterion(InterfaceLayout.single(6), Tolerance(atol=0.0, rtol=1e-10))
    for t in range(steps):
        A, b = A0 + 0.02 * t * B, b0 * (1 + 0.05 * t)

        def operator(y, A=A, b=b):  # this step's system
            inputs.append(y.copy())
            return A @ y + b

        result = solve_step(operator, x, acceleration, criterion, 300)
        assert result.converged
        x = result.x_tilde
        counts.append(result.evaluations)
    return inputs, counts


PROBLEMS = {"linear": lambda acc: linear_sequence(acc), "piston": lambda acc: run_piston(acc)}
LAYOUTS = {"linear": lambda: None, "piston": lambda: GasSpringPiston().layout}
CASES = [(label, ours, theirs, problem) for label, ours, theirs, problems in SAME_ALGORITHM for problem in problems]


@pytest.mark.parametrize("label, ours, theirs, problem", CASES, ids=[f"{c[0]}-{c[3]}" for c in CASES])
def test_same_iterates_as_kratos(label, ours, theirs, problem):
    kratos = KratosProtocol(kratos_accelerator(*theirs))
    name, options = ours
    mine, mine_counts = PROBLEMS[problem](create(name, LAYOUTS[problem](), **options))
    peer, peer_counts = PROBLEMS[problem](kratos)
    assert mine_counts == peer_counts
    assert max_relative_difference(mine, peer) <= AGREEMENT[label]


def test_kratos_aitken_first_iteration_rule_is_reproduced_where_its_cap_acts():
    # x -> -0.5 x + b_t: the converged factor 1/1.5 exceeds init_alpha_max = 0.45, so from the second
    # step on Kratos applies 0.45 first and then continues its recurrence from 0.667, not from 0.45
    def sequence(acceleration, first_factors=None):
        inputs, x = [], np.zeros(1)
        criterion = ConvergenceCriterion(InterfaceLayout.single(1), Tolerance(atol=0.0, rtol=1e-12))
        for t in range(4):
            b = np.array([1.0 + 0.3 * t])

            def operator(y, b=b):  # this step's right-hand side
                inputs.append(y.copy())
                return -0.5 * y + b

            acceleration.begin_step()
            y = x
            for _ in range(50):
                y_tilde = operator(y)
                if criterion.check(y, y_tilde).converged:
                    break
                y = acceleration.update(y, y_tilde)
                if first_factors is not None and len(first_factors) == t:
                    first_factors.append(acceleration.diagnostics()["relaxation"])
            acceleration.end_step(True)
            x = y_tilde
        return inputs

    options = dict(initial_relaxation=0.9, first_iteration_max=0.45, relaxation_min=-2.0, relaxation_max=2.0)
    first = []
    ours = sequence(create("aitken", first_iteration="kratos", **options), first)
    theirs = sequence(KratosProtocol(kratos_accelerator("aitken", {"init_alpha": 0.9, "init_alpha_max": 0.45})))
    assert first[1:] == [0.45, 0.45, 0.45]  # the cap acted in every step after the first
    assert max_relative_difference(ours, theirs) <= 1e-14
    other = sequence(create("aitken", first_iteration="previous_limited", **options))
    assert len(other) != len(ours) or max_relative_difference(other, theirs) > 1e-3


def test_defaults_need_no_more_iterations_than_kratos_defaults_on_the_piston():
    # ours: QR filter and value scaling; Kratos: SVD least squares, no scaling (same relaxation 0.1)
    _, ours = run_piston(create("iqn-ils", GasSpringPiston().layout))
    _, theirs = run_piston(KratosProtocol(kratos_accelerator("iqnils", {"alpha": 0.1})))
    assert sum(ours) <= sum(theirs)


# --- the README table ---------------------------------------------------------------------------
#: (ours, Kratos) with each side's own defaults (ours: QR filter, value scaling; Kratos: SVD least
#: squares, no scaling), the same first relaxation 0.1 for IQN-ILS
DEFAULTS = [
    (("aitken", {}), ("aitken", {})),
    (("iqn-ils", {}), ("iqnils", {"alpha": 0.1})),
    (("iqn-ils", {"reuse": 2}), ("iqnils", {"alpha": 0.1, "timestep_horizon": 3})),
]


def iteration_table():
    """Evaluations of H summed over the steps of both problems, ours vs Kratos, as markdown rows."""
    rows = [
        "| ours | Kratos | problem | evaluations, ours | evaluations, Kratos | max iterate difference |",
        "|---|---|---|---|---|---|",
    ]
    cases = [(ours, theirs, problem) for _, ours, theirs, problems in SAME_ALGORITHM for problem in problems]
    cases += [(ours, theirs, problem) for ours, theirs in DEFAULTS for problem in ("linear", "piston")]
    for (name, options), theirs, problem in cases:
        mine, mine_counts = PROBLEMS[problem](create(name, LAYOUTS[problem](), **options))
        peer, peer_counts = PROBLEMS[problem](KratosProtocol(kratos_accelerator(*theirs)))
        same = f"{max_relative_difference(mine, peer):.1e}" if mine_counts == peer_counts else "—"
        rows.append(
            f"| {name} {json.dumps(options)} | {theirs[0]} {json.dumps(theirs[1])} | {problem} "
            f"| {sum(mine_counts)} | {sum(peer_counts)} | {same} |"
        )
    return rows


def reuse_table():
    rows = ["| reuse | evaluations, filter qr | evaluations, filter none |", "|---|---|---|"]
    for reuse in (0, 1, 2, 4, 8):
        qr, unfiltered = slowly_changing_evaluations(reuse), slowly_changing_evaluations(reuse, "none")
        rows.append(f"| {reuse} | {qr} | {unfiltered} |")
    return rows


if __name__ == "__main__":
    print("\n".join(iteration_table()))
    print()
    print("\n".join(reuse_table()))
