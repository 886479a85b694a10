"""The FMU, master and corpus tests with all C code under AddressSanitizer.

The C code: the pythonfmu shim, the C structure FMUs (``fmus/c_structure/model.h`` behind
``fmi2.c`` and ``fmi3.c``) and the test corpus's oscillator (``tests/fmu_corpus``), each compiled
by :func:`fmus.native.compile_shared_library`.

Builds the FMUs with ``FSI_FMI_SANITIZE=address`` (into ``build/fmus-address/``; the FMU tests build
their own into a temporary folder the same way) and runs ``pytest`` with the ASan runtime preloaded
into the Python host, together with libstdc++ (pythonfmu's binary throws C++ exceptions; ASan must
find ``__cxa_throw`` when it starts), Python's allocator switched to plain ``malloc`` (so ASan
sees every Python object's memory) and leak detection off (the interpreter frees little at exit).
Every process that ASan stops writes a report ``<reports>/asan.<pid>``; the script prints their
number and the pytest summary, and exits non-zero unless the tests pass with zero reports.

    .venv/bin/python benchmarks/fmus/asan_check.py        # tests/fmus, tests/cosim, tests/fmu_corpus
    .venv/bin/python benchmarks/fmus/asan_check.py tests/fmus -x   # any pytest arguments
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def runtime_library(name: str) -> str:
    path = subprocess.run(
        [os.environ.get("CC", "gcc"), f"-print-file-name={name}"], capture_output=True, text=True, check=True
    ).stdout.strip()
    if not Path(path).is_file():
        sys.exit(f"the C compiler knows no {name} (got {path!r}): install gcc's AddressSanitizer runtime")
    return path


def main(argv: list[str]) -> int:
    reports = Path(tempfile.mkdtemp(prefix="asan-reports-"))
    env = dict(
        os.environ,
        FSI_FMI_SANITIZE="address",
        PYTHONMALLOC="malloc",
        LD_PRELOAD=f"{runtime_library('libasan.so')} {runtime_library('libstdc++.so')}",
        ASAN_OPTIONS=f"detect_leaks=0:log_path={reports}/asan",
    )
    subprocess.run([sys.executable, "-m", "cosim.cli", "build-fmus"], cwd=ROOT, env=env, check=True)
    args = argv or ["tests/fmus", "tests/cosim", "tests/fmu_corpus"]
    tests = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", *args],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
    )
    found = sorted(reports.glob("asan.*"))
    summary = next(
        (line for line in reversed(tests.stdout.splitlines()) if re.search(r"\d+ (passed|failed|error)", line)),
        "(no pytest summary)",
    )
    print(f"pytest {' '.join(args)} under AddressSanitizer: {summary}")
    print(f"ASan reports: {len(found)} (in {reports})")
    for report in found[:5]:
        print(f"--- {report.name}\n" + "\n".join(report.read_text().splitlines()[:12]))
    if tests.returncode != 0:
        print(tests.stdout[-4000:])
    return 0 if tests.returncode == 0 and not found else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
