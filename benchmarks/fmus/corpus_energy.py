"""The energy balance of the seed case (scenarios/seed_piston.yaml, 30 ms, 500 particles) with each
structure: the builtin HHT-alpha FMU (which reports its energies), the C structure and the corpus
FMUs (whose energies the master computes from their mass, stiffness and damping, except
energy_oscillator, which reports them). Prints each run's largest balance error against the gross
work of the gas on the piston, and the largest value of each term of the error.

    .venv/bin/python benchmarks/fmus/corpus_energy.py [OUT_DIR]
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path[:0] = [str(ROOT / "tests" / "fmu_corpus")]

from build_corpus import build_corpus  # noqa: E402
from corpus_testing import MAPPINGS, SEED, corpus_scenario  # noqa: E402

from cosim.energy_balance import CONTRIBUTORS  # noqa: E402
from cosim.master import run  # noqa: E402
from cosim.scenario import load_scenario  # noqa: E402

C_SCENARIO = SEED.parent / "seed_piston_c_structure.yaml"
FULL = ["output.snapshot_times=[]"]


def main(out_dir):
    out_dir = Path(out_dir)
    corpus = build_corpus(out_dir / "corpus")
    runs = [
        ("builtin held", load_scenario(SEED, FULL + ["structure.input_hold=constant"])),
        ("c_structure held", load_scenario(C_SCENARIO, FULL + ["structure.input_hold=constant"])),
    ]
    runs += [(name, corpus_scenario(corpus[name], name, *FULL, short=False)) for name in sorted(MAPPINGS)]
    short = {
        "fluid_time_integration": "fluid",
        "wall_pressure_mismatch": "wall pressure",
        "interface_energy": "interface",
        "structure_time_integration": "structure",
        "ambient_mismatch": "ambient",
    }
    print(
        "| structure | energies from | max balance error / G | G [J] | "
        + " | ".join(f"max {short[c]} [J]" for c in CONTRIBUTORS)
        + " |"
    )
    print("|---|---|---|---|" + "---|" * len(CONTRIBUTORS))
    for i, (label, scenario) in enumerate(runs):
        summary = run(scenario, out_dir / f"run{i}.h5", progress=False)
        balance = summary.extras["energy_balance"]
        if not summary.complete or "not_available" in balance:
            print(f"| {label} | {summary.reason if not summary.complete else balance['not_available']} |")
            continue
        reported = all(source.startswith("FMU output") for source in balance["structure_energy"].values())
        terms = " | ".join(f"{balance['contributors_max_abs_J'][c]:.3g}" for c in CONTRIBUTORS)
        print(
            f"| {label} | {'its outputs' if reported else 'the master'} | {balance['relative_error']:.3g} | "
            f"{balance['scale_J']:.4g} | {terms} |",
            flush=True,
        )


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else tempfile.mkdtemp(prefix="corpus_energy_"))
