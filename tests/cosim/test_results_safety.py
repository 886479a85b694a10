"""Nothing is destroyed by a run that does not succeed, and I/O faults end a run cleanly.

Every check that can be made before compute is made before the results file is touched (the
output path, the lock, the plan, the memory, the free space); a run writes ``<name>.partial``
and moves it onto the target when it ends; a lock refuses a second run on the same output, naming
the first. Disk full is tested for real on a small tmpfs (needs root to mount) and on a file-size
limit (any user), with HDF5 meeting the failed write itself and with the writer refusing it first;
a removed folder is detected at the next flush.
"""

import errno
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import h5py
import numpy as np
import pytest
from cosim_testing import RIGID, rigid

from cosim.cli import main
from cosim.errors import ResultsFileExists, ScenarioError
from cosim.master import run
from cosim.results.target import (
    ResultsIOError,
    ResultsLocked,
    ResultsPathError,
    ResultsTarget,
    SpaceGuard,
    check_output_path,
)

#: a rigid-tube run of ~1 s: 100 particles, 2000 coupling steps
QUICK = ("fluid.n_particles=100", "end_time=0.02", "output.snapshot_times=[]", "output.flush_seconds=0.01")
H = 1e-5


def leftovers(path):
    return sorted(p.name for p in path.parent.glob(path.name + ".*"))


def assert_rows_exact(path):
    """The recorded times are t_n = n H exactly, and the other columns as many rows."""
    with h5py.File(path, "r") as f:
        t = f["interface/time"][()]
        assert len(t) > 0
        np.testing.assert_array_equal(t, np.arange(len(t)) * H)
        assert all(f["interface"][name].shape == t.shape for name in f["interface"])
        assert f["energy/time"].shape == t.shape
        return dict(f.attrs), len(t)


# ---------------------------------------------------------------- before compute: the output path


@pytest.mark.parametrize("output, words", [(".", "is a folder"), ("afile/x.h5", "afile is a file, not a folder")])
def test_an_output_path_that_cannot_take_a_file_is_refused(tmp_path, monkeypatch, capsys, output, words):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "afile").write_text("not a folder")
    assert main(["run", str(RIGID), "-o", output, "-q"]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and words in err and "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"]


def test_a_folder_this_user_cannot_write_is_refused():
    import shutil
    import tempfile

    base = Path(tempfile.mkdtemp(prefix="cosim-read-only-"))  # beside /tmp: other users may enter it
    base.chmod(0o755)
    folder = base / "read_only"
    folder.mkdir()
    folder.chmod(0o555)
    try:
        _check_as_another_user(folder)
    finally:
        shutil.rmtree(base)


def _check_as_another_user(folder):
    if os.geteuid() != 0:
        with pytest.raises(ResultsPathError, match=r"cannot write in .*read_only \(\[Errno 13\] Permission denied\)"):
            check_output_path(folder / "x.h5")
        return
    pid = os.fork()  # root writes anywhere: check as the unprivileged user 'nobody' in a child
    if pid == 0:
        try:
            os.setgid(65534)
            os.setuid(65534)
            check_output_path(folder / "x.h5")
            os._exit(2)
        except ResultsPathError as exc:
            os._exit(0 if "[Errno 13] Permission denied" in str(exc) else 3)
        except BaseException:  # noqa: BLE001 - the child reports by its exit code only
            os._exit(4)
    assert os.waitpid(pid, 0)[1] >> 8 == 0


def test_an_existing_file_is_refused_without_overwrite(tmp_path):
    (tmp_path / "r.h5").write_bytes(b"old")
    with pytest.raises(ResultsFileExists, match="--overwrite"):
        run(rigid(*QUICK), output=tmp_path / "r.h5", progress=False)
    assert (tmp_path / "r.h5").read_bytes() == b"old" and leftovers(tmp_path / "r.h5") == []


@pytest.mark.parametrize(
    "overrides, error",
    [
        (("structure.parameters.nosuch=1",), "has no parameter 'nosuch'"),
        (("fluid.n_particles=1e10", "coupling.step=1e-12", "end_time=1e-11", "output.snapshot_times=[]"), "of memory"),
    ],
)
def test_an_old_file_survives_a_run_refused_before_compute(tmp_path, overrides, error):
    from cosim_testing import seed

    old = tmp_path / "r.h5"
    old.write_bytes(b"the old results")
    with pytest.raises(ScenarioError, match=error):
        run(seed(*overrides), output=old, overwrite=True, progress=False)
    assert old.read_bytes() == b"the old results" and leftovers(old) == []


