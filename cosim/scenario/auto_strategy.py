"""``coupling.strategy: auto``: the strategy is chosen for the scene when the run is planned.

The plan (:mod:`cosim.plan.strategy_choice`) computes the scene's added-mass ratio
``rho c A H / m`` and picks the cheapest strategy whose measured stability limit
(:data:`cosim.stability.STABILITY_LIMITS`) the ratio respects with the margin given here. The
scenario only names the choice and its one option.
"""

from __future__ import annotations

from ..spec import Scalar

AUTO = "auto"

#: the options of ``coupling.strategy: auto``
AUTO_OPTIONS = {
    "stability_margin": Scalar(
        float,
        0.5,
        "an explicit strategy is chosen only when the scene's rho c A H / m is "
        "at most this fraction of its measured stability limit (the gas next "
        "to the piston may stiffen during the run: a shock raises rho c)",
        low=0.0,
        high=1.0,
        low_open=True,
    ),
}
