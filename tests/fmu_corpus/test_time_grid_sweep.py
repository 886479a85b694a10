"""Every doStep starts exactly at the FMU's time and the last ends exactly at the stop time.

Swept over 1000 end-time/step combinations (end times written as a user writes them, decimal
multiples of the step; start times 0 and 1e-3), across the serial staggered and the sub-cycled
strategies with 1-4 sub-steps per side: the structure is the OpenModelica-like corpus FMU, which
refuses a step that does not start exactly at its time or ends past its stop time by any amount,
driven through cosim.fmi and the master's coupled system; the fluid is a stand-in holding the same
two rules in Python.
"""

from decimal import Decimal

import pytest

from cosim.coupled import CoupledSystem, Side, Transform
from cosim.errors import FMUCallError
from cosim.fmi import FMU
from cosim.strategies.staggered import SerialStaggered, SubCycled
from cosim.time_grid import TimeGrid

STEPS = ("1e-5", "2e-5", "2.5e-5", "3e-5", "7e-6", "1.1e-4")
STARTS = {"0": range(1, 101), "1e-3": range(1, 201, 3)}  #: start time -> the step multiples swept


class StrictFluid:
    """A fluid side whose clock follows FMI's rules: each step starts on it, none passes the stop."""

    def __init__(self, start, stop):
        self.time, self.stop, self.steps = start, stop, 0
        self.inputs, self.outputs, self.starts = [0.0, 0.0], [1.0e5], None
        self.output_names = ["wall_pressure"]
        self.exchange = self

    def step(self, t, h):
        assert t == self.time, f"doStep from {t!r}, the fluid is at {self.time!r}"
        assert t + h <= self.stop, f"doStep to {t + h!r} passes the stop time {self.stop!r}"
        self.time, self.steps = t + h, self.steps + 1
        return self.outputs


def _combinations():
    for start, multiples in STARTS.items():
        for step in STEPS:
            for k in multiples:
                end = Decimal(start) + k * Decimal(step)
                yield float(start), float(step), float(str(end)), k


def _naive_overshoots(start, step, end, n):
    """Whether ``t_start + n H`` stepping by H lands anywhere but exactly on ``end``."""
    return start + (n - 1) * step + step != end


@pytest.mark.slow
def test_sweep_every_step_starts_on_the_fmus_clock_and_the_last_ends_at_the_stop_time(corpus):
    fmu = FMU(corpus["om_oscillator"])
    strategies = [SerialStaggered(predictor="second_order")] + [
        SubCycled(predictor="first_order", fluid_substeps=f, structure_substeps=s) for f, s in ((2, 1), (1, 3), (4, 2))
    ]
    combos = list(_combinations())
    assert len(combos) >= 1000
    naive_failures = 0
    try:
        for i, (start, step, end, n) in enumerate(combos):
            strategy = strategies[i % len(strategies)]
            naive_failures += _naive_overshoots(start, step, end, n)
            inst = fmu.instantiate("structure")
            try:
                inst.setup(start, end)
                inst.enter_initialization()
                inst.set_values({"m1": 0.5, "k1": 1.0e5, "c1": 0.01})
                inst.exit_initialization()
                fluid = StrictFluid(start, end)
                system = CoupledSystem(
                    fluid,
                    Side(inst, ["F"], ["x1", "v1", "a1"], []),
                    {"structure.force": Transform(-0.01, 1000.0)},
                    start,
                    step,
                    linear_hold=False,
                    t_end=end,
                )
                system.initialise(1.0e5, 0.0, 0.0, 0.0, 0.0)
                strategy.start(system)
                for k in range(system.grid.n_steps):
                    strategy.step(system, k)
                    system.commit()
                assert system.grid.n_steps == n
                assert fluid.time == end and system.time(n) == end
                substeps = getattr(strategy, "structure_substeps", 1)
                assert inst.counts["fmi2DoStep"] == n * substeps
                inst.terminate()
            finally:
                inst.free()
    finally:
        fmu.close()
    # the sweep covers the failure it guards against: plain t_start + n H stepping overshoots here
    assert naive_failures > 150, naive_failures


def test_the_strict_fmu_refuses_a_step_past_its_stop_time_by_one_ulp(corpus):
    """The guard above is real: from t_2999 = 2999 * 1e-5 a step of H = 1e-5 ends at
    0.030000000000000002, one ulp past the stop time 0.03: refused. The master's last step is
    the exact h with t_2999 + h == 0.03."""
    grid = TimeGrid(0.0, 1e-5, 0.03)
    fmu = FMU(corpus["om_oscillator"])
    inst = fmu.instantiate("structure")
    try:
        inst.setup(0.0, 0.03)
        inst.enter_initialization()
        inst.exit_initialization()
        for n in range(2999):
            inst.do_step(grid.time(n), grid.step(n))
        assert grid.time(2999) + 1e-5 == 0.030000000000000002
        with pytest.raises(
            FMUCallError, match=r"the step to 0.030000000000000002 ends after stopTime 0.02999999999999999"
        ):
            inst.do_step(grid.time(2999), 1e-5)
    finally:
        inst.free()
        fmu.close()
