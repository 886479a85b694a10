"""Studies run end to end with the real FMUs (small: 100-200 particles, < 1 ms of gas):
metrics against the exact Riemann solution, the cache (zero reruns, resume after an interrupt or a
kill), a failed run recorded while the study goes on, a Dask LocalCluster, the CLI."""

import csv
import json
import os
import re
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest
from study_testing import RIGID, ROOT, SEED

import fluid
from cosim.cli import main
from cosim.scenario import load_scenario
from cosim.study import load_study, run_study
from fluid import riemann
from fluid.verification import l1_error

RIGID_STUDY = f"""
name: rigid
scenario: {RIGID}
set: {{end_time: 0.75e-3}}
axes:
  - key: fluid.n_particles
    values: [100, 200]
repeats: 2
reference: {{exact: true}}
analysis: {{refine: fluid.n_particles, resolution: count, errors: [rho_l1, p_l1]}}
"""


def direct_l1_rho(n_particles):
    """L1(rho) at 0.743 ms of fluid.SPHSolver driven directly on the master's tick grid (H = 1e-5 s,
    the integration cut at the snapshot as the fluid FMU does), against fluid.riemann."""
    scenario = load_scenario(RIGID, ["end_time=0.75e-3", f"fluid.n_particles={n_particles}"])
    solver = fluid.SPHSolver(fluid.FluidConfig.from_mapping(scenario.fluid.config()))
    for n in range(1, 75):
        solver.advance(n * 1e-5)
    solver.advance(0.743e-3)
    f = solver.fields()
    exact = riemann.solve_riemann((1.0, 0.0, 1e5), (10.0, 0.0, 1e6), 1.4).sample(f["x"], 0.743e-3, x0=0.5)
    return l1_error(f["rho"], exact.rho)


def cached_entries(folder):
    return sorted(p.parent.name for p in folder.glob("*/metrics.json"))


@pytest.mark.slow
def test_exact_reference_metrics_match_the_fluid_package_and_a_rerun_executes_nothing(study_file, tmp_path):
    path = study_file(RIGID_STUDY)
    lines = []
    report = run_study(load_study(path), out_dir=tmp_path / "out", log=lines.append)
    assert report.executed == 2 and report.cached == 0 and report.failed == 0
    rows = {row["fluid.n_particles"]: row for row in report.rows}
    assert rows["100"]["rho_l1"] == pytest.approx(direct_l1_rho(100), rel=1e-9)
    assert rows["100"]["rho_l1@0.743ms"] == rows["100"]["rho_l1"]
    assert rows["200"]["rho_l1"] < 0.7 * rows["100"]["rho_l1"]
    for row in rows.values():
        assert row["status"] == "ok" and row["repeats"] == 2 and row["concurrency"] == 1
        assert row["wall_time_min_s"] <= row["wall_time_s"] and row["cpu_time_s"] > 0
        assert row["fluid_do_steps"] == 75 and row["steps"] == 75 and np.isnan(row["iterations_mean"])
        assert np.isnan(row["interface_energy_J"])  # a rigid tube has no interface
        assert row["h"] == pytest.approx(1.0 / float(row["fluid.n_particles"]))
    fit = report.orders["rho_l1"][""]
    assert fit["order"] == pytest.approx(np.log(rows["100"]["rho_l1"] / rows["200"]["rho_l1"]) / np.log(2.0))
    out = tmp_path / "out"
    for name in (
        "rigid.csv",
        "rigid.h5",
        "rigid_orders.csv",
        "rigid.md",
        "rigid_pareto_rho_l1.png",
        "rigid_order_rho_l1.png",
        "rigid_pareto_p_l1.png",
    ):
        assert (out / name).is_file(), name
    with open(out / "rigid.csv") as f:
        table = list(csv.DictReader(f))
    with h5py.File(out / "rigid.h5") as f:
        assert np.allclose(f["runs/rho_l1"][()], [float(r["rho_l1"]) for r in table], rtol=1e-15)
        assert "exact Riemann solution" in f.attrs["reference"] and "fluid.n_particles" in f.attrs["study_yaml"]
    assert len(cached_entries(out / "cache")) == 2
    for key in cached_entries(out / "cache"):  # the one-step warm-up ran before the timed repeats
        metrics = json.loads((out / "cache" / key / "metrics.json").read_text())
        assert metrics["warmup_error"] == "" and metrics["warmup_s"] > 0 and len(metrics["wall_times_s"]) == 2

    again = run_study(load_study(path), out_dir=out, log=lines.append)
    assert again.executed == 0 and again.cached == 2
    assert all(row["cached"] for row in again.rows)
    assert [r["rho_l1"] for r in again.rows] == [r["rho_l1"] for r in report.rows]
    assert "study rigid: 2 distinct run(s), 2 cached, 0 to execute" in lines


