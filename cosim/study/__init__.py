"""Accuracy-cost studies: a base scenario, axes to vary, a reference; tables, Pareto fronts, orders.

``cosim study STUDY.yaml`` (:mod:`cosim.cli`) is :func:`load_study` then :func:`run_study`. The
study file schema is :data:`cosim.study.schema.STUDY` (``cosim study --schema`` prints it).
"""

from .analysis import OrderFit, local_orders, observed_order, pareto_front
from .expand import RunSpec, Study, load_study
from .reference import ExactReference, TabulatedReference, estimate_order, exact_reference_for, extrapolate
from .report import StudyReport
from .runner import run_study

__all__ = [
    "ExactReference",
    "OrderFit",
    "RunSpec",
    "Study",
    "StudyReport",
    "TabulatedReference",
    "estimate_order",
    "exact_reference_for",
    "extrapolate",
    "load_study",
    "local_orders",
    "observed_order",
    "pareto_front",
    "run_study",
]
