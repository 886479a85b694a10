"""What the master may still call on an FMU after a failed call, in FMI 2.0 and FMI 3.0 alike.

After a call returned Error the instance is freed but not terminated; after Fatal nothing is
called on it again, FreeInstance included. The other FMUs of the run are healthy: they are
terminated and freed. The C structure FMU returns Error of itself (a solution that became
non-finite); no project FMU returns Fatal, so one of its doStep functions is wrapped to return
Fatal once it has computed the step (the status an FMU whose computation broke down sends).
"""

import json

import pytest
from cosim_testing import ROOT

import cosim.fmi.description as description
from cosim.errors import CosimError, FMUCallError
from cosim.fmi import FMU
from cosim.fmi.instance import ABANDONED
from cosim.master import run
from cosim.results import read_results
from cosim.scenario import load_scenario
from fmus.build import ensure_fmu

C_SCENARIO = ROOT / "scenarios" / "seed_piston_c_structure.yaml"
SHORT = ["end_time=1.0e-4", "fluid.n_particles=100", "output.snapshot_times=[]"]
#: a cubic spring so soft that the first step's displacement overflows: the FMU returns Error
OVERFLOW = "structure.effects.spring={stiffness: 1.0e5, stiffness_cubic: -1.0e300}"
VERSIONS = {"c_structure": "fmi2", "c_structure3": "fmi3"}


def calls_in(out):
    attrs = read_results(out)["attrs"]
    assert not attrs["complete"]
    return attrs["reason"], json.loads(attrs["fmu_calls"])


def assert_fluid_terminated_and_freed(calls):
    assert calls["fluid"]["fmi2Terminate"] == 1 and calls["fluid"]["fmi2FreeInstance"] == 1


@pytest.mark.parametrize("name", sorted(VERSIONS))
def test_an_fmu_that_returned_error_is_freed_not_terminated(project_fmus, tmp_path, name):
    fmi = VERSIONS[name]
    out = tmp_path / "run.h5"
    with pytest.raises(FMUCallError, match=f"FMU 'structure': {fmi}DoStep returned {fmi}Error at t = 0 s"):
        run(load_scenario(C_SCENARIO, SHORT + [f"structure.fmu={name}", OVERFLOW]), out, progress=False)
    reason, calls = calls_in(out)
    assert f"{fmi}Error" in reason and "the solution became non-finite" in reason
    assert f"{fmi}Terminate" not in calls["structure"] and calls["structure"][f"{fmi}FreeInstance"] == 1
    assert_fluid_terminated_and_freed(calls)


class FatalAfterStep:
    """An FMU's function table whose doStep computes the step, then returns Fatal; it records
    every Terminate and FreeInstance call made through it (``ends``)."""

    FATAL = 4  # fmi2Fatal, fmi3Fatal

    def __init__(self, functions, do_step):
        self._functions, self._do_step = functions, do_step
        self.ends = []

    def __getitem__(self, name):
        real = self._functions[name]
        if name == self._do_step:

            def fatal_step(*args):
                real(*args)
                return self.FATAL

            return fatal_step
        if name.endswith(("Terminate", "FreeInstance")):

            def recorded(*args):
                self.ends.append(name)
                return real(*args)

            return recorded
        return real


@pytest.fixture
def fatal_structure(monkeypatch):
    """The structure FMU's instance answers its first doStep with Fatal; the tables are returned."""
    tables = []
    instantiate = description.FMU.instantiate

    def patched(fmu, instance_name, *args, **kwargs):
        inst = instantiate(fmu, instance_name, *args, **kwargs)
        if instance_name == "structure":
            inst._fn = FatalAfterStep(inst._fn, f"fmi{fmu.fmi_version[0]}DoStep")
            tables.append(inst._fn)
        return inst

    monkeypatch.setattr(description.FMU, "instantiate", patched)
    return tables


@pytest.mark.parametrize("name", sorted(VERSIONS))
def test_after_fatal_nothing_is_called_on_that_fmu(project_fmus, tmp_path, fatal_structure, name):
    fmi = VERSIONS[name]
    out = tmp_path / "run.h5"
    abandoned = len(ABANDONED)
    with pytest.raises(FMUCallError, match=f"FMU 'structure': {fmi}DoStep returned {fmi}Fatal at t = 0 s"):
        run(load_scenario(C_SCENARIO, SHORT + [f"structure.fmu={name}"]), out, progress=False)
    reason, calls = calls_in(out)
    assert f"{fmi}Fatal" in reason
    assert fatal_structure[0].ends == []
    assert f"{fmi}Terminate" not in calls["structure"] and f"{fmi}FreeInstance" not in calls["structure"]
    assert len(ABANDONED) == abandoned + 1 and ABANDONED[-1].name == "structure"
    assert_fluid_terminated_and_freed(calls)


@pytest.mark.parametrize("name", sorted(VERSIONS))
def test_an_instance_refuses_every_call_after_fatal(project_fmus, name):
    fmi = VERSIONS[name]
    fmu = FMU(ensure_fmu(name))
    try:
        inst = fmu.instantiate("alone")
        inst._fn = FatalAfterStep(inst._fn, f"{fmi}DoStep")
        inst.setup(0.0, 1.0)
        inst.enter_initialization()
        inst.exit_initialization()
        assert inst.can_terminate and not inst.fatal
        with pytest.raises(FMUCallError, match=f"{fmi}Fatal"):
            inst.do_step(0.0, 1e-3)
        assert inst.fatal and not inst.can_terminate
        with pytest.raises(
            CosimError,
            match=f"FMU 'alone': {fmi}Terminate not called: the FMU returned "
            f"{fmi}Fatal earlier, after which FMI {fmu.fmi_version} allows no "
            "further call",
        ):
            inst.terminate()
        inst.free()
        inst.free()  # safe twice
        assert inst._fn.ends == [] and inst in ABANDONED
    finally:
        fmu.close()
