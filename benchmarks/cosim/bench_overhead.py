"""The master's own cost per coupling step against a hand-written fmpy loop doing the same calls.

Two trivial pythonfmu FMUs (built here into a temporary folder) are coupled serial-staggered:
per step the fluid gets (q, v) by one fmi2SetReal, takes fmi2DoStep, returns p by one
fmi2GetReal; the structure gets the force and returns (q, v, a) likewise. The hand-written loop
makes exactly these six calls with fmpy's raw ctypes functions and prebuilt arrays (the floor;
~10 us/step) and, for reference, through fmpy's ``FMU2Slave`` methods. The master runs the
whole ``cosim.master.run`` (bookkeeping, interface energy, guard, recording to HDF5), timed over
its stepping loop between its own progress callbacks, so that its fixed cost (instantiation, file
creation, end-of-run work) is left out as it is from the hand-written loop.

    .venv/bin/python benchmarks/cosim/bench_overhead.py [--steps 100000] [--repeats 5] [--fused]

``--fused`` times instead the master's serial staggered step (``advance_fluid``, then
``advance_structure`` with the force of the new pressure) against the same step fused into one
written-out function (:func:`fused_step`, the same operations and rounding), interleaved, in CPU
time: a fused twin earns its place in ``cosim`` only where it saves at least 5 % per step.

Each ratio is taken from a master run and a hand-written loop measured next to each other (ABBA
order for the raw loop, the FMU2Slave loop right after); the median ratio and its spread over the
repeats are reported. Target: median master / hand-written fmpy loop <= 1.3, the loop
being the one through ``FMU2Slave`` (~16 us per step; libcosim runs these FMUs at 60-160 us, 4-10
times it). A stricter goal: <= 1.3 against the raw ctypes floor (~10 us).
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]


def build(out_dir):
    from pythonfmu.builder import FmuBuilder

    return (
        Path(FmuBuilder.build_FMU(HERE / "trivial_fluid.py", dest=out_dir)),
        Path(FmuBuilder.build_FMU(HERE / "trivial_structure.py", dest=out_dir)),
    )


def scenario(structure_fmu, steps, H=1e-6):
    from cosim.scenario import load_scenario

    return load_scenario(
        ROOT / "scenarios" / "seed_piston.yaml",
        [
            f"end_time={steps * H!r}",
            f"coupling.step={H!r}",
            "coupling.predictor=none",
            f"structure.fmu={structure_fmu}",
            "structure.input_hold=constant",
            "structure.parameters={}",
            "structure.variables={force: force, displacement: displacement, velocity: velocity, "
            "acceleration: acceleration}",
            "output.snapshot_times=[]",
            "output.flush_seconds=0.25",
            "coupling.guard.max_displacement=1.0e9",
        ],
    )


def time_master(fluid_fmu, structure_fmu, steps, out_dir, clock=time.perf_counter):
    """Seconds per coupling step of ``cosim.master.run``'s stepping loop.

    Timed between the master's own progress callbacks (every 64 steps): the first after step 64,
    the last after the final block, so instantiation, file creation and the end-of-run work are
    excluded as they are from the hand-written loop, while every per-step cost of the master
    (bookkeeping, interface energy, guard, recording and flushing to HDF5) is included: the rows
    are flushed every 0.25 s (8x as often as the default), so all but the last quarter second of
    them are converted and written inside the timed window. ``clock``: ``time.process_time`` counts
    the CPU time of this process (the FMUs run in it), which a shared machine disturbs less.
    """
    from cosim.master import run

    marks = []
    summary = run(
        scenario(structure_fmu, steps),
        out_dir / "bench.h5",
        overwrite=True,
        progress=False,
        fluid_fmu=fluid_fmu,
        on_step=lambda n, system: marks.append((n, clock())),
    )
    assert summary.complete and summary.steps_done == steps
    (n0, t0), (n1, t1) = marks[0], marks[-1]
    return (t1 - t0) / (n1 - n0)


def fused_step(self, system, n):
    """``SerialStaggered.step`` with ``advance_fluid`` and ``advance_structure`` written out in one
    function (the candidate twin the master does without: it saved less than 5 %)."""
    H = system.H
    q_end, v_end = self._predict(system, H)
    t0 = system.t_start + n * H
    inputs = system.fluid.inputs
    inputs[0] = system._qf * q_end + system._qo
    inputs[1] = system._vf * v_end + system._vo
    p = system._fluid_exchange(t0, H)[0]
    Ff, Fo = system._Ff, system._Fo
    dq = q_end - system.q_fluid
    gas_work = Ff * 0.5 * (system.p_end + p) * dq
    system.work_fluid += gas_work + Fo * dq
    system.gross_work += abs(gas_work)
    system.p_end, system.q_fluid, system.v_fluid = p, q_end, v_end
    force_end = Ff * p + Fo
    system.structure.inputs[0] = force_end
    out = system._structure_exchange(t0, H)
    q = out[0]
    mean_force = 0.5 * (system.F_end + force_end) if system.linear_hold else force_end
    system.work_structure += mean_force * (q - system.q_end)
    v = out[1]
    a = out[2] if system.has_acceleration else (v - system.v_end) / H
    system.q_end, system.v_end, system.a_end, system.F_end = q, v, a, force_end


def compare_fused(fluid_fmu, structure_fmu, steps, repeats, out_dir):
    """Per-step CPU times of the master with its serial staggered step and with :func:`fused_step`."""
    from cosim.strategies.staggered import SerialStaggered

    unfused_step = SerialStaggered.step
    fused, unfused = [], []
    for k in range(repeats):
        for variant in (fused_step, unfused_step) if k % 2 == 0 else (unfused_step, fused_step):
            SerialStaggered.step = variant
            try:
                (fused if variant is fused_step else unfused).append(
                    time_master(fluid_fmu, structure_fmu, steps, out_dir, clock=time.process_time)
                )
            finally:
                SerialStaggered.step = unfused_step
    ratios = [u / f for u, f in zip(unfused, fused)]
    print(f"CPU time per coupling step (median of {repeats}, {steps} steps, interleaved ABBA):")
    print(
        f"  master, fused_step (written out)  : {statistics.median(fused) * 1e6:7.2f} us "
        f"({min(fused) * 1e6:.2f} .. {max(fused) * 1e6:.2f})"
    )
    print(
        f"  master, advance_fluid + _structure: {statistics.median(unfused) * 1e6:7.2f} us "
        f"({min(unfused) * 1e6:.2f} .. {max(unfused) * 1e6:.2f})"
    )
    print(
        f"  ratio two parts / fused: median {statistics.median(ratios):.3f}, spread {min(ratios):.3f} .. "
        f"{max(ratios):.3f} (a fused twin is kept only at a median >= 1.05)"
    )


class _StandInSide:
    """A coupled-system side without an FMU: its stepper returns fixed outputs."""

    def __init__(self, n_inputs, outputs):
        self.inputs = [0.0] * n_inputs
        self.exchange = self
        self._outputs = outputs

    def step(self, t, h):
        return self._outputs


def compare_fused_bookkeeping(repeats, steps=200_000):
    """The same two steps on stand-in sides (no FMI calls): the master's own Python work per step."""
    from cosim.coupled import CoupledSystem, Transform
    from cosim.strategies.staggered import SerialStaggered

    def system():
        connections = {
            "structure.force": Transform(-0.01, 1000.0),
            "fluid.wall_displacement": Transform(),
            "fluid.wall_velocity": Transform(),
        }
        s = CoupledSystem(
            _StandInSide(2, [1e5]), _StandInSide(1, [0.0, 0.0, 0.0]), connections, 0.0, 1e-6, linear_hold=False
        )
        s.initialise(1e5, 0.0, 0.0, 0.0, 0.0)
        return s

    strategy = SerialStaggered(predictor="none")
    strategy.start(system())

    def seconds(step):
        s = system()
        start = time.process_time()
        for n in range(steps):
            step(strategy, s, n)
            s.commit()
        return (time.process_time() - start) / steps

    two, fused = [], []
    for k in range(repeats):
        for step in (fused_step, SerialStaggered.step) if k % 2 == 0 else (SerialStaggered.step, fused_step):
            (fused if step is fused_step else two).append(seconds(step))
    saved = statistics.median(two) - statistics.median(fused)
    print(
        f"  the same on stand-in sides (no FMI calls): two parts {statistics.median(two) * 1e9:.0f} ns, fused "
        f"{statistics.median(fused) * 1e9:.0f} ns: {saved * 1e9:.0f} ns saved per step"
    )


