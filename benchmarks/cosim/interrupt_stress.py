"""Interrupt ``cosim run`` of the seed scenario at random moments; count how each run ended.

Each try starts ``cosim run scenarios/seed_piston.yaml`` in a fresh process with a temporary
folder of its own (``TMPDIR``) and sends SIGINT or SIGTERM (alternately, or ``--signal``) after a
random delay, uniform over the length of an uninterrupted run (measured first, start-up included).
A try is clean when

- the process exited with 128 + the signal and its results file is readable, says
  ``complete = false`` with the reason ``interrupted (SIG...) at t = ... s after N steps``, holds
  N + 1 interface rows, the snapshot at 0.743 ms when t passed it, one fmi2Terminate and one
  fmi2FreeInstance per FMU; or the run had finished before the signal took effect (exit 0 or
  128 + the signal with ``complete = true``); or the signal came before the command had created
  anything (no results file; a SIGINT during the interpreter's start-up, before ``cosim``'s
  ``main`` installs its handlers, ends in Python's own ``KeyboardInterrupt``);
- and it left no temporary file.

Anything else (a segfault, a traceback, ``reason = running``, an unreadable file) is counted by
kind and printed. Where each signal landed (``interrupt_landed_in``) is tallied too.

    .venv/bin/python benchmarks/cosim/interrupt_stress.py --tries 100
"""

from __future__ import annotations

import argparse
import collections
import json
import os
import random
import re
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SEED = ROOT / "scenarios" / "seed_piston.yaml"
H, SNAPSHOT = 1e-5, 0.743e-3
REASON = re.compile(r"interrupted \((SIGINT|SIGTERM)\) at t = (\S+) s after (\d+) steps")


def start(out: Path, tmp: Path) -> subprocess.Popen:
    # default dispositions: a background job of a non-interactive shell starts with SIGINT ignored
    return subprocess.Popen(
        [sys.executable, "-m", "cosim.cli", "run", str(SEED), "-o", str(out), "--overwrite", "-q"],
        cwd=ROOT,
        env=dict(os.environ, TMPDIR=str(tmp)),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )


def judge(code: int, err: str, out: Path, tmp: Path, signum: int) -> tuple[str, str]:
    """(outcome, where the signal landed)."""
    from cosim.results import read_results

    left = sorted(p.name for p in tmp.iterdir()) + sorted(p.name for p in out.parent.glob(out.name + ".*"))
    if left:
        return f"BAD temporary files left: {left[:3]}", ""
    if (
        code == -signal.SIGINT
        and not out.exists()
        and err.strip().endswith("KeyboardInterrupt")
        and "Fatal Python error" not in err
    ):
        # before cosim's main() installed its handlers: interpreter start-up and the first imports
        return "clean: stopped while Python started (its default handler; nothing created)", ""
    if "Traceback" in err or "Fatal Python error" in err:
        return f"BAD exit {code}: {err.strip().splitlines()[-1][:100]}", ""
    if not out.exists():
        return (
            "clean: stopped before the run began"
            if code in (128 + signum, -signum)
            else f"BAD exit {code} and no results file"
        ), ""
    try:
        res = read_results(out)
    except Exception as exc:  # noqa: BLE001 - any failure to read it is the finding
        return f"BAD unreadable results file ({type(exc).__name__}: {exc})", ""
    attrs = res["attrs"]
    landed = attrs.get("interrupt_landed_in", "")
    if attrs["complete"] and code in (0, 128 + signum):
        return "clean: the run had finished", landed
    match = REASON.fullmatch(attrs.get("reason", ""))
    if code != 128 + signum or not match or match.group(1) != signal.Signals(signum).name:
        return f"BAD exit {code}, reason {attrs.get('reason', '')[:80]!r}", landed
    t, steps = float(match.group(2)), int(match.group(3))
    calls = json.loads(attrs["fmu_calls"])
    problems = []
    if steps and res["interface/time"].size != steps + 1:
        problems.append("interface rows")
    if abs(t - steps * H) > 1e-12:
        problems.append("time")
    if t >= SNAPSHOT and list(res.get("fluid/time", [])) != [SNAPSHOT]:
        problems.append("snapshot not merged")
    for label, counts in calls.items():
        if counts.get("fmi2FreeInstance") != 1 or (
            counts.get("fmi2ExitInitializationMode") and counts.get("fmi2Terminate") != 1
        ):
            problems.append(f"{label} not terminated and freed")
    if problems:
        return f"BAD interrupted file: {', '.join(problems)}", landed
    return "clean: interrupted", landed


def landing_kind(landed: str) -> str:
    if not landed:
        return "-"
    if landed.startswith("FMU"):
        entry = landed.removeprefix("FMU ").split(" (innermost")[0].split(" > ")[-1]
        return f"inside FMU code, {entry}"
    return "master code"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--tries", type=int, default=100)
    parser.add_argument("--signal", choices=["SIGINT", "SIGTERM", "both"], default="both")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    rng = random.Random(args.seed)
    outcomes, landings = collections.Counter(), collections.Counter()
    with tempfile.TemporaryDirectory(prefix="interrupt-stress-") as work:
        work = Path(work)
        (work / "tmp").mkdir()
        began = time.perf_counter()
        proc = start(work / "full.h5", work / "tmp")
        proc.communicate()
        length = time.perf_counter() - began
        print(
            f"uninterrupted seed run: {length:.1f} s (exit {proc.returncode}); {args.tries} tries, delays "
            f"uniform in [0, {length:.1f}] s"
        )
        for k in range(args.tries):
            signum = {"SIGINT": signal.SIGINT, "SIGTERM": signal.SIGTERM}.get(
                args.signal, (signal.SIGINT, signal.SIGTERM)[k % 2]
            )
            tmp = work / f"tmp{k}"
            tmp.mkdir()
            out = work / f"run{k}.h5"
            delay = rng.uniform(0.0, length)
            proc = start(out, tmp)
            time.sleep(delay)
            proc.send_signal(signum)
            _, err = proc.communicate()
            outcome, landed = judge(proc.returncode, err, out, tmp, signum)
            outcomes[outcome] += 1
            landings[landing_kind(landed)] += 1
            if outcome.startswith("BAD"):
                print(f"  try {k}: {signal.Signals(signum).name} after {delay:.2f} s: {outcome}\n{err[-1500:]}")
            out.unlink(missing_ok=True)
    print("outcomes:")
    for outcome, n in sorted(outcomes.items()):
        print(f"  {n:4d}  {outcome}")
    print("where the signal landed (interrupted runs):")
    for where, n in sorted(landings.items(), key=lambda item: -item[1]):
        print(f"  {n:4d}  {where}")
    bad = sum(n for outcome, n in outcomes.items() if outcome.startswith("BAD"))
    print(f"clean: {args.tries - bad} of {args.tries}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
