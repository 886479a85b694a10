"""Measurements quoted in docs/explanation/structure.md: ``python benchmarks/structure/hht_report.py``.

Prints markdown tables: HHT-α period elongation and amplitude decay measured by stepping against
the amplification matrix, the high-frequency spectral radius, convergence orders against an exact
solution, the paper's piston under a step load, Newton residual sequences, and the cost per call.
Takes about half a minute on one core.
"""

import math
import time

import numpy as np

from structure.analysis import spectral_properties
from structure.energy import mechanical_energy
from structure.hht import HHTStepper
from structure.models import CallableModel, CubicSpringModel, LinearModel, piston_model
from structure.state import StructureState


def _oscillator(period=1.0, damping_ratio=0.0, mass=1.0):
    stiffness = mass * (2 * math.pi / period) ** 2
    return piston_model(mass, 2 * damping_ratio * math.sqrt(stiffness * mass), stiffness)


def _free_vibration(alpha, dt, n_steps):
    stepper = HHTStepper(_oscillator(), alpha=alpha)
    state = stepper.initial_state(0.0, 1.0, 0.0, 0.0)
    q = [1.0]
    for _ in range(n_steps):
        state = stepper.step(state, dt, 0.0, 0.0)
        q.append(state.q[0])
    return dt * np.arange(n_steps + 1), np.array(q)


def _zero_crossing_period(t, q):
    up = np.where((q[:-1] < 0) & (q[1:] >= 0))[0]
    crossings = t[up] + (t[up + 1] - t[up]) * (-q[up]) / (q[up + 1] - q[up])
    return (crossings[-1] - crossings[0]) / (len(crossings) - 1)


def _cycle_amplitude(t, q, start, n_samples, omega):
    window = slice(start, start + n_samples)
    basis = np.column_stack((np.cos(omega * t[window]), np.sin(omega * t[window])))
    return float(np.hypot(*np.linalg.lstsq(basis, q[window], rcond=None)[0]))


def _linear_prediction_root(q):
    design = np.column_stack((q[1:-1], q[:-2]))
    p1, p2 = np.linalg.lstsq(design, q[2:], rcond=None)[0]
    roots = np.roots([1.0, -p1, -p2])
    return roots[np.argmax(roots.imag)]