@pytest.mark.slow
def test_an_interrupted_study_resumes_where_it_stopped(study_file, tmp_path):
    path = study_file(RIGID_STUDY.replace("[100, 200]", "[100, 120, 140]").replace("repeats: 2", "repeats: 1"))

    def interrupt(done, total, outcome):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_study(load_study(path), out_dir=tmp_path / "out", log=lambda _: None, on_outcome=interrupt)
    assert len(cached_entries(tmp_path / "out" / "cache")) == 1
    resumed = run_study(load_study(path), out_dir=tmp_path / "out", log=lambda _: None)
    assert resumed.executed == 2 and resumed.cached == 1
    assert [row["status"] for row in resumed.rows] == ["ok"] * 3


@pytest.mark.slow
@pytest.mark.parametrize("signum, status, group", [(signal.SIGTERM, 143, False), (signal.SIGINT, 130, True)])
def test_a_signalled_study_stops_its_workers_and_resumes(study_file, tmp_path, signum, status, group):
    """SIGTERM to the ``cosim study`` process alone (a scheduler), or SIGINT to its whole process
    group (Ctrl-C in a terminal), after its first finished run, with two runs at a time: it stops
    its workers (none is left behind), exits with 128 + the signal, and the next call executes only
    what is not cached."""
    import psutil

    path = study_file(
        RIGID_STUDY.replace("[100, 200]", "[100, 110, 120, 130, 140]").replace("repeats: 2", "repeats: 1")
    )
    cache = tmp_path / "out" / "cache"
    proc = subprocess.Popen(
        [sys.executable, "-m", "cosim.cli", "study", str(path), "-o", str(tmp_path / "out"), "-j", "2"],
        cwd=ROOT,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
        start_new_session=True,
    )
    deadline = time.monotonic() + 60
    while not cached_entries(cache) and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.05)
    descendants = psutil.Process(proc.pid).children(recursive=True)
    if group:
        os.killpg(proc.pid, signum)
    else:
        proc.send_signal(signum)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == status, err
    assert err.strip().splitlines()[-1] == f"cosim study: interrupted ({signal.Signals(signum).name})"
    gone, alive = psutil.wait_procs(descendants, timeout=10)
    assert not alive, [p.cmdline() for p in alive]
    done = cached_entries(cache)
    assert 1 <= len(done) < 5
    resumed = run_study(load_study(path), out_dir=tmp_path / "out", log=lambda _: None)
    assert resumed.executed == 5 - len(done) and resumed.cached == len(done) and resumed.failed == 0


