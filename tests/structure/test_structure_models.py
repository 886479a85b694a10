"""Models and the registry: construction, energies, tangents, and every bad input."""

import inspect
import math

import numpy as np
import pytest

from structure import (
    MODELS,
    CallableModel,
    CubicSpringModel,
    HHTStepper,
    LinearModel,
    StructureInputError,
    build_model,
    kinetic_energy,
    model_parameters,
    piston_model,
    strain_energy,
    tangent_error,
)

PAPER = {"mass": 0.5, "damping": 0.01, "stiffness": 1e5, "stiffness_cubic": 1e9}


def registry_parameters(name):
    return {p: PAPER[p] for p in model_parameters(name)}


@pytest.mark.parametrize("name", sorted(MODELS))
def test_every_registered_model_builds_steps_and_reports_energies(name):
    model = build_model(name, **registry_parameters(name))
    assert model.n_dof == 1
    stepper = HHTStepper(model, alpha=-0.05)
    start = stepper.initial_state(0.0, 0.002, 0.0, -100.0)
    end = stepper.advance(start, 1e-4, -100.0, -150.0, max_step=2.5e-5)
    assert end.t == 1e-4 and np.all(np.isfinite(np.concatenate((end.q, end.v, end.a))))
    q = 0.002
    expected_strain = 0.5 * PAPER["stiffness"] * q**2
    if "stiffness_cubic" in model_parameters(name):
        expected_strain += 0.25 * PAPER["stiffness_cubic"] * q**4
    assert strain_energy(model, start) == pytest.approx(expected_strain, rel=1e-14)
    assert kinetic_energy(model, end) == pytest.approx(0.5 * PAPER["mass"] * end.v[0] ** 2, rel=1e-14)
    assert tangent_error(model, np.array([q]), np.array([0.3])) < 1e-5
    # a0 from equilibrium: m a0 = Q0 − f(q0, v0)
    assert PAPER["mass"] * start.a[0] == pytest.approx(-100.0 - model.internal_force(start.q, start.v)[0], rel=1e-14)


@pytest.mark.parametrize("name", sorted(MODELS))
def test_registry_rejects_unknown_and_missing_parameters(name):
    parameters = registry_parameters(name)
    with pytest.raises(StructureInputError, match=r"unknown_thing.*accepted parameters are"):
        build_model(name, unknown_thing=1.0, **parameters)
    dropped = dict(parameters)
    first = next(iter(dropped))
    del dropped[first]
    with pytest.raises(StructureInputError, match=rf"missing \['{first}'\]"):
        build_model(name, **dropped)
    with pytest.raises(StructureInputError, match=r"mass = -1.0: must be > 0"):
        build_model(name, **{**parameters, "mass": -1.0})


def test_registry_rejects_an_unknown_model_name():
    with pytest.raises(StructureInputError, match=r"model = 'pistn': must be one of \['cubic_spring', 'piston'\]"):
        build_model("pistn", mass=1.0)
    with pytest.raises(StructureInputError, match="must be one of"):
        model_parameters("nope")


def test_registry_factories_document_their_parameters():
    for _name, factory in MODELS.items():
        for parameter in inspect.signature(factory).parameters:
            assert parameter in (factory.__doc__ or "")


@pytest.mark.parametrize(
    "parameter, value, allowed",
    [
        ("mass", 0.0, "must be > 0"),
        ("mass", -0.5, "must be > 0"),
        ("mass", math.nan, "must be finite"),
        ("mass", "heavy", "must be a real number"),
        ("mass", True, "must be a real number"),
        ("damping", -0.01, "must be >= 0"),
        ("stiffness", -1.0, "must be >= 0"),
        ("stiffness", math.inf, "must be finite"),
    ],
)
def test_piston_and_cubic_spring_reject_bad_scalars(parameter, value, allowed):
    for factory, base in (
        (piston_model, {k: PAPER[k] for k in ("mass", "damping", "stiffness")}),
        (CubicSpringModel, PAPER),
    ):
        with pytest.raises(StructureInputError) as error:
            factory(**{**base, parameter: value})
        assert error.value.parameter == parameter
        assert str(error.value).startswith(f"{parameter} = ")
        assert allowed in str(error.value)


