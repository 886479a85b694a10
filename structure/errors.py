"""Exceptions raised by the structural solver.

Both derive from standard exceptions (``ValueError``, ``ArithmeticError``) so callers that do not
know this package can still catch them, and both carry the offending numbers as attributes so an
adapter (an FMU, a master) can log or translate them without parsing the message.
"""


class StructureInputError(ValueError):
    """A parameter, matrix or state is not allowed.

    The message names the parameter, the value received and what is allowed.
    """

    def __init__(self, parameter: str, value: object, allowed: str) -> None:
        self.parameter = parameter
        self.value = value
        self.allowed = allowed
        super().__init__(f"{parameter} = {value!s}: {allowed}")


class NewtonConvergenceError(ArithmeticError):
    """Newton's method did not reduce the HHT-α residual below the tolerance.

    Attributes
    ----------
    t, dt : float
        Start time and size of the step that failed.
    residual : float
        Relative residual reached (residual norm over the force scale of the step).
    tolerance : float
        Relative tolerance that was asked for.
    iterations : int
        Newton updates performed before giving up.
    reason : str
        Why the iteration stopped (iteration limit, non-finite residual, singular tangent).
    """

    def __init__(self, t: float, dt: float, residual: float, tolerance: float, iterations: int, reason: str) -> None:
        self.t, self.dt = t, dt
        self.residual, self.tolerance = residual, tolerance
        self.iterations, self.reason = iterations, reason
        super().__init__(
            f"HHT-α Newton iteration failed in the step from t = {t:.12g} s with dt = {dt:.6g} s: "
            f"{reason}; relative residual {residual:.3e} after {iterations} iteration(s), "
            f"tolerance {tolerance:.3e}. Reduce the step (max_step), raise newton_max_iter, or "
            f"check the model's tangent."
        )
