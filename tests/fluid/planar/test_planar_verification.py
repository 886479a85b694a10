"""The planar solver against exact solutions: Sod's tube in a periodic channel (and the 1D solver
at the same spacing), Noh's implosion, Sedov's blast, energy of a closed channel."""

import numpy as np
import pytest

from fluid import SPHSolver
from fluid.noh import NohSolution
from fluid.planar import PlanarSolver
from fluid.planar.measures import noh_errors, sedov_errors
from fluid.planar.problems import NOH_TIME, SEDOV_TIME, SOD_TIME, noh, sedov, sod_channel, sod_line
from fluid.riemann import solve_riemann
from fluid.sedov import SedovSolution
from fluid.verification import l1_error

SOD = solve_riemann((1.0, 0.0, 1.0), (0.125, 0.0, 0.1), gamma=1.4)
CELLS = 100


@pytest.fixture(scope="module")
def sod_channel_run():
    solver = PlanarSolver(sod_channel(CELLS, height_cells=16))
    solver.advance(SOD_TIME)
    return solver


def test_planar_sod_equals_the_exact_solution_as_well_as_the_1d_solver_at_the_same_spacing(sod_channel_run):
    f = sod_channel_run.fields()
    planar = l1_error(f["rho"], SOD.sample(f["x"], SOD_TIME).rho)
    line = SPHSolver(sod_line(CELLS))
    line.advance(SOD_TIME)
    g = line.fields()
    assert planar <= 1.5 * l1_error(g["rho"], SOD.sample(g["x"], SOD_TIME).rho)
    assert planar < 8e-3  # measured 7.09e-3 (1D: 7.11e-3)


def test_planar_sod_stays_one_dimensional(sod_channel_run):
    f = sod_channel_run.fields()
    assert np.abs(f["v"]).max() < 1e-9 * np.abs(f["u"]).max()
    # every row of the lattice holds the same profile
    columns = np.round((f["x"] + 0.5) * CELLS * 4).astype(int)  # x to a quarter spacing
    for column in np.unique(columns)[::7]:
        same = columns == column
        assert np.ptp(f["rho"][same]) < 1e-9 * f["rho"][same].mean()


@pytest.mark.slow
def test_closed_channel_conserves_mass_and_energy_through_reflections():
    solver = PlanarSolver(sod_channel(CELLS, height_cells=16))
    start = solver.diagnostics()
    solver.advance(0.6)  # the waves reflect from both ends several times
    end = solver.diagnostics()
    assert end["mass"] == start["mass"]
    assert abs(end["total_energy"] / start["total_energy"] - 1.0) < 1e-4
    assert end["particles_outside"] == 0


@pytest.fixture(scope="module")
def noh_run():
    config, particles = noh(50)
    solver = PlanarSolver(config, particles)
    solver.advance(NOH_TIME)
    return config, solver.fields(), solver.diagnostics()


@pytest.mark.slow
def test_noh_implosion_against_the_exact_solution(noh_run):
    config, f, d = noh_run
    errors = noh_errors(f["x"], f["y"], f["rho"], NOH_TIME, NohSolution(), config.spacing)
    assert abs(errors["post_shock_error"]) < 0.12  # measured -10.3 % at 50 x 50
    # measured 0.25 spacings ahead (the wall-heated centre holds too little mass)
    assert abs(errors["shock_radius"] - NohSolution().shock_radius(NOH_TIME)) < 0.5 * config.spacing
    assert errors["centre_density"] < errors["post_shock_density"]  # wall heating, reported
    assert abs(d["momentum_x"]) < 1e-12 and abs(d["momentum_y"]) < 1e-12  # symmetric lattice


@pytest.mark.slow
@pytest.mark.xfail(
    strict=True,
    reason="measured -8.1e-4: SSP-RK3's energy error at Courant 1 where the shock stops the stream "
    "within a few steps; the planar solver has no conservative energy step (the 1D solver's keeps 3e-15)",
)
def test_noh_implosion_keeps_the_streams_kinetic_energy(noh_run):
    _, _, d = noh_run
    assert abs(d["total_energy"] / 2.0 - 1.0) < 1e-4  # the stream's kinetic energy, m/2


@pytest.mark.slow
def test_sedov_blast_against_the_exact_solution():
    config, particles = sedov(52)
    solver = PlanarSolver(config, particles)
    start = solver.diagnostics()["total_energy"]
    solver.advance(SEDOV_TIME)
    f = solver.fields()
    exact = SedovSolution(5.0 / 3.0, energy=1.0)
    errors = sedov_errors(f["x"], f["y"], f["rho"], SEDOV_TIME, exact, config.spacing)
    assert abs(errors["shock_radius_error"]) < 0.02  # measured +0.5 % at 52 x 52
    assert -0.30 < errors["peak_density_error"] < 0.0  # measured -24 %: the peak is smeared
    assert errors["l1_rho"] < 0.35  # measured 0.31
    assert abs(solver.diagnostics()["total_energy"] / start - 1.0) < 1e-3  # measured 4.5e-4
    # the particles of the lattice rows through the centre are shot ahead: measured 12
    assert errors["particles_ahead"] > 0


@pytest.mark.slow
def test_sedov_blast_centred_between_particles_of_a_close_packed_lattice_shoots_none_ahead():
    side = 52
    config, particles = sedov(side, arrangement="hexagonal", centre="between", blast_h=2.4 * 1.04 / side)
    solver = PlanarSolver(config, particles)
    start = solver.diagnostics()["total_energy"]
    solver.advance(SEDOV_TIME)
    f = solver.fields()
    errors = sedov_errors(f["x"], f["y"], f["rho"], SEDOV_TIME, SedovSolution(5.0 / 3.0), config.spacing)
    assert errors["particles_ahead"] == 0
    assert abs(errors["shock_radius_error"]) < 0.02  # measured +1.4 %
    assert -0.30 < errors["peak_density_error"] < 0.0  # measured -22.8 %
    assert errors["l1_rho"] < 0.30  # measured 0.284
    assert abs(solver.diagnostics()["total_energy"] / start - 1.0) < 1e-3  # measured 5.1e-4
