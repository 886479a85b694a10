"""Hard cases for the solver alone: strong contacts, collapse, non-physical states, the energy
forms and time step, wall pressures at shocks and withdrawals, the repulsion's time step."""

import numpy as np
import pytest
from fluid_test_support import assert_physical, fig7_config, sod_config

from fluid import ENERGY_EQUATIONS, WALL_PRESSURES, FluidConfig, GasRegion, SimulationError, SPHSolver, WallPath
from fluid.riemann import GasState, piston_shock, solve_riemann

# Toro's test 3 type: the pressure ratio 1e4 of scenarios/hard/strong_shock.yaml
COLD, HOT = (1.0, 0.0, 1e2), (1.0, 0.0, 1e6)


def strong_contact(n=300, **overrides):
    return SPHSolver(
        FluidConfig(regions=(GasRegion(0.0, 0.5, *COLD), GasRegion(0.5, 1.0, *HOT)), n_particles=n, **overrides)
    )


def exact_reflected_pressure():
    incident = solve_riemann(COLD, HOT)
    post = GasState(incident.rho_star_left, incident.u_star, incident.p_star)
    return piston_shock(post, 0.0, gas_side="right").behind.p


def test_compatible_energy_keeps_the_cold_side_of_a_strong_contact_positive_and_ordered():
    solver = strong_contact()
    solver.advance(6e-4)
    assert_physical(solver)
    assert np.all(np.diff(solver.fields()["x"]) > 0)
    # the cold gas ahead of the shock keeps its energy: nothing drains it
    assert solver.diagnostics()["min_e"] == pytest.approx(COLD[2] / (0.4 * COLD[0]), rel=1e-6)


def test_the_papers_energy_equation_stops_at_the_strong_contact_with_the_reason():
    solver = strong_contact(energy_equation="eq22")
    with pytest.raises(SimulationError) as info:
        solver.advance(6e-4)
    text = str(info.value)
    # the last cold particle (149) goes to e < 0 in the first step, and the message says why
    assert "particle 149" in text and "e = -" in text
    assert "'eq22'" in text and "energy_equation='compatible'" in text


@pytest.mark.parametrize("energy", sorted(ENERGY_EQUATIONS))
def test_every_energy_equation_conserves_a_closed_tubes_energy_to_round_off(energy):
    solver = SPHSolver(sod_config(200, energy_equation=energy))
    e0 = solver.diagnostics()["total_energy"]
    solver.advance(0.6)  # waves reflected from both walls several times
    assert_physical(solver)
    assert abs(solver.diagnostics()["total_energy"] / e0 - 1.0) < 1e-13


def test_the_conservative_energy_step_removes_the_runge_kutta_energy_error_of_a_strong_shock():
    errors = {}
    for conservative in (False, True):
        solver = strong_contact(conservative_energy_step=conservative)
        e0 = solver.diagnostics()["total_energy"]
        solver.advance(6e-4)
        errors[conservative] = abs(solver.diagnostics()["total_energy"] / e0 - 1.0)
    # measured: 1.4e-5 with stage velocities, round-off with the step's mean velocity
    assert errors[False] > 1e-6
    assert errors[True] < 1e-13


def test_a_collapsing_time_step_stops_with_time_particle_state_and_cause():
    # the strong shock's reflection shrinks the step to 0.058 of the initial one (measured, by
    # 1 ms): with a threshold of 0.1 that is a "collapse", which must stop the run at once and
    # say where and why
    solver = strong_contact(min_step_fraction=0.1)
    with pytest.raises(SimulationError) as info:
        solver.advance(1e-3)
    text = str(info.value)
    assert text.startswith("time step collapse: dt = ")
    assert "below min_step_fraction = 0.1 of the initial CFL step" in text
    assert " at t = " in text and "particle " in text and "rho = " in text
    assert "Likely cause: " in text
    assert 6e-4 < solver.t < 1e-3
    assert solver.diagnostics()["smallest_step"] >= 0.1 * solver.diagnostics()["initial_step"]


@pytest.mark.parametrize("field, value", [("e", np.nan), ("v", np.inf), ("e", -1.0)])
def test_a_non_physical_state_stops_with_a_named_particle_not_nans(field, value):
    solver = SPHSolver(FluidConfig(regions=(GasRegion(0.0, 1.0, 1.0, 0.0, 1.0),), n_particles=50))
    getattr(solver._ws, field)[10] = value
    with pytest.raises(SimulationError, match=r"particle \d+ \(x = .*\)\. Likely cause: "):
        solver.advance(0.01)


def test_a_division_by_zero_in_a_kernel_is_a_simulation_error():
    solver = SPHSolver(FluidConfig(regions=(GasRegion(0.0, 1.0, 1.0, 0.0, 1.0),), n_particles=50, density="continuity"))
    solver._ws.rho[5] = 0.0  # h = h0 rho0 / rho in (24)
    with pytest.raises(SimulationError, match="ZeroDivisionError .*particle 5 "):
        solver.advance(0.01)


