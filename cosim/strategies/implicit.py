"""Implicit (strongly coupled) Gauss–Seidel coupling: sub-iterations with FMU state rollback.

Within each coupling step ``[t_n, t_{n+1}]`` the staggered sequence of the seed paper's Fig. 4 (the
gas, paper §2–3, loading the piston of eq. (28)) is repeated until the interface converges —
Piperno & Farhat (2001) call such sub-iterations the way back to the monolithic scheme; van
Brummelen (2009) shows that for a compressible flow they converge fast as H -> 0, even where
explicit staggering is unstable (added-mass ratio rho c A H / m of order one and above).

The iterated interface quantity is the force at ``t_{n+1}``, ``F``, and the fixed-point map is
``G(F)`` = the force the fluid returns when the wall follows the structure's response to ``F``:

1. save both FMUs at ``t_n`` (fmi2GetFMUstate; both must declare canGetAndSetFMUstate);
2. prediction: advance the fluid with the wall moving to the structural predictor's ``(q, v)`` —
   exactly the explicit serial staggered step — and take its force as the first guess ``F_1``;
3. evaluation k: restore both FMUs (fmi2SetFMUstate), advance the structure with ``F_k`` to
   ``(q_k, v_k)``, advance the fluid with the wall moving to ``(q_k, v_k)``: ``G(F_k)``;
4. converged when, for every quantity, ``|r| <= atol + rtol |value|``, with the force residual
   ``r = G(F_k) - F_k`` (the structure felt the force the fluid makes) and the displacement and
   velocity residuals ``(q_k, v_k) - (q_{k-1}, v_{k-1})`` (for k = 1: minus the predicted wall
   motion the force ``F_1`` came from), so a step can converge at its first evaluation when the
   prediction was right;
5. otherwise the accelerator (:data:`cosim.acceleration.ACCELERATIONS`: ``none``, ``constant``,
   ``aitken``, ``iqn-ils`` with optional reuse of earlier steps) makes ``F_{k+1}`` from the
   iterates, and step 3 repeats.

Why the force: whatever the structure, its response is a function of the one force it is given,
so iterating on ``F`` is a scalar fixed point, on which Aitken's relaxation and IQN-ILS are the
secant method (a linear map converges at the second update). Iterating on the wall motion
``(q, v)`` instead gives a two-component vector whose response lies on a line: one relaxation
factor cannot serve both directions, and Aitken stalled (measured: 50 iterations without
converging at rho c A H / m = 1).

A step costs ``k + 1`` fluid advances and ``k`` structure advances (``/strategy/iterations`` is
``k``). The one saved state of each FMU is freed at the end of the step (fmi2FreeFMUstate),
whatever happens: a long run holds at most one state per FMU. At convergence the fluid has seen
the structure's own motion, so the interface energy vanishes with the residuals.

``on_max_iterations``: ``"error"`` stops the run with the step, the time and the residuals;
``"accept"`` keeps the last iterate, flags the step (``/strategy/converged = 0``) and counts it in
the run summary. Every evaluation's residuals are logged (``/strategy/history/``), and
:meth:`Implicit.report` gives the mean and largest iterations per step and the flagged steps.
"""

from __future__ import annotations

import math
from typing import Any

from ..acceleration import ConvergenceCriterion, InterfaceLayout, Quantity, Tolerance, create
from ..coupled import CoupledSystem
from ..errors import CosimError
from .base import PREDICTOR, InterfaceDefect, Requirements, Strategy
from .implicit_options import DEFAULT_ACCELERATION, OPTIONS, QUANTITIES, resolved_tolerances
from .predictors import PREDICTORS

#: nominal magnitude of the iterated force, used by the ``constant`` scaling and by the
#: adaptive scalings until they have measured a non-zero value
NOMINAL_FORCE = 1.0  # N
#: flagged-step times kept for the run summary
FLAGGED_TIMES_KEPT = 20


