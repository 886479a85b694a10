"""The seed case (scenarios/seed_piston.yaml, 30 ms, 500 particles) with each corpus FMU, the C
structure held and ramped, and its FMI 3.0 build: the piston's gap to the builtin HHT structure
(default: force ramped), to the builtin holding its force, to the exact oscillator under the same
held force (c_structure, RK4, h_max = 1e-7), and each structure's own integration error (its
displacement against the exact response to the very force it was given).

    .venv/bin/python benchmarks/fmus/corpus_seed.py [OUT_DIR]
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path[:0] = [str(ROOT / "tests" / "fmu_corpus")]

from build_corpus import build_corpus  # noqa: E402
from corpus_testing import MAPPINGS, SEED, TO_PISTON, corpus_scenario, exact_response  # noqa: E402

from cosim.master import run  # noqa: E402
from cosim.results import read_results  # noqa: E402
from cosim.scenario import load_scenario  # noqa: E402

C_SCENARIO = SEED.parent / "seed_piston_c_structure.yaml"
FULL = ["output.snapshot_times=[]"]


def _run(label, scenario, out_dir):
    out = out_dir / f"{label}.h5"
    t0 = time.perf_counter()
    summary = run(scenario, out, progress=False)
    wall = time.perf_counter() - t0
    if not summary.complete:
        return label, None, summary.reason
    res = read_results(out)
    return label, (res["interface/time"], res["interface/displacement"], res["interface/force"], wall), ""


def main(out_dir):
    out_dir = Path(out_dir)
    corpus = build_corpus(out_dir / "corpus")
    runs = [
        ("builtin (ramped, default)", load_scenario(SEED, FULL)),
        ("builtin held", load_scenario(SEED, FULL + ["structure.input_hold=constant"])),
        (
            "exact held",
            load_scenario(
                C_SCENARIO, FULL + ["structure.input_hold=constant", "structure.parameters={m: 0.5, h_max: 1.0e-7}"]
            ),
        ),
        ("c_structure held", load_scenario(C_SCENARIO, FULL + ["structure.input_hold=constant"])),
        ("c_structure ramped", load_scenario(C_SCENARIO, FULL + ["structure.input_hold=linear"])),
        (
            "c_structure3 ramped",
            load_scenario(C_SCENARIO, FULL + ["structure.fmu=c_structure3", "structure.input_hold=linear"]),
        ),
    ]
    runs += [(name, corpus_scenario(corpus[name], name, *FULL, short=False)) for name in sorted(MAPPINGS)]
    results = {}
    for label, scenario in runs:
        _, data, why = _run(label.split(" ")[0] + "_" + str(len(results)), scenario, out_dir)
        results[label] = data
        print(f"ran {label}: {'ok' if data else why}", flush=True)
    builtin, held, exact = (results[k][1] for k in ("builtin (ramped, default)", "builtin held", "exact held"))
    print(f"\nmax |q| builtin: {np.max(np.abs(builtin)):.4g} m\n")
    print(
        "| structure | max gap to builtin (ramped) [m] | to builtin held [m] | to exact held [m] | own integration "
        "error [m] | wall [s] |"
    )
    print("|---|---|---|---|---|---|")
    for label, data in results.items():
        t, y, force, wall = data
        rest = 0.25 if label == "flipped_piston" else 0.0
        own = np.max(np.abs((y - rest) - exact_response(t, force)))
        q = TO_PISTON.get(label, lambda x: x)(y)
        gaps = [np.max(np.abs(q - ref)) for ref in (builtin, held, exact)]
        print(f"| {label} | {gaps[0]:.3g} | {gaps[1]:.3g} | {gaps[2]:.3g} | {own:.3g} | {wall:.2f} |")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else tempfile.mkdtemp(prefix="corpus_seed_"))
