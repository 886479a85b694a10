"""Rules on the gas a scenario states that the schema's ranges cannot express: every figure the
fluid computes from the regions is a finite number, every region holds at least one particle, and
a coupling step needs no more CFL sub-steps than the fluid allows itself.

A value refused here would not fail in the schema (each number is finite and in its range) but in
the run: an infinite energy, a particle of 1e-12 m whose CFL step makes the run hang, a guard
whose threshold overflows. Each rule names the key, the value and what is allowed.
"""

from __future__ import annotations

import math
from typing import Any

from ..spec import Problems


def region_shares(fluid: dict[str, Any]) -> list[float]:
    """Each region's ideal particle count: ``n_particles`` split in proportion to the regions' mass
    (``spacing: equal_mass``, the paper's particles) or length (``equal_spacing``), as the fluid
    package places them before rounding to whole particles."""
    regions = fluid["regions"]
    widths = [r["x_end"] - r["x_start"] for r in regions]
    if fluid["spacing"] == "equal_mass":  # densities over the largest: a mass near the float limit stays finite
        densest = max(r["rho"] for r in regions)
        weights = [r["rho"] / densest * w for r, w in zip(regions, widths)]
    else:
        weights = widths
    total = math.fsum(weights)
    return [fluid["n_particles"] * (w / total) for w in weights]


def check_gas(fluid: dict[str, Any], path: str, problems: Problems) -> None:
    """Finite energies and sound speeds, and regions at least one particle spacing wide."""
    gamma = fluid["gamma"]
    length = fluid["tube"]["x_right"] - fluid["tube"]["x_left"]
    if not math.isfinite(length):
        problems.add(
            f"{path}.tube.x_right",
            f"{fluid['tube']['x_right']!r}: the tube's length is not a finite number; allowed: a finite length",
        )
        return
    energy = 0.0
    for i, region in enumerate(fluid["regions"]):
        where = f"{path}.regions[{i}]"
        rho, p, u = region["rho"], region["p"], region["u"]
        figures = {
            "specific internal energy p / ((gamma - 1) rho)": p / ((gamma - 1.0) * rho),
            "sound speed sqrt(gamma p / rho)": math.sqrt(gamma * (p / rho)),
            "energy per volume p / (gamma - 1) + rho u^2 / 2": p / (gamma - 1.0) + 0.5 * rho * u * u,
        }
        bad = next((name for name, value in figures.items() if not math.isfinite(value)), None)
        if bad is not None:
            problems.add(
                where,
                f"rho = {rho!r}, u = {u!r}, p = {p!r} make its {bad} overflow; allowed: a state "
                "whose energy and sound speed are finite numbers",
            )
            return
        energy += figures["energy per volume p / (gamma - 1) + rho u^2 / 2"] * (region["x_end"] - region["x_start"])
    mass = math.fsum(r["rho"] * (r["x_end"] - r["x_start"]) for r in fluid["regions"])
    for figure, value in (("energy", energy), ("mass", mass)):
        if not math.isfinite(value):
            problems.add(
                f"{path}.regions",
                f"the gas's total {figure} overflows; allowed: regions whose {figure} is a finite number",
            )
            return
    if any(not r["x_end"] > r["x_start"] for r in fluid["regions"]):
        return  # the schema has named it
    for i, (region, share) in enumerate(zip(fluid["regions"], region_shares(fluid))):
        if share < 1.0:
            width = region["x_end"] - region["x_start"]
            needed = math.ceil(fluid["n_particles"] / share) if share > 0 else math.inf
            problems.add(
                f"{path}.regions[{i}]",
                f"{width!r} m wide ({region['x_start']!r} .. {region['x_end']!r}) "
                f"holds {share:.3g} of a particle: narrower than one particle spacing "
                f"({width / share if share > 0 else math.inf:.3g} m with n_particles "
                f"= {fluid['n_particles']}, spacing: {fluid['spacing']}); allowed: "
                f"a region at least one particle spacing wide, or n_particles >= "
                f"{needed:.3g}",
            )


def initial_cfl_step(fluid: dict[str, Any]) -> float:
    """An estimate of the fluid's first CFL step (26), courant h / (c + |u|) with h = h_factor dx
    at the ideal particle spacing dx of each region: the figure the sub-step rule needs, not the
    solver's exact step (its effects and smoothing lengths change it by a small factor)."""
    gamma, steps = fluid["gamma"], []
    for region, share in zip(fluid["regions"], region_shares(fluid)):
        dx = (region["x_end"] - region["x_start"]) / share
        signal = math.sqrt(gamma * region["p"] / region["rho"]) + abs(region["u"])
        steps.append(fluid["courant"] * fluid["h_factor"] * dx / signal)
    return min(steps)


def check_substeps(scenario: dict[str, Any], problems: Problems) -> None:
    """A coupling step needs at most ``fluid.max_substeps`` CFL sub-steps of the fluid at the start."""
    fluid, step = scenario["fluid"], scenario["coupling"]["step"]
    dt = initial_cfl_step(fluid)
    needed = step / dt
    if needed > fluid["max_substeps"]:
        problems.add(
            "coupling.step",
            f"{step!r} s needs about {needed:.3g} CFL sub-steps of the fluid per coupling "
            f"step (its first CFL step is about {dt:.3g} s), more than fluid.max_substeps "
            f"= {fluid['max_substeps']}; allowed: a coupling step <= "
            f"{fluid['max_substeps'] * dt:.3g} s, or fewer particles, a slower gas or "
            "longer regions",
        )
