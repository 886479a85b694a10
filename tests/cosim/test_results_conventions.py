"""The results file follows common conventions: units on every dataset, named dimensions, CSV export."""

import csv

import h5py
import numpy as np
import pytest
from cosim_testing import seed

from cosim.cli import main
from cosim.master import run
from cosim.results import export_csv, read_results, units_of

SHORT = ("end_time=1.0e-3", "fluid.n_particles=100", "output.snapshot_times=[5.0e-4, 1.0e-3]")


@pytest.fixture(scope="module")
def results(project_fmus, tmp_path_factory):
    """An implicit seed run (it has /strategy and /strategy/history) and an explicit one."""
    out = tmp_path_factory.mktemp("conventions")
    paths = {}
    for name, strategy in (("implicit", "coupling.strategy=implicit"), ("explicit", "coupling.predictor=none")):
        summary = run(seed(*SHORT, strategy), out / f"{name}.h5", progress=False)
        assert summary.complete, summary.reason
        paths[name] = out / f"{name}.h5"
    return paths


def datasets(path):
    found = {}
    with h5py.File(path, "r") as f:
        f.visititems(
            lambda name, obj: found.__setitem__(name, units_of(obj)) if isinstance(obj, h5py.Dataset) else None
        )
    return found


@pytest.mark.parametrize("name", ["implicit", "explicit"])
def test_every_dataset_has_its_units(results, name):
    units = datasets(results[name])
    assert "diagnostics/fluid/total_energy" in units and "energy/balance/balance_error" in units
    assert {path: unit for path, unit in units.items() if not unit} == {}
    assert units["interface/displacement"] == "m" and units["diagnostics/fluid/total_energy"] == "J/m2"
    assert units["diagnostics/structure/kinetic_energy"] == "J" and units["fluid/rho"] == "kg/m3"
    if name == "implicit":
        assert units["strategy/residual_force"] == "N" and units["strategy/history/iteration"] == "1"


def test_a_file_written_with_the_old_unit_attribute_still_reads(tmp_path):
    with h5py.File(tmp_path / "old.h5", "w") as f:
        f.create_dataset("x", data=[1.0]).attrs["unit"] = "m"
        f.create_dataset("y", data=[1.0])
        assert units_of(f["x"]) == "m" and units_of(f["y"]) == ""


def test_the_fluid_snapshots_open_in_xarray_with_named_dimensions(results):
    xr = pytest.importorskip("xarray")
    with xr.open_dataset(results["explicit"], group="fluid", engine="h5netcdf") as snapshots:
        assert snapshots["rho"].dims == ("time", "particle")
        assert snapshots.sizes == {"time": 2, "particle": 100}
        assert snapshots["rho"].attrs["units"] == "kg/m3"
        np.testing.assert_allclose(snapshots["time"].values, [5e-4, 1e-3], rtol=1e-12)
        np.testing.assert_array_equal(snapshots["particle"].values, np.arange(100))
    with xr.open_dataset(results["explicit"], group="interface", engine="h5netcdf") as interface:
        assert interface["displacement"].dims == ("time",) and interface["displacement"].attrs["units"] == "m"


def test_export_writes_the_interface_history_as_csv(results, tmp_path, capsys):
    out = tmp_path / "explicit.csv"
    assert main(["export", str(results["explicit"]), "-o", str(out)]) == 0
    assert capsys.readouterr().out.strip() == f"{out} (101 rows)"
    with open(out, newline="") as handle:
        rows = list(csv.reader(handle))
    assert rows[0] == [
        "time [s]",
        "displacement [m]",
        "velocity [m/s]",
        "acceleration [m/s2]",
        "pressure [Pa]",
        "force [N]",
        "fluid_displacement [m]",
        "fluid_velocity [m/s]",
        "fluid_work [J]",
        "structure_work [J]",
        "interface_energy [J]",
    ]
    data = read_results(results["explicit"])
    table = np.array(rows[1:], dtype=float)
    np.testing.assert_array_equal(table[:, 0], data["interface/time"])
    np.testing.assert_array_equal(table[:, 1], data["interface/displacement"])
    np.testing.assert_array_equal(table[:, -1], data["energy/interface_energy"])
    assert export_csv(results["implicit"], tmp_path / "implicit.csv") == 101


def test_export_refuses_a_file_that_is_not_a_results_file(tmp_path, capsys):
    with h5py.File(tmp_path / "other.h5", "w") as f:
        f.create_dataset("x", data=[1.0])
    assert main(["export", str(tmp_path / "other.h5")]) == 1
    assert (
        "other.h5: not the results of a cosim run: an HDF5 file without a scenario_yaml attribute"
        in capsys.readouterr().err
    )