def test_an_old_file_survives_until_the_new_run_ends(tmp_path):
    old = tmp_path / "r.h5"
    old.write_bytes(b"the old results")
    seen = []

    def during(done, system):
        seen.append((old.read_bytes() == b"the old results", sorted(leftovers(old))))

    summary = run(rigid(*QUICK), output=old, overwrite=True, progress=False, on_step=during)
    assert summary.complete and seen and all(same for same, _ in seen)
    assert seen[0][1] == ["r.h5.lock", "r.h5.partial", "r.h5.partial.reserve"]
    assert leftovers(old) == [] and assert_rows_exact(old)[0]["complete"]


def test_a_failed_run_replaces_the_file_marked_incomplete(tmp_path):
    from cosim_testing import seed

    from cosim.errors import DivergenceError

    old = tmp_path / "r.h5"
    old.write_bytes(b"the old results")
    with pytest.raises(DivergenceError):
        run(seed(*QUICK[:3], "coupling.guard.max_displacement=1e-9"), output=old, overwrite=True, progress=False)
    attrs, _ = assert_rows_exact(old)
    assert not attrs["complete"] and "exceeds the guard 1e-09 m" in attrs["reason"] and leftovers(old) == []


# ---------------------------------------------------------------- the lock


def test_a_second_run_on_the_same_output_is_refused_naming_the_first(tmp_path):
    target = ResultsTarget(tmp_path / "r.h5")
    try:
        with pytest.raises(
            ResultsLocked,
            match=rf"being written by another run \(pid {os.getpid()} on \S+, started "
            r"\d{4}-\d\d-\d\dT",
        ):
            run(rigid(*QUICK), output=tmp_path / "r.h5", overwrite=True, progress=False)
        assert not (tmp_path / "r.h5").exists()
    finally:
        target.release()
    assert leftovers(tmp_path / "r.h5") == []


@pytest.mark.slow
def test_a_concurrent_run_leaves_the_first_run_intact(tmp_path):
    out = tmp_path / "r.h5"
    first = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "cosim.cli",
            "run",
            str(RIGID),
            "-o",
            str(out),
            "-q",
            *[f"--set={s}" for s in QUICK],
            "--set=end_time=0.05",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        deadline = time.monotonic() + 60
        while not (tmp_path / "r.h5.partial").exists() and time.monotonic() < deadline:
            time.sleep(0.05)
        with pytest.raises(ResultsLocked, match=f"pid {first.pid} "):
            run(rigid(*QUICK), output=out, overwrite=True, progress=False)
        _, err = first.communicate(timeout=120)
    finally:
        first.kill()
    assert first.returncode == 0, err
    attrs, n = assert_rows_exact(out)
    assert attrs["complete"] and n == 5001 and leftovers(out) == []


def test_the_stale_lock_of_a_killed_run_is_taken_over(tmp_path):
    out = tmp_path / "r.h5"
    holder = subprocess.Popen(
        [
            sys.executable,
            "-c",
            textwrap.dedent(f"""
        import time
        from cosim.results.target import ResultsTarget
        ResultsTarget({str(out)!r}, overwrite=True)
        print("locked", flush=True)
        time.sleep(60)
        """),
        ],
        stdout=subprocess.PIPE,
        text=True,
    )
    assert holder.stdout.readline().strip() == "locked"
    holder.send_signal(signal.SIGKILL)
    holder.wait()
    assert leftovers(out) == ["r.h5.lock"]
    target = ResultsTarget(out)
    assert target.lock.took_over["pid"] == holder.pid
    target.release()


# ---------------------------------------------------------------- I/O faults during the run


def _fill(folder, leave: int):
    """Fill the file system of ``folder`` up to ``leave`` free bytes."""
    stat = os.statvfs(folder)
    free = stat.f_bavail * stat.f_frsize
    with open(folder / "filler", "wb") as handle:
        handle.write(b"\0" * max(0, free - leave))


@pytest.fixture
def small_disk(tmp_path):
    """A 64 MiB tmpfs (root only; skipped elsewhere: the file-size-limit test covers any user)."""
    mount = tmp_path / "disk"
    mount.mkdir()
    if (
        os.geteuid() != 0
        or subprocess.run(
            ["mount", "-t", "tmpfs", "-o", "size=64m", "tmpfs", str(mount)], capture_output=True
        ).returncode
        != 0
    ):
        pytest.skip("mounting a tmpfs needs root")
    yield mount
    subprocess.run(["umount", "-l", str(mount)], check=False)