@pytest.mark.slow
def test_a_killed_study_process_resumes_where_it_stopped(study_file, tmp_path):
    """SIGKILL the whole ``cosim study`` process group after its first finished run."""
    path = study_file(RIGID_STUDY.replace("[100, 200]", "[100, 110, 120, 130]").replace("repeats: 2", "repeats: 1"))
    cache = tmp_path / "out" / "cache"
    proc = subprocess.Popen(
        [sys.executable, "-m", "cosim.cli", "study", str(path), "-o", str(tmp_path / "out")],
        cwd=ROOT,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    try:
        deadline = time.monotonic() + 60
        while not cached_entries(cache) and time.monotonic() < deadline and proc.poll() is None:
            time.sleep(0.05)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    done = cached_entries(cache)
    assert 1 <= len(done) < 4
    for key in done:  # what is cached is whole: metrics and a complete results file
        metrics = json.loads((cache / key / "metrics.json").read_text())
        assert metrics["status"] == "ok" and metrics["complete"]
        with h5py.File(cache / key / "results.h5") as f:
            assert f.attrs["complete"]
    resumed = run_study(load_study(path), out_dir=tmp_path / "out", log=lambda _: None)
    assert resumed.executed == 4 - len(done) and resumed.cached == len(done) and resumed.failed == 0


@pytest.mark.slow
def test_a_failed_run_is_recorded_and_the_study_goes_on(study_file, tmp_path):
    path = study_file(f"""
        name: guarded
        scenario: {RIGID}
        set: {{end_time: 0.75e-3, fluid.n_particles: 100}}
        axes:
          - key: coupling.guard.max_pressure
            values: [null, 5.0e4]
        reference: {{exact: true}}
        """)
    report = run_study(load_study(path), out_dir=tmp_path / "out", log=lambda _: None, plots=False)
    ok, failed = report.rows
    assert report.failed == 1 and ok["status"] == "ok" and ok["rho_l1"] > 0
    assert failed["status"] == "failed"
    message = re.match(
        r"diverged at t = 1e-05 s \(step 1\): \|wall pressure\| = ([0-9.]+) Pa exceeds the guard "
        r"50000 Pa \(coupling.guard\)",
        failed["error"],
    )
    assert message and abs(float(message.group(1)) / 1e5 - 1.0) < 1e-3, failed["error"]  # the gas at rest: 1e5 Pa
    assert np.isnan(failed["wall_time_s"]) and "rho_l1" not in failed
    with open(tmp_path / "out" / "guarded.csv") as f:
        assert "exceeds the guard 50000 Pa" in f.read()
    # a failure of the run itself is cached: the same scenario fails the same way
    assert run_study(load_study(path), out_dir=tmp_path / "out", log=lambda _: None, plots=False).executed == 0
    retried = run_study(load_study(path), out_dir=tmp_path / "out", log=lambda _: None, plots=False, retry_failed=True)
    assert retried.executed == 1 and retried.rows[1]["status"] == "failed"


@pytest.mark.slow
def test_dask_local_cluster_runs_the_study_like_local_processes(study_file, tmp_path):
    distributed = pytest.importorskip("distributed")
    path = study_file(RIGID_STUDY.replace("repeats: 2", "repeats: 1"))
    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=40
    ) as cluster:
        lines = []
        report = run_study(
            load_study(path),
            scheduler=cluster.scheduler_address,
            out_dir=tmp_path / "dask",
            log=lines.append,
            plots=False,
        )
    assert report.executed == 2 and report.failed == 0
    assert any("executing on the Dask cluster at tcp://" in line and "1 workers, 1 threads" in line for line in lines)
    rows = {row["fluid.n_particles"]: row for row in report.rows}
    assert rows["100"]["rho_l1"] == pytest.approx(direct_l1_rho(100), rel=1e-9)
    assert rows["100"]["concurrency"] == 1
    assert len(cached_entries(tmp_path / "dask" / "cache")) == 2  # the client wrote the cache from the bytes


@pytest.mark.slow
def test_cli_coupled_study_with_a_reference_run_two_at_a_time(study_file, tmp_path, capsys):
    """The seed case past the shock's arrival at the piston (0.83 ms): errors against a finer implicit
    run; -j 2 warns that timings are distorted and records concurrency = 2."""
    path = study_file(f"""
        name: coupled
        scenario: {SEED}
        set: {{end_time: 1.6e-3, fluid.n_particles: 100, output.snapshot_times: [1.2e-3]}}
        axes:
          - name: scheme
            cases:
              - {{label: CSS, set: {{coupling.predictor: none}}}}
              - {{label: CSS-P2, set: {{coupling.predictor: second_order}}}}
          - key: coupling.step
            values: [4.0e-5, 2.0e-5]
        reference: {{run: {{name: fine, set: {{coupling.strategy: implicit, coupling.step: 5.0e-6}}}}}}
        analysis: {{refine: coupling.step, errors: [piston_max, interface_energy]}}
        """)
    assert main(["study", str(path), "-j", "2", "-o", str(tmp_path / "out")]) == 0
    captured = capsys.readouterr()
    assert "warning: 2 runs at a time" in captured.err and "concurrency = 2" in captured.err
    assert "observed order of piston_max: CSS:" in captured.out
    with open(tmp_path / "out" / "coupled.csv") as f:
        rows = {(r["scheme"], r["coupling.step"]): r for r in csv.DictReader(f) if r["role"] == "run"}
    assert len(rows) == 4 and all(r["concurrency"] == "2" for r in rows.values())
    css, p2 = rows[("CSS", "2e-05")], rows[("CSS-P2", "2e-05")]
    assert float(css["piston_max_m"]) > 0 and float(p2["piston_max_m"]) < float(css["piston_max_m"])
    assert float(p2["interface_energy_error_J"]) < float(css["interface_energy_error_J"])
    assert float(rows[("CSS", "4e-05")]["piston_max_m"]) > float(css["piston_max_m"])  # converging in H
    assert float(css["rho_l1@1.2ms"]) > 0  # fields compared with the reference run's snapshot
    assert any(r["pareto_piston_max"] == "true" for r in rows.values())


