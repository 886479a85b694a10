"""The structure's energies the master computes for an FMU that reports none."""

from types import SimpleNamespace

import numpy as np
import pytest
from cosim_testing import seed

from cosim.master import run
from cosim.results import read_results
from cosim.structure_energy import StructureEnergy


def test_the_meter_reads_outputs_or_computes_from_the_model():
    system = SimpleNamespace(q=0.3, v=-2.0, dissipated=0.125)
    computed = StructureEnergy(
        outputs={}, mass=0.5, stiffness=1.0e3, stiffness_cubic=4.0e4, damping=0.1, rest_position=0.25
    )
    dq = 0.3 - 0.25
    assert computed.meter([], [], system)() == pytest.approx(
        (0.5 * 0.5 * 4.0, 0.5e3 * dq**2 + 1.0e4 * dq**4, 0.125), rel=1e-15
    )
    assert computed.dissipation_coefficient == 0.1
    values = [1.0, 2.0, 7.0, 8.0, 9.0]
    reported = StructureEnergy(outputs={"kinetic": "E", "potential": "P", "dissipated": "D"})
    assert reported.meter(["s", "v", "E", "P", "D"], values, system)() == (7.0, 8.0, 9.0)
    assert reported.dissipation_coefficient == 0.0  # the FMU reports it: the master integrates nothing
    values[2] = 70.0  # the meter reads the array the outputs land in, every call
    assert reported.meter(["s", "v", "E", "P", "D"], values, system)()[0] == 70.0
    missing = StructureEnergy(outputs={}, missing=("the kinetic energy: no mass",))
    with pytest.raises(ValueError, match="not available: the kinetic energy: no mass"):
        missing.meter([], [], system)


def test_the_dissipated_energy_survives_the_rollbacks_of_implicit_coupling(standins, tmp_path):
    """The exact oscillator stand-in reports no energies: the master computes them, D by the
    trapezoidal rule over the accepted steps only (every iteration of a step restores it)."""
    c, k, m = 0.5, 1.0e4, 1.0e-3
    out = tmp_path / "implicit.h5"
    scenario = seed(
        "end_time=1.0e-3",
        f"structure.fmu={standins['oscillator']}",
        "structure.input_hold=linear",
        "structure.variables={force: force, displacement: displacement, velocity: velocity, "
        "acceleration: acceleration}",
        f"structure.parameters={{mass: {m}}}",
        "structure.parameter_names={mass: mass, stiffness: stiffness, damping: damping}",
        f"structure.effects={{spring: {{stiffness: {k}}}, damping: {{coefficient: {c}}}}}",
        "output.snapshot_times=[]",
        "coupling.strategy=implicit",
        "coupling.step=2e-5",
    )
    summary = run(
        scenario,
        out,
        progress=False,
        fluid_fmu=standins["gas"],
        extra_parameters={"fluid": {"p0": 2.0e5, "impedance": 400.0}},
    )
    assert summary.complete, summary.reason
    res = read_results(out)
    iterations = res["strategy/iterations"]
    assert np.min(iterations) >= 2  # every step was evaluated more than once
    t, q, v = res["interface/time"], res["interface/displacement"], res["interface/velocity"]
    trapezoid = np.concatenate([[0.0], np.cumsum(0.5 * c * np.diff(t) * (v[:-1] ** 2 + v[1:] ** 2))])
    assert trapezoid[-1] > 1e-6
    np.testing.assert_allclose(res["energy/structure/dissipated"], trapezoid, rtol=1e-12, atol=1e-18)
    np.testing.assert_allclose(res["energy/structure/kinetic"], 0.5 * m * v**2, rtol=1e-14)
    np.testing.assert_allclose(res["energy/structure/potential"], 0.5 * k * q**2, rtol=1e-14)
