"""What a run needs of this machine, checked before anything is built: its memory, and the
disk space of its results (:func:`results_size`, checked against the results folder's file system).

The fluid FMU holds every particle's state, its work arrays, neighbour lists and saved states in
the master's process; the snapshots are read back into memory when they are merged into the
results. :data:`BYTES_PER_PARTICLE` was measured as the growth of the peak resident set of a
solver with one saved state from 0.4 to 0.8 and to 1.6 million particles (626 B and 635 B:
``python benchmarks/fluid/bench_memory.py --sizes 400000 800000 1600000 --steps 6``), rounded up.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

from ..errors import ScenarioError
from ..results import ENERGY, ENERGY_DERIVED, INTERFACE, SNAPSHOT_FIELDS
from ..scenario import Scenario

if TYPE_CHECKING:  # build imports this module
    from .build import RunPlan

#: resident bytes per fluid particle (solver, work arrays, neighbour lists, one saved state)
BYTES_PER_PARTICLE = 700
#: bytes per particle and snapshot: the five recorded fields, float64
BYTES_PER_SNAPSHOT_PARTICLE = 5 * 8
#: the process without particles: Python, numpy, numba's compiled kernels, h5py, the FMUs loaded
BASE_BYTES = 300 * 2**20


def memory_estimate(scenario: Scenario) -> int:
    """Bytes a run of ``scenario`` holds at its peak (see the module docstring)."""
    n = scenario.fluid.particles
    return BASE_BYTES + n * (BYTES_PER_PARTICLE + BYTES_PER_SNAPSHOT_PARTICLE * len(scenario.output.snapshot_times))


def available_memory() -> int | None:
    """Bytes this machine can give a new process now (Linux ``MemAvailable``), or None if unknown."""
    try:
        with open("/proc/meminfo") as handle:
            for line in handle:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def check_memory(scenario: Scenario, available: int | None = None) -> None:
    """Raise :class:`ScenarioError` when the run's memory estimate exceeds what is available."""
    available = available_memory() if available is None else available
    if available is None:
        return
    need = memory_estimate(scenario)
    if need <= available:
        return
    snapshots = len(scenario.output.snapshot_times)
    per_particle = BYTES_PER_PARTICLE + BYTES_PER_SNAPSHOT_PARTICLE * snapshots
    most = max(0, (available - BASE_BYTES) // per_particle)
    raise ScenarioError(
        [
            f"fluid.n_particles: {scenario.fluid.particles} particles need about {_size(need)} of "
            f"memory ({per_particle} B per particle with {snapshots} snapshot(s), plus "
            f"{_size(BASE_BYTES)}), but this machine has {_size(available)} available; allowed: at most "
            f"about {most} particles here"
        ],
        f"{scenario.source} on this machine",
    )


def results_size(plan: RunPlan) -> int:
    """Bytes of a run's results file, estimated: every recorded row of its series, its snapshots."""
    scenario = plan.scenario
    rows = scenario.timing.n_steps // scenario.output.record_every + 2
    columns = len(INTERFACE) + len(ENERGY) + len(ENERGY_DERIVED) + sum(1 + len(s.diagnostics) for s in plan.sides)
    snapshots = len(scenario.output.snapshot_times) * scenario.fluid.n_particles * (len(SNAPSHOT_FIELDS) + 1)
    return 8 * (rows * columns + snapshots)


def _size(nbytes: float) -> str:
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if nbytes < 1024 or unit == "PiB":
            return f"{nbytes:.3g} {unit}"
        nbytes /= 1024
    return f"{nbytes:.3g} PiB"
