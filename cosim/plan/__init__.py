"""What a run will do, before it does it: the FMUs, checked against the scenario; the plan report
(``cosim plan``) and the cost estimate.

:func:`build_plan` (:mod:`.build`) loads the FMUs' descriptions the scenario needs and checks the
scenario against them, raising before anything is instantiated; :func:`plan_text` /
:func:`plan_data` (:mod:`.report`) describe the plan; :func:`estimate_run` (:mod:`.estimate`)
probes the scene's fluid in-process for the cost of the run.
"""

from .build import (
    FLUID_FMU,
    STRUCTURE_FMU,
    RunPlan,
    SidePlan,
    UnbuiltFMU,
    build_plan,
    builtin_fmu,
    initial_wall_problem,
    project_fmu,
)
from .estimate import Estimate, EstimateUnavailable, estimate_run
from .report import plan_data, plan_text
from .resources import results_size

__all__ = [
    "FLUID_FMU",
    "STRUCTURE_FMU",
    "Estimate",
    "EstimateUnavailable",
    "RunPlan",
    "SidePlan",
    "UnbuiltFMU",
    "build_plan",
    "builtin_fmu",
    "estimate_run",
    "initial_wall_problem",
    "plan_data",
    "plan_text",
    "project_fmu",
    "results_size",
]
