"""Cost of FMI calls on the project's FMUs, through fmpy's FMU2Slave (what cosim/fmi/fmi2.py uses).

    .venv/bin/python benchmarks/fmus/bench_fmu_calls.py [--repeats 5] [--steps 20000]

Reports, per FMU, the median over repeats of:
- one communication step: setReal(input) + doStep + getReal(3 outputs), in µs;
- one doStep alone, in µs;
- one save/restore pair: fmi2GetFMUstate + fmi2SetFMUstate + fmi2FreeFMUstate, in µs.
The structure FMUs use one internal step per communication step (max_step = H), so the numbers
are the adapter's and pythonfmu's overhead plus one HHT-α (or RK4) step.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time

import fmpy
from fmpy.fmi2 import FMU2Slave

from fmus.build import ensure_fmu
from fmus.specs import SPECS

H = 1.0e-4
CASES = {
    "fsi_structure": ("force", ("displacement", "velocity", "acceleration"), {"max_step": H}),
    "c_structure": ("F", ("s", "v", "a"), {"h_max": H}),
}


def open_fmu(name, build_dir):
    path = ensure_fmu(name, build_dir)
    unzipped = fmpy.extract(str(path), tempfile.mkdtemp(prefix=f"bench_{name}_"))
    md = fmpy.read_model_description(unzipped)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=name, instanceName=name)
    fmu.instantiate()
    spec = SPECS[name]
    fmu.setupExperiment(startTime=0.0)
    for parameter, value in CASES[name][2].items():
        fmu.setReal([spec.value_reference(parameter)], [value])
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    return fmu, spec


def per_call_us(function, count):
    start = time.perf_counter()
    for _ in range(count):
        function()
    return (time.perf_counter() - start) / count * 1e6


def measure(name, steps, build_dir):
    fmu, spec = open_fmu(name, build_dir)
    input_name, outputs, _ = CASES[name]
    vin = [spec.value_reference(input_name)]
    vout = [spec.value_reference(o) for o in outputs]
    clock = {"n": 0}

    def communication_step():
        n = clock["n"]
        fmu.setReal(vin, [100.0])
        fmu.doStep(n * H, H)
        fmu.getReal(vout)
        clock["n"] = n + 1

    def do_step():
        n = clock["n"]
        fmu.doStep(n * H, H)
        clock["n"] = n + 1

    def save_restore():
        state = fmu.getFMUstate()
        fmu.setFMUstate(state)
        fmu.freeFMUstate(state)

    result = {"step": per_call_us(communication_step, steps), "doStep": per_call_us(do_step, steps)}
    if spec.capabilities["canGetAndSetFMUstate"]:
        result["save_restore"] = per_call_us(save_restore, steps)
    fmu.terminate()
    fmu.freeInstance()
    return result


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--steps", type=int, default=20_000)
    parser.add_argument("--build-dir", default=None, help="FMU folder (default: fmus.build.default_build_dir())")
    args = parser.parse_args()
    print("| FMU | set + doStep + get [µs] | doStep [µs] | save/restore pair [µs] |")
    print("|---|---|---|---|")
    for name in CASES:
        runs = [measure(name, args.steps, args.build_dir) for _ in range(args.repeats)]
        med = {key: statistics.median(r[key] for r in runs) for key in runs[0]}
        pair = f"{med['save_restore']:.1f}" if "save_restore" in med else "not supported"
        print(f"| {name} | {med['step']:.1f} | {med['doStep']:.1f} | {pair} |")


if __name__ == "__main__":
    main()