class Implicit(Strategy):
    """Sub-iterations per step with save/restore rollback and an interface accelerator."""

    name = "implicit"
    summary = (
        "implicit Gauss-Seidel sub-iterations with FMU state rollback; acceleration none, constant, "
        "aitken or iqn-ils; per-quantity tolerances on displacement, velocity and force"
    )
    options = {"predictor": PREDICTOR, **OPTIONS}
    #: columns of ``/strategy/history``: one row per evaluation of fluid and structure
    history_names = (
        "time",
        "step",
        "iteration",
        "residual_displacement",
        "residual_velocity",
        "residual_force",
        "relaxation",
    )

    def requirements(self, side: str) -> Requirements:
        return Requirements(state_saving=True)

    def start(self, system: CoupledSystem) -> None:
        self._predict = PREDICTORS[self.predictor]
        options = dict(self.acceleration or {})
        method = options.pop("name", DEFAULT_ACCELERATION)
        iterated = InterfaceLayout((Quantity("force", 1, NOMINAL_FORCE),))
        self._accelerator = create(method, iterated, **options)
        self.tolerance_table = resolved_tolerances(self.rtol, self.tolerances or {})
        checked = InterfaceLayout(tuple(Quantity(q) for q in QUANTITIES))
        self._criterion = ConvergenceCriterion(checked, {q: Tolerance(**t) for q, t in self.tolerance_table.items()})
        self.iteration_log = []
        self._iterations = []
        self._flagged = 0
        self._flagged_times = []

    def step(self, system: CoupledSystem, n: int) -> dict[str, Any] | None:
        t0, h, H = system.time(n), system.step(n), system.H
        accelerator, check = self._accelerator, self._criterion.check
        log = self.iteration_log
        t1 = system.time(n + 1)
        q_before, v_before = self._predict(system, H)
        token = system.save()
        try:
            force = system.force(system.advance_fluid(t0, h, q_before, v_before))
            accelerator.begin_step()
            for k in range(1, self.max_iterations + 1):
                system.restore(token)
                q = system.advance_structure(t0, h, force)
                v = system.v_end
                force_tilde = system.force(system.advance_fluid(t0, h, q, v))
                outcome = check((q_before, v_before, force), (q, v, force_tilde))
                norms, converged = outcome.residual_norms, outcome.converged
                relaxation = accelerator.diagnostics().get("relaxation", math.nan) if k > 1 else math.nan
                log.append(
                    (t1, float(n + 1), float(k), norms["displacement"], norms["velocity"], norms["force"], relaxation)
                )
                if converged or k == self.max_iterations:
                    break
                q_before, v_before = q, v
                force = float(accelerator.update((force,), (force_tilde,))[0])
            accelerator.end_step(converged, (force,), (force_tilde,))
        finally:
            system.free(token)
        self._iterations.append(k)
        self._last_correction = v - v_before
        if not converged:
            self._max_iterations_reached(n, t1, norms)
        return {
            "iterations": float(k),
            "converged": float(converged),
            "residual_displacement": norms["displacement"],
            "residual_velocity": norms["velocity"],
            "residual_force": norms["force"],
        }

    def interface_defect(self, system: CoupledSystem) -> InterfaceDefect | None:
        """The last correction: the structure's velocity change over the last evaluation (the
        distance left to the fixed point, to first order) and the force residual, given force
        minus the force the fluid made with the wall following the structure."""
        return InterfaceDefect(self._last_correction, system.F_end - system.force(system.p_end))

    def _max_iterations_reached(self, n, t1, norms):
        limits = self.tolerance_table
        detail = ", ".join(
            f"{q} {norms[q]:.3e} {unit} (allowed {limits[q]['atol']:.1e} + {limits[q]['rtol']:.1e} x |{q}|)"
            for q, (unit, _) in QUANTITIES.items()
        )
        if self.on_max_iterations == "error":
            raise CosimError(
                f"implicit coupling did not converge in {self.max_iterations} iterations in step "
                f"{n + 1} (to t = {t1:.9g} s): residuals {detail}; raise coupling.max_iterations, "
                "choose another coupling.acceleration (iqn-ils converges where relaxation stalls), "
                "loosen coupling.tolerances, or set coupling.on_max_iterations: accept"
            )
        self._flagged += 1
        if len(self._flagged_times) < FLAGGED_TIMES_KEPT:
            self._flagged_times.append(t1)

    def report(self) -> dict:
        """Iterations per step and flagged steps, for the run summary."""
        its = self._iterations
        return {
            "acceleration": dict(self._accelerator.settings(), name=self._accelerator.name),
            "tolerances": self.tolerance_table,
            "iterations_mean": sum(its) / len(its) if its else 0.0,
            "iterations_max": max(its) if its else 0,
            "evaluations": sum(its),
            "flagged_steps": self._flagged,
            "flagged_times": list(self._flagged_times),
        }
