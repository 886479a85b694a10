"""Cost of FMU logging on a step: the OpenModelica-like corpus FMU (it logs every call when its
logFmi2Call category is on) through cosim.fmi's hot path, logging off (the default) against all
categories on into a file; median and spread of 5 interleaved runs of 20 000 steps.

    .venv/bin/python benchmarks/fmus/bench_fmu_logging.py
"""

from __future__ import annotations

import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path[:0] = [str(ROOT / "tests" / "fmu_corpus")]

from build_corpus import build_corpus  # noqa: E402

from cosim.fmi import FMU  # noqa: E402
from cosim.fmi.logs import FMULogFile, LogSettings  # noqa: E402
from cosim.time_grid import TimeGrid  # noqa: E402

STEPS = 20_000


def per_step(fmu, settings):
    inst = fmu.instantiate("structure", settings)
    inst.setup(0.0, STEPS * 1e-5)
    inst.enter_initialization()
    inst.exit_initialization()
    step = inst.stepper(["F"], ["x1", "v1", "a1"]).step
    grid = TimeGrid(0.0, 1e-5, STEPS * 1e-5)
    ticks, steps = grid.ticks, grid.steps
    t0 = time.perf_counter()
    for n in range(STEPS):
        step(ticks[n], steps[n])
    elapsed = time.perf_counter() - t0
    inst.free()
    return elapsed / STEPS * 1e6


def main():
    folder = Path(tempfile.mkdtemp(prefix="bench_log_"))
    fmu = FMU(build_corpus(folder)["om_oscillator"])
    log = FMULogFile(folder / "run.h5.fmu.log")
    off, on = [], []
    for _ in range(5):
        off.append(per_step(fmu, LogSettings()))
        on.append(per_step(fmu, log.settings(())))
    log.close()
    for label, values in (("logging off (default)", off), ("all categories on", on)):
        print(f"{label:<24} {statistics.median(values):6.2f} us/step (min {min(values):.2f}, max {max(values):.2f})")
    print(f"ratio on/off (medians): {statistics.median(on) / statistics.median(off):.1f}x; {log.lines} lines written")
    fmu.close()


if __name__ == "__main__":
    main()
