"""PySPH's own 2D gas-dynamics examples as the peer of the planar solver's benchmark.

Each example runs unchanged (its default scheme, time step and end time) in PySPH's virtual
environment, serial, once per benchmark run: they take minutes (Noh ~16 min, Sedov ~3 min on
this kind of machine), so a result can be recorded to a JSON file and reused
(``bench_planar.py --reuse-peer``).  A result holds the example's own "Run took" time, the
process's wall and CPU time, the step count and the last output's particle fields.

Install PySPH as the docstring of ``benchmarks/fluid/bench_sph.py`` says.
"""

from __future__ import annotations

import json
import re
import resource
import subprocess
import tempfile
import time
from pathlib import Path

#: the examples this benchmark compares with: name -> PySPH module
EXAMPLES = {"noh": "pysph.examples.gas_dynamics.noh", "sedov": "pysph.examples.gas_dynamics.sedov"}

_LOADER = """
import json, sys
from pysph.solver.utils import load
data = load(sys.argv[1])
fluid = data["arrays"]["fluid"]
fields = {k: getattr(fluid, k).tolist() for k in ("x", "y", "u", "v", "rho", "p", "e", "m", "h")}
print(json.dumps({"fields": fields, "t": data["solver_data"]["t"],
                  "count": data["solver_data"]["count"]}))
"""


def _children_cpu_seconds() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def run_example(python: str, name: str, *extra: str) -> dict:
    """Run one example to its end time; its timings, step count and final fields."""
    if name not in EXAMPLES:
        raise ValueError(f"example {name!r}: allowed are {sorted(EXAMPLES)}")
    with tempfile.TemporaryDirectory() as out:
        cpu, start = _children_cpu_seconds(), time.perf_counter()
        run = subprocess.run(
            [python, "-m", EXAMPLES[name], "-d", out, "--pfreq", "1000000", *extra],
            capture_output=True,
            text=True,
            check=True,
        )
        wall, cpu = time.perf_counter() - start, _children_cpu_seconds() - cpu
        solve = float(re.search(r"Run took: ([0-9.]+) secs", run.stdout).group(1))
        last = sorted(Path(out).glob("*.npz"), key=lambda p: int(p.stem.rsplit("_", 1)[1]))[-1]
        loaded = json.loads(
            subprocess.run([python, "-c", _LOADER, str(last)], capture_output=True, text=True, check=True).stdout
        )
    return {
        "example": name,
        "module": EXAMPLES[name],
        "seconds": solve,
        "process_seconds": wall,
        "cpu_seconds": cpu,
        "steps": loaded["count"],
        "t": loaded["t"],
        "fields": loaded["fields"],
    }


def record(results: dict, path: str) -> None:
    Path(path).write_text(json.dumps(results))


def reuse(path: str) -> dict:
    """Results recorded by :func:`record` (the benchmark says that they are reused)."""
    return json.loads(Path(path).read_text())