def test_min_step_fraction_and_energy_step_factor_are_validated():
    for key, value in (
        ("min_step_fraction", 1.0),
        ("min_step_fraction", -0.1),
        ("energy_step_factor", 0.0),
        ("energy_step_factor", 1.5),
    ):
        with pytest.raises(ValueError, match=f"{key} = "):
            sod_config(50, **{key: value})
    with pytest.raises(ValueError, match="energy_equation = 'eq23': allowed are"):
        sod_config(50, energy_equation="eq23")
    with pytest.raises(ValueError, match="wall_pressure = 'extrapolated': allowed are"):
        sod_config(50, wall_pressure="extrapolated")


@pytest.mark.slow
def test_the_strong_reflection_load_is_the_exact_one_with_the_ghost_push():
    exact = exact_reflected_pressure()
    loads = {}
    for estimate in ("ghost_pressure", "mls"):
        solver = strong_contact(left_wall="moving", wall_pressure=estimate)
        solver.advance(7.5e-4, left=WallPath.at_rest(0.0, 7.5e-4, 0.0))  # reflected at 0.672 ms
        loads[estimate] = solver.wall_pressure("left")
    assert loads["ghost_pressure"] == pytest.approx(exact, rel=0.005)
    # the first particles' pressure oscillates after the reflection: the fit overshoots
    assert loads["mls"] > 1.2 * exact


@pytest.mark.parametrize("estimate", sorted(WALL_PRESSURES))
def test_wall_pressures_at_a_fast_withdrawal_are_never_negative_except_the_plain_fit(estimate):
    # a piston withdrawn at 2.67 c from gas at rest (scenarios/hard/near_vacuum.yaml)
    solver = SPHSolver(
        FluidConfig(
            regions=(GasRegion(0.0, 1.0, 1.0, 0.0, 1e5),), n_particles=300, left_wall="moving", wall_pressure=estimate
        )
    )
    lowest, h = np.inf, 1e-5
    for n in range(40):
        t0, t1 = n * h, (n + 1) * h
        solver.advance(t1, left=WallPath.linear(t0, t1, -1e3 * t0, -1e3 * t1, -1e3, -1e3))
        lowest = min(lowest, solver.wall_pressure("left"))
    assert_physical(solver)
    if estimate == "mls":
        assert lowest < -1e4  # what the hard case found: -4.4e4 Pa
    else:
        assert lowest >= 0.0


@pytest.mark.slow
def test_the_repulsion_does_not_restrict_the_step_of_particles_it_does_not_push():
    steps = {}
    for effects in ({}, {"wall_repulsion": {}}):
        solver = SPHSolver(
            fig7_config(
                500,
                effects={
                    "artificial_viscosity": {},
                    "mirror_particles": {},
                    "variable_smoothing_length": {},
                    **effects,
                },
            )
        )
        solver.advance(2e-3)
        assert_physical(solver)
        steps[bool(effects)] = solver.steps
    # measured: 2.3x the steps when any particle inside r0 set the full stiffness; now +2 %
    # (the contact limit of the first particle as the smeared shock's foot reaches the wall)
    assert steps[True] <= 1.05 * steps[False]


def test_the_repulsion_signal_speed_follows_its_force():
    config = FluidConfig(regions=(GasRegion(0.0, 1.0, 1.0, 0.0, 1.0),), n_particles=100, effects={"wall_repulsion": {}})
    solver = SPHSolver(config)
    ws = solver._ws
    ws.x[0] = 0.6 * 0.005  # 0.6 r0 from the left wall
    solver._particle_set()
    solver._rates()
    repulsion = solver._ws.wall_force[0] / ws.m[0]
    # the force criterion's signal speed, apart from the CFL condition's (sound speed here)
    assert ws.force_signal[0] == pytest.approx(np.sqrt(ws.h[0] * abs(repulsion)), rel=1e-12)
    assert ws.signal[0] == ws.c[0]
    assert ws.force_signal[1] == 0.0 and ws.signal[1] == ws.c[1]  # outside r0: no limit


def test_a_piston_driven_in_at_mach_two_with_repulsion_stays_physical_and_impermeable():
    config = FluidConfig(
        regions=(GasRegion(0.0, 1.0, 1.0, 0.0, 1.0),),
        n_particles=200,
        left_wall="moving",
        effects={
            "artificial_viscosity": {},
            "mirror_particles": {},
            "variable_smoothing_length": {},
            "wall_repulsion": {},
        },
    )
    solver = SPHSolver(config)
    speed = 2.0 * np.sqrt(1.4)
    for n in range(20):
        t0, t1 = 0.01 * n, 0.01 * (n + 1)
        solver.advance(t1, left=WallPath.linear(t0, t1, speed * t0, speed * t1, speed, speed))
        d = solver.diagnostics()
        assert d["particles_outside"] == 0 and d["max_penetration"] == 0.0
    assert_physical(solver)


