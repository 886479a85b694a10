"""Many short coupled runs with the real FMUs, in one process or each in its own: zero crashes.

Each run is a short seed case (100 particles, 50 coupling steps, one snapshot) in one of four
variants taken in turn: the builtin pythonfmu structure (serial staggered), the C structure FMU
(FMI 2.0), its FMI 3.0 build, and the implicit strategy (fmi2GetFMUstate/SetFMUstate every
step). ``--mode in-process`` runs them one after another in this process (FMU libraries loaded
and released again and again); ``--mode processes`` starts one ``cosim run`` per run, ``--jobs``
at a time. A crash is a process killed by a signal or a run that neither completed nor failed with
the master's own error; the script prints the counts and exits non-zero on any crash.

    .venv/bin/python benchmarks/cosim/stress_runs.py --mode in-process --runs 500
    .venv/bin/python benchmarks/cosim/stress_runs.py --mode processes --runs 500 --jobs 2
"""

from __future__ import annotations

import argparse
import collections
import concurrent.futures as cf
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SEED = ROOT / "scenarios" / "seed_piston.yaml"
C_SEED = ROOT / "scenarios" / "seed_piston_c_structure.yaml"
SHORT = ["end_time=5e-4", "fluid.n_particles=100", "output.snapshot_times=[2.5e-4]"]
VARIANTS = {
    "builtin": (SEED, []),
    "c_structure": (C_SEED, []),
    "c_structure3": (C_SEED, ["structure.fmu=c_structure3"]),
    "implicit": (SEED, ["coupling.strategy=implicit"]),
}


def variant(k: int) -> tuple[str, Path, list[str]]:
    name = list(VARIANTS)[k % len(VARIANTS)]
    scenario, overrides = VARIANTS[name]
    return name, scenario, SHORT + overrides


def in_process(runs: int) -> collections.Counter:
    from cosim.errors import CosimError
    from cosim.master import run
    from cosim.scenario import load_scenario

    counts = collections.Counter()
    with tempfile.TemporaryDirectory(prefix="stress-") as tmp:
        for k in range(runs):
            name, scenario, overrides = variant(k)
            try:
                summary = run(load_scenario(scenario, overrides), Path(tmp) / "run.h5", overwrite=True, progress=False)
                counts["complete" if summary.complete else f"incomplete {name}"] += 1
            except CosimError as exc:
                counts[f"failed {name}: {str(exc).splitlines()[0][:80]}"] += 1
    return counts


def one_process(k: int, tmp: str) -> str:
    name, scenario, overrides = variant(k)
    out = Path(tmp) / f"run{k}.h5"
    args = [sys.executable, "-X", "faulthandler", "-m", "cosim.cli", "run", str(scenario), "-o", str(out), "-q"]
    proc = subprocess.run(args + [a for o in overrides for a in ("--set", o)], cwd=ROOT, capture_output=True, text=True)
    out.unlink(missing_ok=True)
    if proc.returncode == 0:
        return "complete"
    if proc.returncode == 1 and "Fatal Python error" not in proc.stderr:
        return f"failed {name}: {proc.stderr.strip().splitlines()[-1][:80]}"
    return f"CRASH {name}: exit {proc.returncode}: {' | '.join(proc.stderr.strip().splitlines()[-3:])[:200]}"


def processes(runs: int, jobs: int) -> collections.Counter:
    counts = collections.Counter()
    with tempfile.TemporaryDirectory(prefix="stress-") as tmp, cf.ThreadPoolExecutor(jobs) as pool:
        for outcome in pool.map(one_process, range(runs), [tmp] * runs):
            counts[outcome] += 1
    return counts


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--mode", choices=["in-process", "processes"], default="in-process")
    parser.add_argument("--runs", type=int, default=500)
    parser.add_argument("--jobs", type=int, default=2, help="processes at a time (--mode processes)")
    args = parser.parse_args()
    start = time.perf_counter()
    counts = in_process(args.runs) if args.mode == "in-process" else processes(args.runs, args.jobs)
    print(f"{args.runs} runs ({', '.join(VARIANTS)} in turn), {args.mode}: {time.perf_counter() - start:.0f} s")
    for outcome, n in sorted(counts.items()):
        print(f"  {n:5d}  {outcome}")
    crashes = sum(n for outcome, n in counts.items() if outcome.startswith("CRASH"))
    print(f"crashes: {crashes}")
    return 1 if crashes or sum(counts.values()) != args.runs else 0


if __name__ == "__main__":
    sys.exit(main())
