"""``c_structure`` and ``c_structure3``: a spring–mass–damper in C against the FMI 2.0 and 3.0 headers."""

from __future__ import annotations

import dataclasses

from ..interface import FmuSpec, Variable

C_STRUCTURE = FmuSpec(
    name="c_structure",
    description=(
        "Spring-mass-damper m s'' + d s' + k s + k3 s^3 = F written in C against the FMI 2.0 "
        "headers; classical RK4 on equal internal sub-steps no longer than h_max; the input F is "
        "held over a communication step, or ramped with the derivative set by "
        "fmi2SetRealInputDerivatives"
    ),
    variables=(
        Variable("F", "input", "continuous", start=0.0, description="force"),
        Variable("s", "output", "continuous", unit="m", description="position", initial_dependencies=("s0",)),
        Variable("v", "output", "continuous", unit="m/s", description="velocity", initial_dependencies=("v0",)),
        Variable(
            "a",
            "output",
            "continuous",
            description="acceleration",
            initial_dependencies=("F", "m", "d", "k", "k3", "s0", "v0"),
        ),
        Variable(
            "m", "parameter", "fixed", start=0.5, unit="kg", minimum=0.0, exclusive_minimum=True, description="mass"
        ),
        Variable("d", "parameter", "fixed", start=0.01, description="damping coefficient", minimum=0.0),
        Variable("k", "parameter", "fixed", start=1.0e5, description="spring stiffness", minimum=0.0),
        Variable("k3", "parameter", "fixed", start=0.0, description="cubic spring stiffness"),
        Variable("s0", "parameter", "fixed", start=0.0, unit="m", description="initial position"),
        Variable("v0", "parameter", "fixed", start=0.0, unit="m/s", description="initial velocity"),
        Variable(
            "h_max",
            "parameter",
            "fixed",
            start=1.0e-5,
            unit="s",
            minimum=0.0,
            exclusive_minimum=True,
            description="largest internal RK4 step",
        ),
    ),
    capabilities={
        "needsExecutionTool": False,
        "canHandleVariableCommunicationStepSize": True,
        "canInterpolateInputs": True,
        "maxOutputDerivativeOrder": 1,
        "canRunAsynchronuously": False,
        "canBeInstantiatedOnlyOncePerProcess": False,
        "canNotUseMemoryManagementFunctions": True,
        "canGetAndSetFMUstate": False,
        "canSerializeFMUstate": False,
        "providesDirectionalDerivative": False,
    },
)

#: the same model built against the FMI 3.0 headers: its description says providesIntermediateUpdate
#: and intermediateUpdate on F where the FMI 2.0 one says canInterpolateInputs (fmus.model_description3)
C_STRUCTURE3 = dataclasses.replace(
    C_STRUCTURE,
    name="c_structure3",
    fmi_version="3.0",
    description=(
        "Spring-mass-damper m s'' + d s' + k s + k3 s^3 = F written in C against the FMI 3.0 "
        "headers; classical RK4 on equal internal sub-steps no longer than h_max; the input F is "
        "held over a communication step, or set by the importer at each intermediate update"
    ),
)