def test_particles_outside_counts_and_measures_every_particle_beyond_a_wall():
    solver = SPHSolver(FluidConfig(regions=(GasRegion(0.0, 1.0, 1.0, 0.0, 1.0),), n_particles=50))
    d = solver.diagnostics()
    assert d["particles_outside"] == 0 and d["max_penetration"] == 0.0
    ws = solver._ws
    ws.x[0], ws.x[49] = -0.003, 1.01
    d = solver.diagnostics()
    assert d["particles_outside"] == 2
    assert d["max_penetration"] == pytest.approx(0.01, rel=1e-12)


def test_the_stage_record_keeps_earlier_stages_when_its_ghost_rows_grow():
    from types import SimpleNamespace

    from fluid import compiled
    from fluid.conservative_step import StageRecord

    record = StageRecord(2, 3)
    pairs = SimpleNamespace(
        i=np.zeros(1, dtype=np.int64), j=np.zeros(1, dtype=np.int64), ea=np.zeros(1), eb=np.zeros(1), count=0
    )
    for k, n_ghosts in ((0, 5), (1, 40)):
        ws = SimpleNamespace(
            pairs=pairs,
            v=np.arange(3.0) + k,
            n_real=3,
            n_total=3 + n_ghosts,
            ghost_src=np.arange(n_ghosts) % 3,
            ghost_side=np.arange(n_ghosts) % 2,
            kernels=compiled,
            parallel=False,
        )
        record.keep(k, ws)
    assert record.ghost_src.shape[1] >= 40
    assert list(record.n_ghosts) == [5, 40]
    assert np.array_equal(record.ghost_src[0, :5], np.arange(5) % 3)
    assert np.array_equal(record.ghost_side[1, :40], np.arange(40) % 2)
    assert np.array_equal(record.v, [[0.0, 1.0, 2.0], [1.0, 2.0, 3.0]])


@pytest.mark.parametrize("integrator", ["ssp_rk2", "ssp_rk3"])
def test_the_conservative_step_is_exact_with_a_moving_wall_and_every_integrator(integrator):
    # the gas's energy change equals the work the wall did on it, to round-off
    solver = SPHSolver(fig7_config(300, left_wall="moving", integrator=integrator))
    e0 = solver.diagnostics()["total_energy"]
    solver.advance(4e-4, left=WallPath.hermite(0.0, 4e-4, 0.0, 8e-3, 0.0, 30.0))
    d = solver.diagnostics()
    gained = d["total_energy"] - e0
    assert abs(gained - d["wall_work_left"]) < 1e-12 * e0
    assert d["wall_work_left"] > 3e-4 * e0  # and the wall did push (measured 6.4e-4)


def test_a_wall_accelerating_into_the_gas_within_one_step_cannot_overtake_a_particle():
    # from rest to 6 c within 1e-5 s, in one advance whose start sees the wall at rest (a trial
    # iterate of an implicit coupling with a very light piston): measured before the wall's
    # approach limit, particle 0 ended behind the wall after the first 5 us CFL step
    solver = SPHSolver(FluidConfig(regions=(GasRegion(0.0, 1.0, 1.0, 0.0, 1e5),), n_particles=200, left_wall="moving"))
    speed = 6.0 * np.sqrt(1.4e5)
    path = WallPath.hermite(0.0, 1e-5, 0.0, 0.5 * speed * 1e-5, 0.0, speed)
    assert path.velocity_range() == pytest.approx((0.0, speed))
    solver.advance(1e-5, left=path)
    d = solver.diagnostics()
    assert d["particles_outside"] == 0
    assert_physical(solver)
    assert d["smallest_step"] < 0.5 * d["initial_step"]  # the approach, not (26), set the step


def test_a_particle_beyond_a_wall_stops_the_run_naming_it():
    solver = SPHSolver(FluidConfig(regions=(GasRegion(0.0, 1.0, 1.0, 0.0, 1.0),), n_particles=50))
    solver._ws.x[0] = -1e-3
    with pytest.raises(
        SimulationError, match="impermeability lost: a particle is at or beyond the left wall .*particle 0 "
    ):
        solver.advance(0.01)


@pytest.mark.parametrize("kind", ["linear", "hermite"])
def test_wall_path_velocity_range_bounds_every_velocity_on_the_path(kind):
    path = getattr(WallPath, kind)(0.0, 2.0, 0.0, 5.0, -1.0, 2.0)
    low, high = path.velocity_range()
    samples = [path.at(t)[1] for t in np.linspace(0.0, 2.0, 2001)]
    assert low <= min(samples) + 1e-12 and max(samples) <= high + 1e-12
    assert min(samples) == pytest.approx(low, abs=1e-5) and max(samples) == pytest.approx(high, abs=1e-5)
