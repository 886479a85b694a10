"""The exact solution of a two-region tube, valid until its first wave reaches a tube end.

``fluid.riemann`` (Toro ch. 4) solves the Riemann problem of the two initial gas states; the
solution holds in the tube until the first wave reaches an end (a wall, or the piston, changes
the problem there). Plots draw it and studies measure errors against it, as a reference only:
the run itself never calls the fluid package.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, Sequence

from fluid import riemann


class Region(Protocol):
    """A gas region as the reference reads it (:class:`cosim.scenario.Region`)."""

    @property
    def rho(self) -> float: ...
    @property
    def u(self) -> float: ...
    @property
    def p(self) -> float: ...
    @property
    def x_end(self) -> float: ...


@dataclass(frozen=True)
class RiemannReference:
    """The exact solution, the membrane's position ``x0`` and the first arrival at an end."""

    solution: riemann.RiemannSolution  #: ``sample(x, t, x0=...)``, ``arrival_time(x, x0)``
    x0: float
    t_valid: float  #: the first wave reaches a tube end at this time
    x_first: float  #: that tube end


def riemann_reference(
    regions: Sequence[Region], gamma: float, x_left: float, x_right: float
) -> RiemannReference | None:
    """The exact reference of a tube with exactly two ``regions`` (objects with ``rho, u, p, x_end``),
    else None."""
    if len(regions) != 2:
        return None
    left, right = (riemann.GasState(r.rho, r.u, r.p) for r in regions)
    solution = riemann.solve_riemann(left, right, gamma)
    x0 = regions[0].x_end
    arrivals = {x_left: solution.arrival_time(x_left, x0), x_right: solution.arrival_time(x_right, x0)}
    x_first, t_valid = min(arrivals.items(), key=lambda item: item[1])
    return RiemannReference(solution, x0, t_valid, x_first)
