"""One HDF5 file per run, written as the run goes, valid even when the run fails or is interrupted.

Layout (documented in ``docs/reference/scenario.md``)::

    /                 attrs: complete, reason, scenario_yaml, scenario_hash, strategy, versions_*,
                             wall_time_s, steps_done, steps_planned, fmu_calls (JSON), effects (JSON),
                             summary (JSON), created
    /interface/       time, displacement, velocity, acceleration, pressure, force,
                      fluid_displacement, fluid_velocity          (one row per recorded step)
    /energy/          time, fluid_work, structure_work, interface_energy   (cumulative, J)
    /energy/balance/  time, system_energy, balance_error and the terms whose sum is the error
                      (cosim.energy_balance; piston runs whose FMUs report their energies)
    /diagnostics/fluid/<output>, /diagnostics/structure/<output>  (every other FMU output)
    /strategy/<name>  per-step extras a strategy reports (iterations, residuals)
    /strategy/history/  one row per evaluation of an iterating strategy (residual histories)
    /coupling_error/  time, force_defect, displacement, force: the coupling error estimate
                      (cosim.coupling_error); its totals as the group's attributes
    /fluid/           time (snapshots), particle, x, rho, u, p, e   (time x particle)

Every series is a resizable 1-D dataset with ``time`` as its dimension scale; the snapshots of
``/fluid`` have the dimension scales ``time`` and ``particle``, so netCDF readers (xarray with
h5netcdf) see named dimensions. Every dataset carries its unit in the attribute ``units`` (the
name CF conventions and xarray read; files written before it carry ``unit``, which
:func:`units_of` still reads; ``"1"`` is dimensionless, ``""`` an FMU output whose FMU declares no
unit). Rows are buffered in memory and flushed to disk at least every ``flush_seconds``; the
``complete`` attribute is False (reason ``"running"``) until :meth:`ResultsWriter.finish` records
how the run ended.

The file is written under a temporary name beside its target (:mod:`cosim.results.target`) and
moved onto it by :meth:`ResultsWriter.finish`, the one call that ends every run — complete,
failed or interrupted. An I/O fault (disk full, the file or its folder removed, a write refused)
stops the writer: the rows of the flushes before it stay in the file, the rows after it are
dropped, and the file records the fault as the reason the run ended (:class:`ResultsIOError`).
"""

from .reading import EXPORTED, ResultsFileError, export_csv, open_results, read_results, units_of
from .target import ResultsIOError, ResultsLocked, ResultsPathError, ResultsTarget
from .writer import (
    ENERGY,
    ENERGY_DERIVED,
    INTERFACE,
    SNAPSHOT_FIELDS,
    STRUCTURE_ENERGY,
    UNITS,
    ResultsWriter,
    Series,
)

__all__ = [
    "ENERGY",
    "ENERGY_DERIVED",
    "EXPORTED",
    "INTERFACE",
    "SNAPSHOT_FIELDS",
    "STRUCTURE_ENERGY",
    "UNITS",
    "ResultsFileError",
    "ResultsIOError",
    "ResultsLocked",
    "ResultsPathError",
    "ResultsTarget",
    "ResultsWriter",
    "Series",
    "export_csv",
    "open_results",
    "read_results",
    "units_of",
]
