"""The energy balance and the guard's energy test with the corpus FMUs: the structure's energies
from the FMU's outputs where it has them, else from its mass, stiffness and damping; where neither
is known the summary says exactly why."""

import numpy as np
import pytest
from corpus_testing import MAPPINGS, SEED, SHORT, corpus_scenario

from cosim.errors import DivergenceError
from cosim.master import run
from cosim.plan import build_plan
from cosim.results import read_results
from cosim.scenario import load_scenario

M, K, C = 0.5, 1.0e5, 0.01  # the seed's piston (the corpus FMUs' start values)
RK4 = ("chatty_oscillator", "energy_oscillator", "flipped_piston")


@pytest.fixture(scope="module")
def runs(corpus, tmp_path_factory):
    """Every runnable corpus FMU on the short seed case: ``{name: (summary, results)}``."""
    folder = tmp_path_factory.mktemp("energy")
    out = {}
    for name in MAPPINGS:
        summary = run(corpus_scenario(corpus[name], name), folder / f"{name}.h5", progress=False)
        assert summary.complete, summary.reason
        out[name] = summary, read_results(folder / f"{name}.h5")
    return out


@pytest.mark.parametrize("name", sorted(MAPPINGS))
def test_the_balance_is_computed_with_every_corpus_fmu(runs, name):
    summary, res = runs[name]
    balance = summary.extras["energy_balance"]
    assert "not_available" not in balance
    error = res["energy/balance/balance_error"]
    terms = sum(
        res[f"energy/balance/{term}"]
        for term in (
            "fluid_time_integration",
            "wall_pressure_mismatch",
            "interface_energy",
            "structure_time_integration",
            "ambient_mismatch",
        )
    )
    np.testing.assert_allclose(terms, error, rtol=0, atol=1e-9 * balance["scale_J"])
    assert balance["relative_error"] < 1e-2  # the run closes its balance: the guard let it finish
    reported = name == "energy_oscillator"
    sources = balance["structure_energy"]
    assert sources["kinetic"] == (
        "FMU output Ekin" if reported else f"m v^2 / 2, m = 0.5 (parameter {MAPPING_MASS[name]})"
    )
    assert sources["potential"].startswith(
        "FMU output Epot" if reported else "k (q - r)^2 / 2 + k3 (q - r)^4 / 4, k = 100000 (structure.effects.spring"
    )


MAPPING_MASS = {"om_oscillator": "m1", "msl_mass": "mass1.m", "flipped_piston": "mass", "chatty_oscillator": "m"}


def test_computed_energies_match_the_ones_an_fmu_reports(runs):
    """chatty_oscillator and energy_oscillator are the same RK4 model: the master's m v^2/2 and
    k (q - r)^2/2 equal the FMU's own to round-off, its trapezoidal dissipation the FMU's RK4
    integral to within the quadrature error; the structure integrator's term is then that error."""
    computed, reported = runs["chatty_oscillator"][1], runs["energy_oscillator"][1]
    assert np.array_equal(computed["interface/displacement"], reported["interface/displacement"])
    for term in ("kinetic", "potential"):
        a, b = computed[f"energy/structure/{term}"], reported[f"energy/structure/{term}"]
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12 * np.max(b))
    np.testing.assert_array_equal(reported["energy/structure/dissipated"], reported["diagnostics/structure/Ediss"])
    d_master, d_fmu = computed["energy/structure/dissipated"], reported["energy/structure/dissipated"]
    assert d_fmu[-1] > 1e-4
    assert np.max(np.abs(d_master - d_fmu)) < 1e-3 * d_fmu[-1]
    structure = {name: np.max(np.abs(runs[name][1]["energy/balance/structure_time_integration"])) for name in RK4}
    assert structure["energy_oscillator"] < 1e-11
    assert structure["chatty_oscillator"] == pytest.approx(np.max(np.abs(d_master - d_fmu)), rel=0.1)
    # the axis flipped and the absolute position are the same oscillator: the same energies
    flipped = runs["flipped_piston"][1]
    for term in ("kinetic", "potential", "dissipated"):
        np.testing.assert_allclose(
            flipped[f"energy/structure/{term}"], computed[f"energy/structure/{term}"], rtol=1e-9, atol=1e-12
        )


