"""FMI 3.0: the C structure built against the FMI 3.0 headers runs the seed case like its FMI 2.0 build.

Held, both builds compute the same numbers bit for bit; ramped (FMI 2.0: the force's derivative
by fmi2SetRealInputDerivatives; FMI 3.0: the force set by the master at every intermediate update
the FMU asks for) they agree to round-off. State saving is judged from FMI 3.0's own flag.
"""

import fmpy
import numpy as np
import pytest
from cosim_testing import ROOT

from cosim.errors import CapabilityError
from cosim.fmi import FMU, describe_fmu
from cosim.master import run
from cosim.results import read_results
from cosim.scenario import load_scenario
from fmus.build import ensure_fmu

C_SCENARIO = ROOT / "scenarios" / "seed_piston_c_structure.yaml"
SHORT = ["end_time=2.0e-3", "fluid.n_particles=200", "output.snapshot_times=[]"]


@pytest.mark.slow
@pytest.mark.parametrize("hold", ["constant", "linear"])
def test_fmi3_build_gives_the_fmi2_builds_piston_history(project_fmus, tmp_path, hold):
    histories, calls = {}, {}
    for name in ("c_structure", "c_structure3"):
        out = tmp_path / f"{name}.h5"
        summary = run(
            load_scenario(C_SCENARIO, SHORT + [f"structure.fmu={name}", f"structure.input_hold={hold}"]),
            out,
            progress=False,
        )
        assert summary.complete, summary.reason
        histories[name] = read_results(out)["interface/displacement"]
        calls[name] = summary.fmu_calls["structure"]
    q2, q3 = histories["c_structure"], histories["c_structure3"]
    assert np.max(np.abs(q2)) > 1e-3
    assert calls["c_structure3"]["fmi3DoStep"] == calls["c_structure"]["fmi2DoStep"] == 200
    if hold == "constant":
        assert np.array_equal(q2, q3)
        assert "fmi2SetRealInputDerivatives" not in calls["c_structure"]
    else:
        np.testing.assert_allclose(q3, q2, rtol=0, atol=1e-12 * np.max(np.abs(q2)))
        assert calls["c_structure"]["fmi2SetRealInputDerivatives"] == 200
        # h_max = 1e-6 in steps of 1e-5: each step asks F at its start, then each of its 10 RK4 sub-steps
        # at its midpoint and its end; besides, one set per step before it and two at initialisation
        assert calls["c_structure3"]["fmi3SetFloat64"] == 200 * (1 + 20) + 200 + 2


def test_fmi3_build_runs_under_fmpy_and_declares_its_flags_in_fmi3_terms():
    path = ensure_fmu("c_structure3")
    result = fmpy.simulate_fmu(str(path), stop_time=0.01, output_interval=1e-3, start_values={"F": 100.0})
    reference = fmpy.simulate_fmu(
        str(ensure_fmu("c_structure")), stop_time=0.01, output_interval=1e-3, start_values={"F": 100.0}
    )
    assert np.array_equal(result["s"], reference["s"]) and abs(result["s"][-1]) > 1e-4
    fmu = FMU(path)
    assert fmu.fmi_version == "3.0" and fmu.flag_name("canGetAndSetFMUstate") == "canGetAndSetFMUState"
    assert fmu.interpolation_support("F") is None and fmu.capabilities["providesIntermediateUpdate"]
    text = describe_fmu(fmu)
    assert "FMI 3.0 co-simulation" in text and "providesIntermediateUpdate               yes" in text
    assert "platforms: x86_64-linux, sources (this machine loads binaries/x86_64-linux)" in text
    assert "canInterpolateInputs" not in text


def test_state_saving_strategy_names_the_fmi3_flag(project_fmus, tmp_path):
    with pytest.raises(CapabilityError) as info:
        run(
            load_scenario(C_SCENARIO, SHORT + ["structure.fmu=c_structure3", "coupling.strategy=implicit"]),
            tmp_path / "never.h5",
            progress=False,
        )
    assert "needs canGetAndSetFMUState=\"true\" but the structure FMU 'c_structure3' (c_structure3.fmu)" in str(
        info.value
    )
