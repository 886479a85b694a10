"""Helpers shared by the study tests (a uniquely named module: the test folders are not packages)."""

import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SEED = ROOT / "scenarios" / "seed_piston.yaml"
RIGID = ROOT / "scenarios" / "shock_tube_rigid.yaml"

#: a rigid-tube study small enough for tests: 100-200 particles to 0.75 ms (~0.1 s per run)
RIGID_SMALL = f"""
scenario: {RIGID}
set: {{end_time: 0.75e-3, fluid.n_particles: 100}}
"""


def write_study(folder, text, name="s.yaml") -> Path:
    path = Path(folder) / name
    path.write_text(textwrap.dedent(text))
    return path


def quiet(lines):
    """A ``log`` for run_study that keeps the lines."""
    return lines.append
