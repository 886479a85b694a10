"""StructureState is an immutable value, so rollback is keeping an old state; replays are exact."""

import copy
import math
import pickle

import numpy as np
import pytest

from structure import CubicSpringModel, HHTStepper, StructureInputError, StructureState, piston_model


def test_state_copies_its_inputs_and_cannot_be_changed():
    q = np.array([1.0, 2.0])
    state = StructureState(0.5, q, [0.0, 0.0], [3.0, 4.0], load_work=1.0, damping_work=0.25)
    q[0] = 99.0
    assert state.q[0] == 1.0
    with pytest.raises(ValueError):
        state.q[0] = 5.0
    with pytest.raises(ValueError):
        state.a[:] = 0.0
    for name in ("t", "q", "load_work", "_x"):
        with pytest.raises(AttributeError, match="immutable"):
            setattr(state, name, 1.0)
    with pytest.raises(AttributeError):
        del state.t
    assert (state.t, state.n_dof, state.load_work, state.damping_work) == (0.5, 2, 1.0, 0.25)


def test_state_equality_is_exact_and_pickling_round_trips():
    state = StructureState(0.1, [1.0], [2.0], [3.0], 0.5, 0.25)
    assert state == StructureState(0.1, 1.0, 2.0, 3.0, 0.5, 0.25)
    assert state != StructureState(0.1, [1.0 + 1e-16 * 4], [2.0], [3.0], 0.5, 0.25)
    assert state != StructureState(0.1, [1.0], [2.0], [3.0], 0.5, 0.0)
    assert copy.copy(state) is state and copy.deepcopy(state) is state
    restored = pickle.loads(pickle.dumps(state))
    assert restored == state and restored is not state
    assert "StructureState(t=0.1" in repr(state)


@pytest.mark.parametrize(
    "arguments, message",
    [
        ((0.0, [1.0, 2.0], [0.0], [0.0]), r"v = an array of shape \(1,\): must have shape \(2,\)"),
        ((0.0, [[1.0]], [0.0], [0.0]), r"q = an array of shape \(1, 1\): must be a non-empty vector"),
        ((0.0, [], [], []), r"q = an array of shape \(0,\): must be a non-empty vector"),
        ((math.nan, [1.0], [0.0], [0.0]), r"t = nan: must be finite"),
        ((0.0, [1.0], [math.inf], [0.0]), r"v = \[inf\]: must be finite"),
    ],
)
def test_state_rejects_bad_values(arguments, message):
    with pytest.raises(StructureInputError, match=message):
        StructureState(*arguments)


@pytest.mark.parametrize(
    "model", [piston_model(0.5, 0.01, 1e5), CubicSpringModel(0.5, 0.01, 1e5, 1e9)], ids=["linear", "cubic"]
)
def test_rollback_replays_bit_identically_whatever_happened_in_between(model):
    stepper = HHTStepper(model, alpha=-0.05)

    def load(t):
        return -2e3 * math.sin(500.0 * t)

    H = 1e-4
    state = stepper.initial_state(0.0, 0.001, 0.0, load(0.0))
    for n in range(20):
        state = stepper.advance(state, (n + 1) * H, load(n * H), load((n + 1) * H), max_step=H / 3)
    checkpoint = state

    def run(start):
        s = start
        for n in range(20, 40):
            s = stepper.advance(s, (n + 1) * H, load(n * H), load((n + 1) * H), max_step=H / 3)
        return s

    first = run(checkpoint)
    # Something else in between: many other step sizes (evicting any cached propagator) ...
    for k in range(1, 60):
        stepper.step(checkpoint, H * (1 + k / 7), 0.0, 1.0)
    second = run(checkpoint)
    assert first == second  # ... and the replay is bit-identical
    assert first != checkpoint


def test_advance_to_the_current_time_returns_the_same_state():
    stepper = HHTStepper(piston_model(0.5, 0.01, 1e5))
    state = stepper.initial_state(0.25, 0.0, 1.0, 0.0)
    assert stepper.advance(state, 0.25, 0.0, 5.0, max_step=1e-3) is state
