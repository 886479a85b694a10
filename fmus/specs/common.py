"""What the project FMUs' tables share: the HHT-α bound and the pythonfmu FMUs' capability flags."""

from __future__ import annotations

ALPHA_MIN = -1.0 / 3.0

#: Flags shared by the pythonfmu FMUs. ``needsExecutionTool``: they run inside a Python that has
#: this project installed.  ``canInterpolateInputs`` is false because pythonfmu 0.7 answers
#: fmi2SetRealInputDerivatives with fmi2Error ("FMI function not supported").
PYTHON_FMU_CAPABILITIES = {
    "needsExecutionTool": True,
    "canHandleVariableCommunicationStepSize": True,
    "canInterpolateInputs": False,
    "maxOutputDerivativeOrder": 0,
    "canRunAsynchronuously": False,
    "canBeInstantiatedOnlyOncePerProcess": False,
    "canNotUseMemoryManagementFunctions": True,
    "canGetAndSetFMUstate": True,
    "canSerializeFMUstate": False,
    "providesDirectionalDerivative": False,
}
