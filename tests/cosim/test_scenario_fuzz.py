"""Property: a hostile scenario (mutated shipped scenarios and ``--set`` strings) is accepted or
refused with the documented ScenarioError (or the plan's CosimError), never another exception,
and never takes long (:mod:`scenario_fuzzing`)."""

import signal
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from scenario_fuzzing import hostile_case, outcome

#: the longest one case may take (resolving a scenario takes milliseconds; the plan reads FMU files)
CASE_SECONDS = 20


class _Hang(Exception):
    pass


def _alarm(signum, frame):
    raise _Hang(f"a case took more than {CASE_SECONDS} s")


@pytest.mark.slow
@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(hostile_case())
def test_hostile_scenarios_give_only_scenario_errors(case):
    raw, data, sets = case
    previous = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(CASE_SECONDS)
    try:
        with tempfile.TemporaryDirectory() as tmp:
            assert outcome(raw, data, sets, Path(tmp)) in ("accepted", "ScenarioError", "CapabilityError")
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