@pytest.mark.parametrize("hdf5_meets_it", [False, True], ids=["refused_before_writing", "hdf5_write_fails"])
def test_a_full_disk_ends_the_run_with_every_flushed_row(small_disk, monkeypatch, hdf5_meets_it):
    if hdf5_meets_it:  # another program fills the disk between the writer's check and HDF5's write
        monkeypatch.setattr(SpaceGuard, "check", lambda self, nbytes, size_now: None)
    out = small_disk / "r.h5"

    def fill_the_disk(done, system):
        if done == 640:
            _fill(small_disk, leave=256 * 1024)

    # every block flushes (a flush interval shorter than any block), so the rows up to step 640 are
    # in the file when the disk fills after it, whatever the machine's speed
    with pytest.raises(ResultsIOError) as info:
        run(rigid(*QUICK, "end_time=1", "output.flush_seconds=1e-9"), output=out, progress=False, on_step=fill_the_disk)
    assert info.value.errno == errno.ENOSPC
    assert str(info.value).startswith(f"results file {out}: [Errno 28] No space left on device")
    attrs, n = assert_rows_exact(out)
    assert not attrs["complete"] and "[Errno 28] No space left on device" in attrs["reason"]
    assert n >= 640 and leftovers(out) == []


@pytest.mark.slow
def test_a_file_size_limit_ends_the_run_cleanly(tmp_path):
    """Without root: the kernel's file-size limit (RLIMIT_FSIZE), which the writer reads and stops
    short of, so the file keeps its rows and says why it ended."""
    out = tmp_path / "r.h5"
    script = textwrap.dedent(f"""
        import resource, signal, sys
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (6 * 2 ** 20, resource.RLIM_INFINITY))
        from cosim.cli import main
        sys.exit(main(["run", {str(RIGID)!r}, "-o", {str(out)!r}, "-q",
                       *["--set=" + s for s in {QUICK!r}], "--set=end_time=1"]))
        """)
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300)
    assert done.returncode == 1, done.stderr
    assert (
        done.stderr.count("\n") == 1 and "[Errno 27] File too large (the file size limit is 6291456" in done.stderr
    ), done.stderr
    attrs, n = assert_rows_exact(out)
    assert not attrs["complete"] and "[Errno 27] File too large" in attrs["reason"] and n > 100
    assert leftovers(out) == []


def test_a_folder_removed_during_the_run_stops_it(tmp_path, capsys):
    import shutil

    folder = tmp_path / "results"

    def remove(done, system):
        if done == 640:
            shutil.rmtree(folder)

    with pytest.raises(
        ResultsIOError,
        match=r"\[Errno 2\] No such file or directory \(.*r.h5.partial was removed "
        r"during the run, or its folder\); then .*the results are lost",
    ):
        run(rigid(*QUICK, "end_time=1"), output=folder / "r.h5", progress=False, on_step=remove)


def test_a_move_refused_at_the_end_keeps_the_results_beside_the_target(tmp_path, monkeypatch):
    out = tmp_path / "r.h5"

    def refuse(src, dst):
        raise PermissionError(errno.EACCES, os.strerror(errno.EACCES))

    monkeypatch.setattr(os, "replace", refuse)  # what a folder made read-only during the run does
    with pytest.raises(
        ResultsIOError,
        match=r"\[Errno 13\] Permission denied \(moving r.h5.partial onto it; the "
        r"results are in .*r.h5.partial\)",
    ):
        run(rigid(*QUICK), output=out, progress=False)
    monkeypatch.undo()
    attrs, _ = assert_rows_exact(tmp_path / "r.h5.partial")
    assert attrs["complete"] and not out.exists() and not (tmp_path / "r.h5.lock").exists()


# ---------------------------------------------------------------- plan and plot: messages, never tracebacks