def time_hand_loop(fluid_fmu, structure_fmu, steps, raw=True, H=1e-6):
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave, fmi2Real, fmi2ValueReference

    slaves = []
    for path, name in ((fluid_fmu, "fluid"), (structure_fmu, "structure")):
        md = read_model_description(str(path))
        slave = FMU2Slave(
            guid=md.guid,
            unzipDirectory=extract(str(path)),
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        slave.instantiate()
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        slaves.append((slave, {v.name: v.valueReference for v in md.modelVariables}))
    (fl, fvr), (st, svr) = slaves
    area, p_amb = 0.01, 1.0e5
    t0 = time.perf_counter()
    if raw:
        f_in_vr = (fmi2ValueReference * 2)(fvr["wall_displacement"], fvr["wall_velocity"])
        f_in = (fmi2Real * 2)()
        f_out_vr = (fmi2ValueReference * 1)(fvr["wall_pressure"])
        f_out = (fmi2Real * 1)()
        s_in_vr = (fmi2ValueReference * 1)(svr["force"])
        s_in = (fmi2Real * 1)()
        s_out_vr = (fmi2ValueReference * 3)(svr["displacement"], svr["velocity"], svr["acceleration"])
        s_out = (fmi2Real * 3)()
        fc, sc = fl.component, st.component
        f_set, f_step, f_get = (fl._functions[n] for n in ("fmi2SetReal", "fmi2DoStep", "fmi2GetReal"))
        s_set, s_step, s_get = (st._functions[n] for n in ("fmi2SetReal", "fmi2DoStep", "fmi2GetReal"))
        for n in range(steps):
            t = n * H
            f_in[0], f_in[1] = s_out[0], s_out[1]
            f_set(fc, f_in_vr, 2, f_in)
            f_step(fc, t, H, 1)
            f_get(fc, f_out_vr, 1, f_out)
            s_in[0] = -area * (f_out[0] - p_amb)
            s_set(sc, s_in_vr, 1, s_in)
            s_step(sc, t, H, 1)
            s_get(sc, s_out_vr, 3, s_out)
    else:
        q = v = 0.0
        fin, fout = [fvr["wall_displacement"], fvr["wall_velocity"]], [fvr["wall_pressure"]]
        sin, sout = [svr["force"]], [svr["displacement"], svr["velocity"], svr["acceleration"]]
        for n in range(steps):
            t = n * H
            fl.setReal(fin, [q, v])
            fl.doStep(t, H)
            p = fl.getReal(fout)[0]
            st.setReal(sin, [-area * (p - p_amb)])
            st.doStep(t, H)
            q, v, _ = st.getReal(sout)
    elapsed = time.perf_counter() - t0
    for slave, _ in slaves:
        slave.terminate()
        slave.freeInstance()
    return elapsed


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", type=int, default=200_000)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument(
        "--fused", action="store_true", help="time the fused serial staggered step against its two parts instead"
    )
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        fluid_fmu, structure_fmu = build(tmp)
        if args.fused:
            compare_fused(fluid_fmu, structure_fmu, args.steps, args.repeats, tmp)
            compare_fused_bookkeeping(args.repeats)
            return
        master, raw, slave, ratios, slave_ratios = [], [], [], [], []
        for k in range(args.repeats):
            # interleaved, the order alternating (ABBA): a slow spell of the shared machine hits both
            # sides of a ratio alike, and each ratio is taken from measurements made next to each other
            if k % 2 == 0:
                m = time_master(fluid_fmu, structure_fmu, args.steps, tmp)
                r = time_hand_loop(fluid_fmu, structure_fmu, args.steps, raw=True) / args.steps
            else:
                r = time_hand_loop(fluid_fmu, structure_fmu, args.steps, raw=True) / args.steps
                m = time_master(fluid_fmu, structure_fmu, args.steps, tmp)
            master.append(m)
            raw.append(r)
            ratios.append(m / r)
            slave.append(time_hand_loop(fluid_fmu, structure_fmu, args.steps, raw=False) / args.steps)
            slave_ratios.append(m / slave[-1])
        m, r, s = (statistics.median(x) * 1e6 for x in (master, raw, slave))
        print(f"per coupling step (median of {args.repeats}, {args.steps} steps):")
        print(f"  hand-written loop, raw fmi2 ctypes calls : {r:7.2f} us")
        print(f"  hand-written loop, fmpy FMU2Slave methods: {s:7.2f} us")
        print(f"  cosim master (serial_staggered, HDF5)    : {m:7.2f} us")
        for what, values, note in (
            ("FMU2Slave loop", slave_ratios, "target: median <= 1.3 (the loop libcosim costs 4-10x of)"),
            ("raw loop", ratios, "our stricter goal: median <= 1.3 of the floor"),
        ):
            print(
                f"  ratio master / {what}: median {statistics.median(values):.3f}, spread {min(values):.3f} .. "
                f"{max(values):.3f} over {args.repeats} interleaved repeats  ({note})"
            )


if __name__ == "__main__":
    main()
