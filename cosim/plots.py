"""PNG figures of a results file: the piston history (paper Fig. 6), the gas at each snapshot
(paper Fig. 7) with the exact Riemann solution (``fluid.riemann``, a reference only) drawn while it
still holds — two gas regions, and no wave has reached a tube end yet; a planar gas's snapshot as
an image of each field over the plane.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import yaml

from .exact import RiemannReference, riemann_reference
from .results import read_results
from .scenario import Region

FIELD_LABELS = (
    ("rho", "density [kg/m3]"),
    ("u", "velocity [m/s]"),
    ("p", "pressure [Pa]"),
    ("e", "specific internal energy [J/kg]"),
)


def exact_reference(recorded: Mapping[str, Any]) -> RiemannReference | None:
    """The exact reference of a scenario as a results file records it (its resolved mapping), or None."""
    fluid = recorded["fluid"]
    regions = tuple(Region(**region) for region in fluid["regions"])
    return riemann_reference(regions, fluid["gamma"], fluid["tube"]["x_left"], fluid["tube"]["x_right"])


def plot_results(path: str | os.PathLike[str], out_dir: str | os.PathLike[str] | None = None) -> list[Path]:
    import matplotlib  # noqa: PLC0415 - heavy; the Agg backend must be chosen before pyplot loads

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    path = Path(path)
    out_dir = Path(out_dir) if out_dir else path.parent
    out_dir.mkdir(parents=True, exist_ok=True)
    data = read_results(path)
    attrs = data["attrs"]
    scenario = yaml.safe_load(attrs["scenario_yaml"])
    name = scenario.get("name", path.stem)
    status = "" if attrs.get("complete") else " (INCOMPLETE run)"
    written = []

    if "structure" in scenario and "interface/time" in data:
        t = data["interface/time"] * 1e3
        fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(7, 6))
        ax1.plot(t, data["interface/displacement"] * 1e3)
        ax1.set_ylabel("piston displacement [mm]")
        ax2.plot(t, data["interface/velocity"])
        ax2.set_ylabel("piston velocity [m/s]")
        ax2.set_xlabel("time [ms]")
        ax1.set_title(f"{name}: piston (cf. paper Fig. 6){status}")
        for ax in (ax1, ax2):
            ax.grid(alpha=0.3)
        fig.tight_layout()
        out = out_dir / f"{path.stem}_piston.png"
        fig.savefig(out, dpi=120)
        plt.close(fig)
        written.append(out)

    if "fluid/y" in data:  # a planar gas: each field as an image over the plane
        for k, ts in enumerate(np.atleast_1d(data["fluid/time"])):
            out = out_dir / f"{path.stem}_fluid_t{ts * 1e3:.4g}ms.png"
            _planar_snapshot(plt, data, k, f"{name}: gas at t = {ts * 1e3:.4g} ms{status}", out)
            written.append(out)
    elif "fluid/time" in data:
        reference = exact_reference(scenario)
        tube = scenario["fluid"]["tube"]
        for k, ts in enumerate(np.atleast_1d(data["fluid/time"])):
            fig, axes = plt.subplots(2, 2, sharex=True, figsize=(10, 7))
            x = data["fluid/x"][k]
            exact = None
            if reference is not None and ts < reference.t_valid:
                xs = np.linspace(tube["x_left"], tube["x_right"], 2001)
                exact = xs, reference.solution.sample(xs, float(ts), x0=reference.x0)
            for ax, (key, label) in zip(axes.flat, FIELD_LABELS):
                ax.plot(x, data[f"fluid/{key}"][k], ".", ms=2.5, label=f"SPH, {x.size} particles")
                if exact is not None:
                    ax.plot(exact[0], getattr(exact[1], key), "k-", lw=1, label="exact Riemann solution")
                ax.set_ylabel(label)
                ax.grid(alpha=0.3)
            for ax in axes[1]:
                ax.set_xlabel("x [m]")
            axes[0, 0].legend(fontsize=8)
            fig.suptitle(f"{name}: gas at t = {ts * 1e3:.4g} ms (cf. paper Fig. 7){status}")
            fig.tight_layout()
            out = out_dir / f"{path.stem}_fluid_t{ts * 1e3:.4g}ms.png"
            fig.savefig(out, dpi=120)
            plt.close(fig)
            written.append(out)
    return written


def _planar_snapshot(plt: Any, data: Mapping[str, np.ndarray], k: int, title: str, out: Path) -> None:
    """Snapshot ``k`` of a planar gas: density, velocity along x, pressure and internal energy,
    each particle a dot of its value's colour at its position."""
    x, y = data["fluid/x"][k], data["fluid/y"][k]
    aspect = (np.ptp(y) + 1e-12) / (np.ptp(x) + 1e-12)
    fig, axes = plt.subplots(4, 1, sharex=True, figsize=(10, 1.2 + 4 * max(1.2, 9.0 * aspect)))
    size = max(1.0, 2.0e4 / x.size)
    for ax, (key, label) in zip(axes, FIELD_LABELS):
        image = ax.scatter(x, y, c=data[f"fluid/{key}"][k], s=size, marker="s", linewidths=0, cmap="viridis")
        ax.set_aspect("equal")
        ax.set_ylabel("y [m]")
        fig.colorbar(image, ax=ax, label=label, fraction=0.04, pad=0.01)
    axes[-1].set_xlabel("x [m]")
    fig.suptitle(f"{title}, {x.size} particles")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)


def l1_error(x: np.ndarray, values: np.ndarray, exact_values: np.ndarray, x_left: float, x_right: float) -> float:
    """Mean absolute error over the particles (a particle metric, as studies use)."""
    inside = (x >= x_left) & (x <= x_right)
    return float(np.mean(np.abs(values[inside] - exact_values[inside])))