def test_cubic_spring_accepts_softening_and_rejects_non_finite_cubic_stiffness():
    softening = CubicSpringModel(0.5, 0.0, 1e5, -1e9)
    peak = math.sqrt(1e5 / (3 * 1e9))
    stiffness, _ = softening.tangent(np.array([2 * peak]), np.array([0.0]))
    assert stiffness[0, 0] < 0  # beyond the force peak the tangent is negative; allowed
    with pytest.raises(StructureInputError, match="stiffness_cubic = nan: must be finite"):
        CubicSpringModel(0.5, 0.0, 1e5, math.nan)


SPD = np.array([[2.0, 0.5], [0.5, 1.0]])


@pytest.mark.parametrize(
    "M, C, K, message",
    [
        (
            [[1.0, 0.2], [0.0, 1.0]],
            np.zeros((2, 2)),
            SPD,
            r"M \(mass matrix\) = a matrix with max\|A - A\^T\| = 0.2: must be symmetric",
        ),
        (
            [[1.0, 0.0], [0.0, 0.0]],
            np.zeros((2, 2)),
            SPD,
            r"M \(mass matrix\) = a matrix with smallest eigenvalue 0: must be positive definite",
        ),
        (
            [[1.0, 2.0], [2.0, 1.0]],
            np.zeros((2, 2)),
            SPD,
            r"M \(mass matrix\) = a matrix with smallest eigenvalue -1: must be positive definite",
        ),
        (
            [[-1.0]],
            [[0.0]],
            [[1.0]],
            r"M \(mass matrix\) = a matrix with smallest eigenvalue -1: must be positive definite",
        ),
        (
            SPD,
            [[0.0, 1.0], [-1.0, 0.0]],
            SPD,
            r"C \(damping matrix\) = a matrix with max\|A - A\^T\| = 2: must be symmetric",
        ),
        (
            SPD,
            [[1.0, 2.0], [2.0, 1.0]],
            SPD,
            r"C \(damping matrix\) = a matrix with smallest eigenvalue -1: must be positive semi-definite",
        ),
        (
            SPD,
            np.zeros((2, 2)),
            [[-3.0, 0.0], [0.0, 1.0]],
            r"K \(stiffness matrix\) = a matrix with smallest eigenvalue -3: must be positive semi-definite",
        ),
        (SPD, np.zeros((3, 3)), SPD, r"C \(damping matrix\) = a 3x3 matrix: must be 2x2 to match the mass matrix"),
        (
            SPD,
            np.zeros((2, 2)),
            [[1.0]],
            r"K \(stiffness matrix\) = a 1x1 matrix: must be 2x2 to match the mass matrix",
        ),
        (
            [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            np.zeros((2, 2)),
            SPD,
            r"M \(mass matrix\) = an array of shape \(2, 3\): must be a non-empty square matrix",
        ),
        (
            np.zeros((0, 0)),
            np.zeros((0, 0)),
            np.zeros((0, 0)),
            r"M \(mass matrix\) = an array of shape \(0, 0\): must be a non-empty square matrix",
        ),
        (
            SPD,
            np.zeros((2, 2)),
            [[1.0, math.nan], [math.nan, 1.0]],
            r"K \(stiffness matrix\) = a matrix with non-finite entries: all entries must be finite",
        ),
        (
            SPD,
            np.zeros((2, 2)),
            [["a", "b"], ["c", "d"]],
            r"K \(stiffness matrix\) = .*: must be a square matrix of real numbers",
        ),
    ],
)
def test_linear_model_rejects_bad_matrices(M, C, K, message):
    with pytest.raises(StructureInputError, match=message):
        LinearModel(M, C, K)


def test_linear_model_accepts_round_off_asymmetry_and_a_rigid_body_mode():
    K = np.array([[1.0, -1.0], [-1.0, 1.0]])  # free-free: one zero eigenvalue
    M = SPD + np.array([[0.0, 1e-15], [0.0, 0.0]])
    model = LinearModel(M, np.zeros((2, 2)), K)
    assert np.array_equal(model.mass_matrix, model.mass_matrix.T)
    assert np.allclose(model.natural_frequencies()[0], 0.0, atol=1e-7)
    with pytest.raises(ValueError):
        model.mass_matrix[0, 0] = 5.0  # read-only


def test_callable_model_checks_its_functions():
    def force(q, v):
        return 2.0 * q

    def tangent(q, v):
        return (2.0 * np.eye(2), np.zeros((2, 2)))

    with pytest.raises(StructureInputError, match=r"force = 3.0: must be a callable"):
        CallableModel(np.eye(2), 3.0, tangent)
    with pytest.raises(StructureInputError, match=r"force\(q, v\) = an array of shape \(3,\): must have shape \(2,\)"):
        CallableModel(np.eye(2), lambda q, v: np.zeros(3), tangent)
    with pytest.raises(
        StructureInputError,
        match=r"tangent\(q, v\)\[1\] \(C_t\) = an array of shape \(1, 1\): must have shape \(2, 2\)",
    ):
        CallableModel(np.eye(2), force, lambda q, v: (np.eye(2), np.zeros((1, 1))))
    with pytest.raises(StructureInputError, match=r"M \(mass matrix\)"):
        CallableModel(-np.eye(2), force, tangent)


def test_callable_model_strain_energy_and_damping_defaults():
    k1, k3, c = 3.0, 5.0, 0.7
    model = CallableModel(
        [[1.0]],
        lambda q, v: k1 * q + k3 * q**3 + c * v,
        lambda q, v: (np.array([[k1 + 3 * k3 * q[0] ** 2]]), np.array([[c]])),
    )
    q, v = np.array([0.8]), np.array([-2.0])
    assert model.strain_energy(q) == pytest.approx(0.5 * k1 * 0.64 + 0.25 * k3 * 0.8**4, rel=1e-14)
    assert model.damping_force(q, v) == pytest.approx([c * -2.0], rel=1e-14)
    with_potential = CallableModel(
        [[1.0]], lambda q, v: q, lambda q, v: (np.eye(1), np.zeros((1, 1))), potential=lambda q: 42.0
    )
    assert with_potential.strain_energy(q) == 42.0


def hht(model=None, **overrides):
    return HHTStepper(model or piston_model(0.5, 0.01, 1e5), **overrides)


@pytest.mark.parametrize(
    "overrides, message",
    [
        ({"alpha": 0.1}, r"alpha = 0.1: must lie in \[-1/3, 0\]"),
        ({"alpha": -0.34}, r"alpha = -0.34: must lie in \[-1/3, 0\]"),
        ({"alpha": math.nan}, r"alpha = nan: must be finite"),
        ({"alpha": "0"}, r"alpha = '0': must be a real number"),
        ({"newton_tol": 0.0}, r"newton_tol = 0.0: must be > 0"),
        ({"newton_tol": -1e-9}, r"newton_tol = -1e-09: must be > 0"),
        ({"newton_max_iter": 0}, r"newton_max_iter = 0: must be an integer >= 1"),
        ({"newton_max_iter": 2.5}, r"newton_max_iter = 2.5: must be an integer >= 1"),
    ],
)
def test_stepper_rejects_bad_parameters(overrides, message):
    with pytest.raises(StructureInputError, match=message):
        hht(**overrides)


def test_stepper_accepts_the_ends_of_the_alpha_range():
    assert hht(alpha=-1.0 / 3.0).beta == pytest.approx(4.0 / 9.0)
    assert (hht(alpha=0.0).beta, hht(alpha=0.0).gamma) == (0.25, 0.5)


def test_stepper_rejects_something_that_is_not_a_model():
    with pytest.raises(StructureInputError, match=r"model = .*: must be a StructuralModel"):
        HHTStepper({"mass": 1.0})


def test_stepping_rejects_bad_arguments():
    stepper = hht(alpha=-0.1)
    state = stepper.initial_state(0.0, 0.0, 0.0, 0.0)
    cases = [
        (lambda: stepper.step(state, 0.0, 0.0, 0.0), r"dt = 0.0: must be > 0"),
        (lambda: stepper.step(state, -1e-3, 0.0, 0.0), r"dt = -0.001: must be > 0"),
        (lambda: stepper.step(state, math.nan, 0.0, 0.0), r"dt = nan: must be finite"),
        (lambda: stepper.step(state, 1e-3, math.nan, 0.0), r"load_n = nan: must be finite"),
        (lambda: stepper.step(state, 1e-3, "ten", 0.0), r"load_n = 'ten': must be 1 real number"),
        (
            lambda: stepper.step(state, 1e-3, 0.0, [1.0, 2.0]),
            r"load_np1 = an array of shape \(2,\): must have shape \(1,\)",
        ),
        (lambda: stepper.step("state", 1e-3, 0.0, 0.0), r"state = 'state': must be a StructureState with 1 DOF"),
        (lambda: stepper.advance(None, 1.0, 0.0, 0.0, 1e-3), r"state = None: must be a StructureState with 1 DOF"),
        (
            lambda: stepper.step(state, 1e-3, 0.0, np.zeros((1, 1))),
            r"load_np1 = an array of shape \(1, 1\): must have shape \(1,\)",
        ),
        (lambda: stepper.advance(state, -1.0, 0.0, 0.0, 1e-3), r"t_end = -1.0: must be >= the state's time t = 0.0"),
        (lambda: stepper.advance(state, 1.0, 0.0, 0.0, 0.0), r"max_step = 0.0: must be > 0"),
        (lambda: stepper.advance(state, 1.0, 0.0, math.inf, 1e-3), r"load_end = inf: must be finite"),
        (lambda: stepper.advance(state, 1.0, np.array([math.nan]), 0.0, 1e-3), r"load_start = nan: must be finite"),
        (lambda: stepper.advance(state, math.nan, 0.0, 0.0, 1e-3), r"t_end = nan: must be finite"),
        (
            lambda: stepper.initial_state(0.0, [0.0, 1.0], 0.0, 0.0),
            r"q0 = an array of shape \(2,\): must have shape \(1,\)",
        ),
        (lambda: stepper.initial_state(0.0, 0.0, math.nan, 0.0), r"v0 = \[nan\]: must be finite"),
        (lambda: stepper.initial_state(0.0, 0.0, 0.0, "x"), r"load0 = 'x': must be 1 real number"),
    ]
    for call, message in cases:
        with pytest.raises(StructureInputError, match=message):
            call()


def test_a_state_of_another_model_size_is_rejected():
    two = HHTStepper(LinearModel(np.eye(2), np.zeros((2, 2)), np.eye(2)))
    state = two.initial_state(0.0, [0.0, 0.0], [0.0, 0.0], [0.0, 0.0])
    with pytest.raises(StructureInputError, match="must be a StructureState with 1 DOF"):
        hht().step(state, 1e-3, 0.0, 0.0)


def test_loads_of_a_multi_dof_model_must_match_its_size_and_be_finite():
    stepper = HHTStepper(LinearModel(np.eye(3), np.zeros((3, 3)), np.eye(3)))
    state = stepper.initial_state(0.0, np.zeros(3), np.zeros(3), np.zeros(3))
    with pytest.raises(StructureInputError, match=r"load_n = an array of shape \(\): must have shape \(3,\)"):
        stepper.step(state, 0.1, 1.0, np.zeros(3))
    with pytest.raises(StructureInputError, match=r"load_end = \[0.0, nan, 0.0\]: must be finite"):
        stepper.advance(state, 1.0, np.zeros(3), [0.0, math.nan, 0.0], 0.1)