@pytest.mark.parametrize(
    "sets, rc, words",
    [
        (["fluid.n_particles=1e12"], 1, "coupling.step: "),
        (
            ["fluid.n_particles=1e12", "coupling.step=1e-14", "end_time=1e-13", "output.snapshot_times=[]"],
            1,
            "of memory",
        ),
        (["fluid.regions[0].p=1e308"], 1, "overflow"),
        (["structure.parameters.mass=0"], 1, "structure.parameters.mass: 0 is outside what FMU"),
        (["structure.parameters.alpha=0.5"], 1, "allowed: >= -0.333333 and <= 0"),
        # no wall treatment at all: the dense gas's last particle, pushed by its one-sided pressure, crosses the
        # fixed wall within the first steps (at Courant 0.3 the wall-approach limit collapsed the step first)
        pytest.param(
            ["fluid.effects={}"],
            0,
            "cost estimate  not available: the cost probe could not run this scene "
            "(SimulationError): impermeability lost: a particle is at or beyond the "
            "right wall",
            marks=pytest.mark.slow,
        ),
        pytest.param(
            ["fluid.effects.variable_smoothing_length=null"], 0, "cost estimate  not available", marks=pytest.mark.slow
        ),
    ],
)
def test_cosim_plan_never_prints_a_traceback(capsys, sets, rc, words):
    from cosim_testing import SEED

    code = main(["plan", str(SEED), *[f"--set={s}" for s in sets]])
    out, err = capsys.readouterr()
    assert "Traceback" not in out + err
    assert code == rc if rc is not None else code in (0, 1)
    assert words in out + err


def test_cosim_plot_refuses_what_is_not_a_run_s_results(tmp_path, capsys):
    (tmp_path / "text.h5").write_text("not HDF5")
    with h5py.File(tmp_path / "study.h5", "w") as f:
        f.attrs["study"] = "coupling_over_H"
        f.create_group("runs")
    cases = {
        "missing.h5": "missing.h5: no such file",
        "text.h5": "text.h5: not a readable HDF5 file",
        "study.h5": "study.h5: not the results of a cosim run: a study's table (cosim study)",
    }
    for name, words in cases.items():
        assert main(["plot", str(tmp_path / name)]) == 1
        out, err = capsys.readouterr()
        assert words in err and err.count("\n") == 1 and "Traceback" not in err


# ---------------------------------------------------------------- before compute: what the FMUs declare


@pytest.mark.parametrize(
    "scenario, override, words",
    [
        (
            "seed_piston.yaml",
            "structure.parameters.mass=0",
            "structure.parameters.mass: 0 is outside what FMU 'fsi_structure' declares for mass; allowed: > 0",
        ),
        ("seed_piston.yaml", "structure.parameters.alpha=0.5", "allowed: >= -0.333333 and <= 0"),
        ("seed_piston.yaml", "structure.parameters.newton_max_iter=2.5", "is not an integer"),
        ("seed_piston_c_structure.yaml", "structure.parameters.m=0", "FMU 'c_structure' declares for m; allowed: > 0"),
    ],
)
def test_a_parameter_the_fmu_refuses_stops_the_run_before_its_file(tmp_path, scenario, override, words):
    from cosim_testing import ROOT

    from cosim.scenario import load_scenario

    old = tmp_path / "r.h5"
    old.write_bytes(b"the old results")
    with pytest.raises(ScenarioError) as info:
        run(load_scenario(ROOT / "scenarios" / scenario, [override]), output=old, overwrite=True, progress=False)
    assert any(words in line for line in info.value.problems), info.value.problems
    assert old.read_bytes() == b"the old results" and leftovers(old) == []


def test_an_fmu_without_this_platform_s_binary_is_refused_before_the_file(tmp_path):
    import zipfile

    from cosim_testing import ROOT

    from cosim.errors import CosimError
    from cosim.scenario import load_scenario
    from fmus.build import ensure_fmu

    foreign = tmp_path / "other_platform.fmu"
    with zipfile.ZipFile(ensure_fmu("c_structure")) as src, zipfile.ZipFile(foreign, "w") as dst:
        for item in src.infolist():
            name = item.filename
            if name.startswith("binaries/"):
                name = "binaries/darwin64/" + name.split("/", 2)[2]
            dst.writestr(name, src.read(item))
    old = tmp_path / "r.h5"
    old.write_bytes(b"the old results")
    scenario = load_scenario(ROOT / "scenarios" / "seed_piston_c_structure.yaml", [f"structure.fmu={foreign}"])
    with pytest.raises(CosimError, match="darwin64"):
        run(scenario, output=old, overwrite=True, progress=False)
    assert old.read_bytes() == b"the old results" and leftovers(old) == []