@pytest.mark.parametrize("name, substeps", [("om_oscillator", 1), ("msl_mass", 10)])
def test_the_structure_term_is_explicit_eulers_energy_error_exactly(runs, name, substeps):
    """Forward Euler on m x'' + c x' + k x = F over a sub-step h changes the mechanical energy by
    the work ``F h u`` it receives, less ``c h u^2``, plus ``h^2 (m a^2 + k u^2) / 2``; the
    balance's structure term over a step ``H`` is the sum of that gain over its sub-steps plus the
    master's trapezoidal dissipation ``c H (v_0^2 + v_1^2) / 2`` less the FMU's ``sum c h u^2``.
    Replayed here from the recorded forces."""
    res = runs[name][1]
    t, q, v, force = (res[f"interface/{k}"] for k in ("time", "displacement", "velocity", "force"))
    expected = [0.0]
    for n in range(t.size - 1):
        step = t[n + 1] - t[n]
        h = step / substeps
        x, u, gain, euler_dissipation = q[n], v[n], 0.0, 0.0
        for _ in range(substeps):
            a = (force[n + 1] - C * u - K * x) / M
            gain += 0.5 * h * h * (M * a * a + K * u * u)
            euler_dissipation += C * h * u * u
            x, u = x + h * u, u + h * a
        trapezoid = 0.5 * C * step * (v[n] ** 2 + v[n + 1] ** 2)
        expected.append(expected[-1] + gain + trapezoid - euler_dissipation)
    term = res["energy/balance/structure_time_integration"]
    assert term[-1] > 1e-2
    np.testing.assert_allclose(term, expected, rtol=0, atol=1e-7 * term[-1])


def test_the_guards_energy_test_stops_the_first_order_fmu_and_not_the_fourth(corpus, tmp_path):
    """With max_energy_error 2e-5 of the energy in play (~1.4e4 J): om_oscillator's explicit Euler
    gains ~0.5 J in 2 ms (4e-5), the RK4 oscillator's balance stays at ~0.05 J."""
    tight = "coupling.guard.max_energy_error=2.0e-5"
    assert run(
        corpus_scenario(corpus["chatty_oscillator"], "chatty_oscillator", tight), tmp_path / "rk4.h5", progress=False
    ).complete
    with pytest.raises(DivergenceError) as info:
        run(corpus_scenario(corpus["om_oscillator"], "om_oscillator", tight), tmp_path / "euler.h5", progress=False)
    text = str(info.value)
    assert text.startswith("energy balance broken at t = ")
    assert "terms: structure time integration" in text  # the largest term, listed first


def test_without_a_mass_the_summary_says_why_and_that_the_guard_test_was_off(corpus, tmp_path):
    name = "om_oscillator"
    summary = run(
        corpus_scenario(corpus[name], name, "structure.parameter_names={stiffness: k1, damping: c1}"),
        tmp_path / "no_mass.h5",
        progress=False,
    )
    assert summary.complete
    assert summary.extras["energy_balance"] == {
        "not_available": (
            "the structure's energy is not known: the kinetic energy: the FMU reports none "
            "(structure.energies.kinetic) "
            "and no mass parameter is mapped (structure.parameter_names.mass); the divergence guard's energy-balance "
            "test was off (its interface-energy test ran)"
        )
    }
    assert "energy/structure/kinetic" not in read_results(tmp_path / "no_mass.h5")


