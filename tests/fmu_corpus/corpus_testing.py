"""The seed case with a corpus FMU swapped in, mapped as a user would map it (scenario overrides)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.linalg import expm

from cosim.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]
SEED = ROOT / "scenarios" / "seed_piston.yaml"
SHORT = ("end_time=2.0e-3", "fluid.n_particles=200", "output.snapshot_times=[]")

#: the three connections of an FMU whose axis points the other way, with its rest position 0.25 m,
#: written by hand: its force is -F, the gas's wall moves by 0.25 - y (the defaults: factor -0.01,
#: offset 1000); structure.orientation: against_x with structure.rest_position: 0.25 says the same
FLIPPED_CONNECTIONS = (
    "connections=[{from: fluid.wall_pressure, to: structure.force, factor: 0.01, offset: -1000.0}, "
    "{from: structure.displacement, to: fluid.wall_displacement, factor: -1.0, offset: 0.25}, "
    "{from: structure.velocity, to: fluid.wall_velocity, factor: -1.0}]"
)

#: how a user maps each runnable corpus FMU onto the master's roles
MAPPINGS = {
    "om_oscillator": (
        "structure.variables={force: F, displacement: x1, velocity: v1, acceleration: a1}",
        "structure.parameter_names={stiffness: k1, damping: c1, mass: m1}",
        "structure.parameters={m1: 0.5}",
    ),
    "msl_mass": (
        "structure.variables={force: force.f, displacement: mass1.s, velocity: mass1.v, acceleration: mass1.a}",
        "structure.parameter_names={stiffness: spring.c, damping: damper.d, mass: mass1.m}",
        "structure.parameters={}",
        'structure.parameters."mass1.m"=0.5',
    ),
    "flipped_piston": (
        "structure.variables={force: u, displacement: y, velocity: dy, acceleration: ddy}",
        "structure.parameter_names={stiffness: k, damping: d, mass: mass}",
        "structure.parameters={mass: 0.5}",
        "structure.orientation=against_x",
        "structure.rest_position=0.25",
    ),
    "chatty_oscillator": (
        "structure.variables={force: F, displacement: x, velocity: v, acceleration: a}",
        "structure.parameter_names={stiffness: k, damping: d, mass: m}",
        "structure.parameters={m: 0.5}",
    ),
    "energy_oscillator": (
        "structure.variables={force: F, displacement: x, velocity: v, acceleration: a}",
        "structure.parameter_names={stiffness: k, damping: d}",
        "structure.parameters={m: 0.5}",
        "structure.energies={kinetic: Ekin, potential: Epot, dissipated: Ediss}",
    ),
}
#: the piston displacement q from each FMU's position output
TO_PISTON = {"flipped_piston": lambda y: 0.25 - y}


def corpus_scenario(path, name, *overrides, short=True):
    """The seed scenario with corpus FMU ``name`` (file ``path``) as the structure."""
    return load_scenario(SEED, list(SHORT if short else ()) + [f"structure.fmu={path}", *MAPPINGS[name], *overrides])


def exact_response(t, force, m=0.5, k=1.0e5, d=0.01):
    """The exact displacement of m q'' + d q' + k q = F from rest under the force ``force[n]`` held
    over ``(t[n-1], t[n]]`` (what an FMU holding its input saw), sampled at ``t``."""
    a = np.array([[0.0, 1.0], [-k / m, -d / m]])
    y = np.zeros(2)
    q = [0.0]
    for n in range(1, t.size):
        static = np.array([force[n] / k, 0.0])
        y = static + expm(a * (t[n] - t[n - 1])) @ (y - static)
        q.append(y[0])
    return np.array(q)