@pytest.mark.slow
def test_a_run_the_guard_warned_about_is_marked_in_the_tables(study_file, tmp_path):
    """CSS with the first-order predictor at rho c A H / m = 2 finishes with an energy balance off by
    0.74 of the gas's work on the piston (tests/cosim/test_guard.py): its row carries the warning."""
    light = ROOT / "scenarios" / "hard" / "light_piston.yaml"
    path = study_file(f"""
        name: warned
        scenario: {light}
        set: {{output.snapshot_times: [], coupling.strategy: serial_staggered, coupling.predictor: first_order,
               structure.parameters.mass: 1.8708e-05, end_time: 1.0e-3}}
        axes:
          - key: coupling.guard.warn_energy_error
            values: [0.05, null]
        reference: {{run: {{name: implicit, set: {{coupling.strategy: implicit}}}}}}
        """)
    report = run_study(load_study(path), out_dir=tmp_path / "out", log=lambda _: None, plots=False)
    warned, silent = (row for row in report.rows if row["role"] == "run")
    assert warned["status"] == silent["status"] == "ok"
    assert warned["warning"].startswith("the energy balance is off by ") and silent["warning"] == ""
    with open(tmp_path / "out" / "warned.csv") as f:
        assert "coupling.guard.warn_energy_error" in f.read()
    assert "ok (warned: energy balance)" in (tmp_path / "out" / "warned.md").read_text()


def test_isolated_jobs_run_in_fresh_processes_forked_from_one_kept_run_server():
    from cosim.study import worker

    scenario = load_scenario(RIGID, ["end_time=2.0e-5", "fluid.n_particles=50", "output.snapshot_times=[]"])
    payload = {
        "key": "k" * 16,
        "title": "rigid",
        "scenario": scenario.mapping(),
        "source": scenario.source,
        "base_dir": str(scenario.base_dir),
        "repeats": 1,
        "warmup": False,
    }
    first, second = worker.execute_isolated(payload), worker.execute_isolated(payload)
    assert first["status"] == second["status"] == "ok" and first["complete"] and second["results"]
    assert first["pid"] != second["pid"] != os.getpid()  # each run in a process of its own
    servers = list(worker._idle_servers)
    assert len(servers) == 1  # ... forked from the same server, kept between the jobs
    assert all(not os.path.exists(f"/proc/{outcome['pid']}") for outcome in (first, second))
    broken = dict(payload, scenario=dict(scenario.mapping(), end_time="soon"))
    failure = r"(?s)the run process for 'rigid' exited with status 1 on .*ScenarioError: .*end_time: 'soon' is str"
    with pytest.raises(RuntimeError, match=failure):
        worker.execute_isolated(broken)
    assert worker._idle_servers == servers  # a failed job does not take its server down


@pytest.mark.parametrize("jobs", [0, 1.5, True])
def test_local_executor_refuses_a_jobs_count_that_is_not_a_positive_integer(jobs):
    from cosim.errors import CosimError
    from cosim.study.executors import LocalExecutor

    with pytest.raises(CosimError, match=rf"-j/--jobs = {jobs!r}: allowed: an integer >= 1"):
        LocalExecutor(jobs)


def test_local_executor_on_python_3_10_says_what_it_needs(monkeypatch):
    """A fresh process per run needs ProcessPoolExecutor(max_tasks_per_child=1), new in Python 3.11."""
    from cosim.errors import CosimError
    from cosim.study.executors import LocalExecutor

    monkeypatch.setattr(sys, "version_info", (3, 10, 14, "final", 0))
    with pytest.raises(CosimError, match=r"Python >= 3\.11 .*allowed: Python >= 3\.11, or --scheduler"):
        LocalExecutor(1)