def test_the_mass_is_the_fmus_start_value_when_the_scenario_sets_none(corpus):
    """om_oscillator's m1 starts at 0.5: the energies and the added-mass ratio use it."""
    plan = build_plan(corpus_scenario(corpus["om_oscillator"], "om_oscillator", "structure.parameters={}"), build=False)
    assert plan.structure_energy.mass == 0.5 and plan.structure_mass == 0.5
    assert plan.structure_energy.sources["kinetic"] == "m v^2 / 2, m = 0.5 (start value of m1)"
    plan = build_plan(
        corpus_scenario(corpus["om_oscillator"], "om_oscillator", "structure.parameters={m1: 2.0}"), build=False
    )
    assert plan.structure_energy.mass == 2.0 and plan.structure_mass == 2.0


@pytest.mark.parametrize(
    "overrides, missing",
    [
        (
            ("structure.parameter_names={damping: c1, mass: m1}",),
            "the potential energy: the FMU reports none (structure.energies.potential) and its stiffness is not "
            "mapped to a "
            "parameter (structure.parameter_names.stiffness), so the master does not know the FMU's own value",
        ),
        (
            ("structure.parameter_names={stiffness: k1, mass: m1}",),
            "the dissipated energy: the FMU reports none (structure.energies.dissipated) and its damping is not "
            "mapped to a "
            "parameter (structure.parameter_names.damping), so the master does not know the FMU's own value",
        ),
        (
            ("structure.effects.spring.stiffness_cubic=1.0e7",),  # a nonlinear spring the FMU has no parameter for
            "the potential energy: the FMU reports none (structure.energies.potential) and the scene's spring is "
            "nonlinear "
            "(stiffness_cubic = 1e+07) while no FMU parameter is mapped to stiffness_cubic "
            "(structure.parameter_names.stiffness_cubic): the FMU's spring law is unknown",
        ),
        (
            ("structure.parameters={m1: -1.0}",),
            "the kinetic energy: the FMU reports none (structure.energies.kinetic) and "
            "the mass (parameter m1) is -1.0, not positive",
        ),
    ],
)
def test_a_term_neither_reported_nor_computable_is_named_with_its_key(corpus, overrides, missing):
    plan = build_plan(corpus_scenario(corpus["om_oscillator"], "om_oscillator", *overrides), build=False)
    assert plan.structure_energy.missing == (missing,)


def test_a_mapped_energy_output_the_fmu_lacks_stops_the_plan(corpus):
    from cosim.errors import ScenarioError

    with pytest.raises(ScenarioError) as info:
        build_plan(
            corpus_scenario(
                corpus["energy_oscillator"], "energy_oscillator", "structure.energies={kinetic: Ekinetic, potential: m}"
            ),
            build=False,
        )
    assert info.value.problems == [
        "structure.energies.kinetic: FMU 'energy_oscillator' has no such variable 'Ekinetic'; allowed: a Real output "
        "(or local) of the FMU; its outputs: x, v, a, Ekin, Epot, Ediss",
        "structure.energies.potential: FMU 'energy_oscillator' has a parameter Real 'm'; allowed: a Real output "
        "(or local) of the FMU; its outputs: x, v, a, Ekin, Epot, Ediss",
    ]


def test_the_builtin_and_the_c_structure_name_their_sources(project_fmus):
    builtin = build_plan(load_scenario(SEED, list(SHORT)), build=False).structure_energy
    assert builtin.sources == {
        "kinetic": "FMU output kinetic_energy",
        "potential": "FMU output strain_energy",
        "dissipated": "FMU output damping_work",
    }
    c = build_plan(load_scenario(SEED.parent / "seed_piston_c_structure.yaml", list(SHORT)), build=False)
    assert c.structure_energy.available and c.structure_energy.outputs == {}
    assert c.structure_energy.sources["potential"] == (
        "k (q - r)^2 / 2 + k3 (q - r)^4 / 4, k = 100000 (structure.effects.spring -> k), k3 = 0 (-> k3), "
        "r = 0 (structure.rest_position)"
    )