def spectral_table(n_cycles=40, skip=30):
    lines = [
        "| Δt/T | α | T̄/T − 1 (matrix) | T̄/T − 1 (stepped) | decay/cycle (matrix) | decay/cycle (stepped) "
        "| max difference, linear-prediction fit |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in (0.01, 0.05, 0.1):
        for alpha in (0.0, -0.1, -0.3):
            theory = spectral_properties(alpha, 2 * math.pi * r)
            t, q = _free_vibration(alpha, r, int(round(n_cycles / r)))
            period = _zero_crossing_period(t, q)
            samples = int(round(period / r))
            first, last = skip, len(q) - samples - 1
            ratio = _cycle_amplitude(t, q, last, samples, 2 * math.pi / period) / _cycle_amplitude(
                t, q, first, samples, 2 * math.pi / period
            )
            decay = 1.0 - ratio ** ((period / r) / (last - first))
            root = _linear_prediction_root(q[skip:])
            phase = np.angle(root)
            fitted = (2 * math.pi * r / phase - 1.0, 1.0 - abs(root) ** (2 * math.pi / phase))
            difference = max(
                abs(fitted[0] - theory.period_elongation), abs(fitted[1] - theory.amplitude_decay_per_cycle)
            )
            lines.append(
                f"| {r} | {alpha:g} | {theory.period_elongation:.4e} | {period - 1:.4e} | "
                f"{max(theory.amplitude_decay_per_cycle, 0.0):.4e} | {decay:.2e} | {difference:.0e} |"
            )
    return "\n".join(lines)


def spectral_radius_table():
    lines = ["| α | (1+α)/(1−α) | ρ at ωΔt = 1e2 | 1e4 | 1e6 |", "|---|---|---|---|---|"]
    for alpha in (0.0, -0.1, -0.3, -1.0 / 3.0):
        radii = []
        for omega_dt in (1e2, 1e4, 1e6):
            stepper = HHTStepper(piston_model(1.0, 0.0, omega_dt**2), alpha=alpha)
            columns = [stepper.step(StructureState(0.0, *unit), 1.0, 0.0, 0.0) for unit in np.eye(3)]
            matrix = np.array([[s.q[0], s.v[0], s.a[0]] for s in columns]).T
            radii.append(float(np.max(np.abs(np.linalg.eigvals(matrix)))))
        lines.append(
            f"| {alpha:.4g} | {(1 + alpha) / (1 - alpha):.6f} | " + " | ".join(f"{x:.6f}" for x in radii) + " |"
        )
    return "\n".join(lines)


def _forced_exact(t, m, c, k, amplitude, forcing, q0, v0):
    omega, zeta = math.sqrt(k / m), c / (2 * math.sqrt(k * m))
    omega_d = omega * math.sqrt(1 - zeta**2)
    gain = amplitude / (k - m * forcing**2 + 1j * c * forcing)
    a_cos = q0 - gain.imag
    a_sin = (v0 - forcing * gain.real + zeta * omega * a_cos) / omega_d
    decay = math.exp(-zeta * omega * t)
    hom = decay * (a_cos * math.cos(omega_d * t) + a_sin * math.sin(omega_d * t))
    hom_v = -zeta * omega * hom + decay * omega_d * (-a_cos * math.sin(omega_d * t) + a_sin * math.cos(omega_d * t))
    q = (gain * np.exp(1j * forcing * t)).imag + hom
    v = (1j * forcing * gain * np.exp(1j * forcing * t)).imag + hom_v
    return q, v, (amplitude * math.sin(forcing * t) - c * v - k * q) / m


def convergence_table(levels=(40, 80, 160, 320)):
    m, k = 1.0, (2 * math.pi) ** 2
    c, force, forcing, q0, v0 = 2 * 0.05 * math.sqrt(k * m), 1.0, 2 * math.pi * 0.37, 0.1, 0.2
    model = piston_model(m, c, k)

    def load(t):
        return force * math.sin(forcing * t)

    lines = [
        "| α | q | q̇ | a_n vs q̈(t_n+αΔt) | M⁻¹(Q−f) vs q̈(t_n) | a_n vs q̈(t_n) | max error of q at Δt = T/320 |",
        "|---|---|---|---|---|---|---|",
    ]
    for alpha in (0.0, -0.05, -0.1, -0.3, -1.0 / 3.0):
        stepper = HHTStepper(model, alpha=alpha)
        errors = []
        for n_per in levels:
            dt, worst = 1.0 / n_per, np.zeros(5)
            state = stepper.initial_state(0.0, q0, v0, load(0.0))
            for n in range(3 * n_per):
                state = stepper.step(state, dt, load(n * dt), load((n + 1) * dt))
                if (n + 1) % (n_per // 20) == 0:
                    t = (n + 1) * dt
                    q, v, a = _forced_exact(t, m, c, k, force, forcing, q0, v0)
                    a_shift = _forced_exact(t + alpha * dt, m, c, k, force, forcing, q0, v0)[2]
                    equilibrium = model.equilibrium_acceleration(state.q, state.v, load(t))[0]
                    worst = np.maximum(
                        worst,
                        np.abs([state.q[0] - q, state.v[0] - v, state.a[0] - a_shift, equilibrium - a, state.a[0] - a]),
                    )
            errors.append(worst)
        errors = np.array(errors)
        orders = [np.polyfit(np.log(1.0 / np.array(levels)), np.log(errors[:, i]), 1)[0] for i in range(5)]
        lines.append(f"| {alpha:.4g} | " + " | ".join(f"{o:.3f}" for o in orders) + f" | {errors[-1, 0]:.2e} |")
    return "\n".join(lines)


def piston_step_load_table(force=-2.0e4, n_periods=20):
    m, c, k = 0.5, 0.01, 1e5
    omega, zeta = math.sqrt(k / m), c / (2 * math.sqrt(k * m))
    omega_d, period = omega * math.sqrt(1 - zeta**2), 2 * math.pi * math.sqrt(m / k)
    static = abs(force) / k
    lines = [
        "| α | Δt | max \\|q − q_exact\\| / (F/k) over 20 periods | max \\|q − q_undamped\\| / (F/k) |",
        "|---|---|---|---|",
    ]
    for alpha in (0.0, -0.1):
        for per_sample in (2, 20):
            stepper = HHTStepper(piston_model(m, c, k), alpha=alpha)
            state = stepper.initial_state(0.0, 0.0, 0.0, force)
            worst = worst_undamped = 0.0
            for j in range(1, 100 * n_periods + 1):
                t = j * period / 100
                state = stepper.advance(state, t, force, force, max_step=period / (100 * per_sample))
                exact = (
                    force
                    / k
                    * (
                        1
                        - math.exp(-zeta * omega * t)
                        * (math.cos(omega_d * t) + zeta * omega / omega_d * math.sin(omega_d * t))
                    )
                )
                worst = max(worst, abs(state.q[0] - exact) / static)
                worst_undamped = max(worst_undamped, abs(state.q[0] - force / k * (1 - math.cos(omega * t))) / static)
            lines.append(f"| {alpha:g} | T/{100 * per_sample} | {worst:.2e} | {worst_undamped:.2e} |")
    return "\n".join(lines)


def newton_table():
    lines = ["| model | α | Δt/T0 | relative residuals ‖R‖∞/scale, one per iteration |", "|---|---|---|---|"]
    period0 = 2 * math.pi * math.sqrt(0.5 / 1e5)
    for k3, amplitude in ((1e9, 0.01), (-1e9, 0.004)):
        for alpha in (0.0, -0.3):
            for ratio in (0.01, 0.1, 0.2):
                stepper = HHTStepper(CubicSpringModel(0.5, 0.01, 1e5, k3), alpha=alpha, newton_tol=1e-14)
                _, report = stepper.step_with_report(
                    stepper.initial_state(0.0, amplitude, 0.0, 0.0), ratio * period0, 0.0, 0.0
                )
                residuals = ", ".join(f"{r:.1e}" for r in report.residuals)
                lines.append(f"| k3 = {k3:g}, q0 = {amplitude} | {alpha:g} | {ratio} | {residuals} |")
    return "\n".join(lines)


def _microseconds(call, number):
    best = math.inf
    for _ in range(5):
        start = time.perf_counter()
        for _ in range(number):
            call()
        best = min(best, (time.perf_counter() - start) / number)
    return best * 1e6


def timing_table():
    piston = HHTStepper(piston_model(0.5, 0.01, 1e5), alpha=-0.05)
    cubic = HHTStepper(CubicSpringModel(0.5, 0.01, 1e5, 1e9), alpha=-0.05)
    masses, springs = np.array([1.0, 2.0, 1.5]), np.array([400.0, 300.0, 200.0, 100.0])
    K = np.diag(springs[:-1] + springs[1:]) - np.diag(springs[1:-1], 1) - np.diag(springs[1:-1], -1)
    chain = HHTStepper(LinearModel(np.diag(masses), 1e-3 * K, K), alpha=-0.05)
    p0 = piston.initial_state(0.0, 0.0, 0.0, -100.0)
    c0 = cubic.initial_state(0.0, 0.001, 0.0, -100.0)
    m0 = chain.initial_state(0.0, np.zeros(3), np.zeros(3), np.ones(3))
    ones = np.ones(3)
    k1, k3, c = 1e5, 1e9, 0.01
    callable_cubic = HHTStepper(
        CallableModel(
            [[0.5]],
            lambda q, v: k1 * q + k3 * q**3 + c * v,
            lambda q, v: (np.array([[k1 + 3 * k3 * q[0] ** 2]]), np.array([[c]])),
            damping_force=lambda q, v: c * v,
        ),
        alpha=-0.05,
    )
    cc0 = callable_cubic.initial_state(0.0, 0.001, 0.0, -100.0)
    rows = [
        ("piston, advance over one step (1 sub-step)", lambda: piston.advance(p0, 1e-5, -100.0, -110.0, 1e-5), 20000),
        ("piston, advance over 10 sub-steps", lambda: piston.advance(p0, 1e-4, -100.0, -110.0, 1e-5), 2000),
        ("piston, step", lambda: piston.step(p0, 1e-5, -100.0, -110.0), 20000),
        ("cubic spring, advance (1 sub-step, Newton)", lambda: cubic.advance(c0, 1e-5, -100.0, -110.0, 1e-5), 5000),
        ("3-DOF chain, advance (1 sub-step)", lambda: chain.advance(m0, 1e-3, ones, ones, 1e-3), 10000),
        (
            "cubic spring as a CallableModel, advance (1 sub-step, Newton on arrays)",
            lambda: callable_cubic.advance(cc0, 1e-5, -100.0, -110.0, 1e-5),
            5000,
        ),
    ]
    lines = ["| call | µs per call |", "|---|---|"]
    for label, call, number in rows:
        lines.append(f"| {label} | {_microseconds(call, number):.1f} |")

    # A master's loop: t_end = t_n + H with t_n = n·H, so t_end − t jitters in the last bits.
    stepper = HHTStepper(piston_model(0.5, 0.01, 1e5), alpha=-0.05)
    state = stepper.initial_state(0.0, 0.0, 0.0, 0.0)
    H, n_steps = 1e-6, 200000
    start = time.perf_counter()
    for n in range(n_steps):
        state = stepper.advance(state, n * H + H, -100.0, -100.0, H)
    elapsed = time.perf_counter() - start
    lines.append(
        f"| master-like loop, {n_steps} communication steps of {H:g} s: µs per step "
        f"(distinct step sizes seen: {len(stepper._propagators)}) | {elapsed / n_steps * 1e6:.1f} |"
    )
    return "\n".join(lines)


def energy_table(n_steps=5000):
    """α = 0: drift of ½mv² + ½kq². α < 0: HHT's algorithmic energy
    E = ½mv² + ½kq² + ½|μ|k(q_n − q_{n−1})² + (α²/8)Δt² m a², μ = α(½ + α), which obeys
    E_{n+1} − E_n = −½|μ|k(Δd)² − |α|(α²/4)Δt² m (Δa)² exactly: the residual of that identity,
    and how often the mechanical energy alone rises."""
    lines = [
        r"| α | Δt/T | max \|E_n/E_0 − 1\| (α = 0) or identity residual / E_0 (α < 0) "
        "| steps where ½mv²+½kq² rises by > 1e-12·E_0 | E_mech after 50 periods / E_0 |",
        "|---|---|---|---|---|",
    ]
    model = _oscillator()
    k, m = model.stiffness_matrix[0, 0], model.mass_matrix[0, 0]
    for alpha in (0.0, -0.1, -0.3):
        mu = abs(alpha * (0.5 + alpha))
        for r in (0.01, 0.1):
            stepper = HHTStepper(model, alpha=alpha)
            state = stepper.initial_state(0.0, 1.0, 0.3, 0.0)
            e0 = mechanical_energy(model, state)

            def algorithmic(s, d, mu=mu, alpha=alpha, r=r):
                return mechanical_energy(model, s) + 0.5 * mu * k * d * d + alpha**2 / 8 * r * r * m * s.a[0] ** 2

            d, worst, rises, previous = 0.0, 0.0, 0, e0
            after_50 = math.nan
            for n in range(n_steps):
                new = stepper.step(state, r, 0.0, 0.0)
                d_new = new.q[0] - state.q[0]
                energy = mechanical_energy(model, new)
                if alpha == 0.0:
                    worst = max(worst, abs(energy / e0 - 1))
                else:
                    dissipation = (
                        0.5 * mu * k * (d_new - d) ** 2
                        + abs(alpha) * alpha**2 / 4 * r * r * m * (new.a[0] - state.a[0]) ** 2
                    )
                    worst = max(worst, abs(algorithmic(new, d_new) - algorithmic(state, d) + dissipation) / e0)
                rises += energy > previous + 1e-12 * e0  # rises beyond round-off
                if abs((n + 1) * r - 50.0) < 0.5 * r:
                    after_50 = energy / e0
                state, d, previous = new, d_new, energy
            lines.append(f"| {alpha:g} | {r} | {worst:.1e} | {rises} of {n_steps} | {after_50:.3e} |")
    return "\n".join(lines)


def main():
    sections = [
        ("Period elongation and amplitude decay (undamped, 40 periods)", spectral_table),
        ("Spectral radius, amplification matrix extracted by stepping", spectral_radius_table),
        ("Convergence orders (sup over 3 periods, forced damped oscillator, Δt = T/40 … T/320)", convergence_table),
        (
            "The paper's piston (m = 0.5 kg, c = 0.01 kg/s, k = 1e5 N/m) under a step load F = −2e4 N",
            piston_step_load_table,
        ),
        ("Energy", energy_table),
        ("Newton on the cubic spring (m = 0.5, c = 0.01, k1 = 1e5)", newton_table),
        ("Cost per call", timing_table),
    ]
    for title, table in sections:
        start = time.perf_counter()
        text = table()
        print(f"### {title}\n\n{text}\n\n({time.perf_counter() - start:.1f} s)\n", flush=True)


if __name__ == "__main__":
    main()
