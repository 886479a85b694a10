"""A project FMU the plan describes before it is built: what ``cosim plan`` checks a scenario against."""

from __future__ import annotations

from pathlib import Path

from fmus.model_description import LOG_CATEGORIES
from fmus.specs import SPECS

from ..fmi import CAPABILITIES, FMU


class UnbuiltFMU:
    """A project FMU that is not built yet, described by its interface table (``fmus.specs``)."""

    def __init__(self, name: str, path: Path) -> None:
        spec = SPECS[name]
        self.path, self.name, self.capabilities = Path(path), spec.name, dict(spec.capabilities)
        self.fmi_version = spec.fmi_version
        self.variables = {v.name: v for v in spec.variables}
        self.log_categories = list(LOG_CATEGORIES)
        self.default_tolerance: float | None = None

    def names(self, causality: str | None = None) -> list[str]:
        return [n for n, v in self.variables.items() if causality is None or v.causality == causality]

    def flag_name(self, name: str) -> str:
        return CAPABILITIES.get(name, {}).get(self.fmi_version) or name

    def interpolation_support(self, input_name: str) -> str | None:
        """As :meth:`cosim.fmi.FMU.interpolation_support`, from the spec's flags."""
        if self.capabilities.get("canInterpolateInputs"):
            return None
        return f'{self.flag_name("canInterpolateInputs")}="false"'

    def close(self) -> None:
        pass


#: the FMU a side of a plan names: read from its file, or described by its interface table
PlanFMU = FMU | UnbuiltFMU
