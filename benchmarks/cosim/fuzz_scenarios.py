"""Fuzz the scenario loader and plan with hostile scenarios; print the outcome counts.

    python benchmarks/cosim/fuzz_scenarios.py            # 5000 cases
    python benchmarks/cosim/fuzz_scenarios.py -n 20000 --no-plan --seed 7

Each case is a shipped scenario mutated by hypothesis (tests/cosim/scenario_fuzzing.py: keys
deleted, renamed, retyped, nested; NaN, infinities and huge numbers; control characters, lone
surrogates, non-UTF-8 bytes; YAML tags, complex and merge keys, anchors, alias bombs, deep
nesting; hostile ``--set`` strings), loaded as ``cosim run`` loads it, then planned
(``build_plan(build=False)``). The property: every case is accepted or refused with the documented
ScenarioError (or the plan's CosimError), within CASE_SECONDS. Any other exception, or a hang,
stops the run with the (shrunk) case that caused it.
"""

from __future__ import annotations

import argparse
import collections
import signal
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tests" / "cosim"))

from hypothesis import HealthCheck, given, seed, settings  # noqa: E402
from scenario_fuzzing import hostile_case, outcome  # noqa: E402

CASE_SECONDS = 20


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("-n", "--cases", type=int, default=5000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--no-plan", action="store_true", help="load only, do not build the plans")
    args = parser.parse_args(argv)
    counts, seconds = collections.Counter(), []
    tmp = Path(tempfile.mkdtemp(prefix="fuzz-scenarios-"))

    def timeout(signum, frame):
        raise TimeoutError(f"a case took more than {CASE_SECONDS} s")

    signal.signal(signal.SIGALRM, timeout)

    @seed(args.seed)
    @settings(max_examples=args.cases, deadline=None, database=None, suppress_health_check=list(HealthCheck))
    @given(hostile_case())
    def check(case):
        tic = time.perf_counter()
        signal.alarm(CASE_SECONDS)
        try:
            result = outcome(*case, tmp, plan=not args.no_plan)
        finally:
            signal.alarm(0)
        assert result in ("accepted", "ScenarioError", "CapabilityError"), result
        counts[result] += 1
        seconds.append(time.perf_counter() - tic)

    start = time.perf_counter()
    check()
    total = time.perf_counter() - start
    n = sum(counts.values())
    print(f"{n} hostile cases in {total:.1f} s (seed {args.seed}, plans {'off' if args.no_plan else 'on'})")
    for name, count in counts.most_common():
        print(f"  {name:<16} {count:6d}  ({count / n:.1%})")
    print("  other exceptions      0, hangs 0")
    print(
        f"  seconds per case: min {min(seconds):.2g}, median {statistics.median(seconds):.2g}, max {max(seconds):.2g}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
