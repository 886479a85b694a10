"""A corpus of structure FMUs that behave like other tools' exports, built from ``oscillator.c``.

Each :class:`CorpusFMU` is the same one-degree-of-freedom oscillator with one exporter's habits:
its names (``x1``, ``mass1.s``), its integrator (one explicit Euler step per doStep, as
OpenModelica's co-simulation export takes), its strictness (doStep exactly at the FMU's time, no
step past the stop time), its flags (and one that lies about them), its logging, its platforms,
its interface type. The model descriptions are written here as an exporter would write them;
the C code is compiled with gcc against the FMI 2.0 headers fmpy ships (:mod:`fmus.native`).

``build_corpus(out_dir) -> {name: path}``; ``python build_corpus.py OUT_DIR`` does the same.
"""

from __future__ import annotations

import sys
import uuid
from dataclasses import dataclass, field
from pathlib import Path
from xml.etree import ElementTree as ET

from fmus.archive import write_reproducible_zip
from fmus.native import compile_shared_library

HERE = Path(__file__).resolve().parent
ROLES = (
    "force",
    "position",
    "velocity",
    "acceleration",
    "mass",
    "stiffness",
    "damping",
    "rest",
    "kinetic",
    "potential",
    "dissipated",
)
#: the outputs an FMU may declare: its motion, and the energies oscillator.c always computes
_MOTION = ("position", "velocity", "acceleration")
_ENERGIES = ("kinetic", "potential", "dissipated")
_NAMESPACE = uuid.UUID("0c6b8d3e-5a2f-4e51-9d7c-3f1a2b4c5d6e")

#: OpenModelica's log categories (its FMUs declare these)
OM_CATEGORIES = (
    "logEvents",
    "logSingularLinearSystems",
    "logNonlinearSystems",
    "logDynamicStateSelection",
    "logStatusWarning",
    "logStatusDiscard",
    "logStatusError",
    "logStatusFatal",
    "logStatusPending",
    "logAll",
    "logFmi2Call",
)
_PROFILE_DEFAULTS = {
    "INTEGRATOR_EULER": 0,
    "SUBSTEPS": 10,
    "STRICT_TIME": 1,
    "STRICT_STOP": 0,
    "CALL_TRACE": 1,
    "CHATTY": 0,
    "STATE_LIE": 0,
    "INTERFACE_ME": 0,
}


@dataclass(frozen=True)
class CorpusFMU:
    """One exporter's oscillator: names by role, C profile, declared flags, platforms."""

    name: str
    behaves: str  #: what it stands for, one line (docs/reference/fmus.md lists it)
    names: dict  #: role -> variable name (a role without a name is not in the interface)
    profile: dict = field(default_factory=dict)  #: oscillator.c switches, over _PROFILE_DEFAULTS
    starts: dict = field(default_factory=lambda: {"mass": 0.5, "stiffness": 1.0e5, "damping": 0.01, "rest": 0.0})
    units: bool = False
    categories: tuple = OM_CATEGORIES
    flags: dict = field(default_factory=dict)
    platforms: tuple = ("linux64",)  #: binaries folders; only linux64 gets the compiled library
    default_experiment: dict | None = None

    @property
    def model_exchange(self) -> bool:
        return bool(self.profile.get("INTERFACE_ME"))

    @property
    def guid(self) -> str:
        return "{" + str(uuid.uuid5(_NAMESPACE, self.name)) + "}"


_CS_FLAGS = {
    "canHandleVariableCommunicationStepSize": "true",
    "canGetAndSetFMUstate": "false",
    "canInterpolateInputs": "false",
    "maxOutputDerivativeOrder": "0",
}

CORPUS = {
    fmu.name: fmu
    for fmu in (
        CorpusFMU(
            "om_oscillator",
            "OpenModelica-like: F, x1, v1, a1, m1, k1, c1, no units; one explicit Euler step per "
            "doStep; doStep exactly at its time and never past stopTime; logs every call under logFmi2Call; "
            "declares canGetAndSetFMUstate false yet answers fmi2GetFMUstate with OK",
            {
                "force": "F",
                "position": "x1",
                "velocity": "v1",
                "acceleration": "a1",
                "mass": "m1",
                "stiffness": "k1",
                "damping": "c1",
            },
            profile={"INTEGRATOR_EULER": 1, "SUBSTEPS": 1, "STRICT_STOP": 1, "STATE_LIE": 1},
            flags=_CS_FLAGS,
            default_experiment={"startTime": "0", "stopTime": "1", "tolerance": "1e-06", "stepSize": "0.002"},
        ),
        CorpusFMU(
            "msl_mass",
            "Modelica Standard Library names with dots: force.f, mass1.s, mass1.v, mass1.a, mass1.m, "
            "spring.c, damper.d, with units; explicit Euler on 10 equal steps per doStep",
            {
                "force": "force.f",
                "position": "mass1.s",
                "velocity": "mass1.v",
                "acceleration": "mass1.a",
                "mass": "mass1.m",
                "stiffness": "spring.c",
                "damping": "damper.d",
            },
            profile={"INTEGRATOR_EULER": 1, "SUBSTEPS": 10},
            units=True,
            flags=_CS_FLAGS,
        ),
        CorpusFMU(
            "flipped_piston",
            "its axis points the other way and its position is absolute: y = y_rest - q, force u "
            "= -F, with y_rest = 0.25 m; RK4 on 10 equal steps per doStep",
            {
                "force": "u",
                "position": "y",
                "velocity": "dy",
                "acceleration": "ddy",
                "mass": "mass",
                "stiffness": "k",
                "damping": "d",
                "rest": "y_rest",
            },
            starts={"mass": 0.5, "stiffness": 1.0e5, "damping": 0.01, "rest": 0.25},
            units=True,
            flags=_CS_FLAGS,
        ),
        CorpusFMU(
            "chatty_oscillator",
            "logs a message of status OK after every doStep whatever its logging settings, "
            "and every call under logFmi2Call; RK4 on 10 equal steps per doStep",
            {
                "force": "F",
                "position": "x",
                "velocity": "v",
                "acceleration": "a",
                "mass": "m",
                "stiffness": "k",
                "damping": "d",
            },
            profile={"CHATTY": 1},
            flags=_CS_FLAGS,
        ),
        CorpusFMU(
            "energy_oscillator",
            "reports its energies as outputs, Ekin, Epot and Ediss (the damper's, integrated "
            "with the motion), as a Dymola export of a model with energy monitors does; F, x, v, a, m, k, d with "
            "units; RK4 on 10 equal steps per doStep",
            {
                "force": "F",
                "position": "x",
                "velocity": "v",
                "acceleration": "a",
                "mass": "m",
                "stiffness": "k",
                "damping": "d",
                "kinetic": "Ekin",
                "potential": "Epot",
                "dissipated": "Ediss",
            },
            units=True,
            flags=_CS_FLAGS,
        ),
        CorpusFMU(
            "win64_only",
            "binaries for win64 and darwin64 only (placeholder files: the master must refuse it "
            "before loading anything)",
            {
                "force": "F",
                "position": "x",
                "velocity": "v",
                "acceleration": "a",
                "mass": "m",
                "stiffness": "k",
                "damping": "d",
            },
            flags=_CS_FLAGS,
            platforms=("win64", "darwin64"),
        ),
        CorpusFMU(
            "me_oscillator",
            "Model Exchange only: the state derivatives, no doStep and no solver of its own",
            {
                "force": "F",
                "position": "x",
                "velocity": "v",
                "acceleration": "a",
                "mass": "m",
                "stiffness": "k",
                "damping": "d",
            },
            profile={"INTERFACE_ME": 1},
            flags={},
        ),
    )
}

_UNITS = {
    "force": "N",
    "position": "m",
    "velocity": "m/s",
    "acceleration": "m/s2",
    "mass": "kg",
    "stiffness": "N/m",
    "damping": "N.s/m",
    "rest": "m",
    **{role: "J" for role in _ENERGIES},
}
_BASE_UNITS = {
    "N": {"kg": "1", "m": "1", "s": "-2"},
    "m": {"m": "1"},
    "m/s": {"m": "1", "s": "-1"},
    "m/s2": {"m": "1", "s": "-2"},
    "kg": {"kg": "1"},
    "N/m": {"kg": "1", "s": "-2"},
    "N.s/m": {"kg": "1", "s": "-1"},
    "J": {"kg": "1", "m": "2", "s": "-2"},
}


def profile_header(fmu: CorpusFMU) -> bytes:
    """``profile.h``: the GUID, the names and start values by role, the behaviour switches."""
    profile = {**_PROFILE_DEFAULTS, **fmu.profile}
    names = ", ".join(f'"{fmu.names.get(role, role)}"' for role in ROLES)
    starts = ", ".join(repr(float(fmu.starts.get(role, 0.0))) for role in ROLES)
    lines = [
        f'#define MODEL_GUID "{fmu.guid}"',
        *(f"#define {k} {v}" for k, v in profile.items()),
        f"static const char *NAMES[] = {{{names}}};",
        f"static const double STARTS[] = {{{starts}}};",
        "",
    ]
    return "\n".join(lines).encode()


def model_description(fmu: CorpusFMU) -> bytes:
    root = ET.Element(
        "fmiModelDescription",
        {
            "fmiVersion": "2.0",
            "modelName": fmu.name,
            "guid": fmu.guid,
            "description": fmu.behaves,
            "generationTool": "fsi-fmi tests/fmu_corpus",
            "variableNamingConvention": "structured",
            "numberOfEventIndicators": "0",
        },
    )
    ET.SubElement(
        root, "ModelExchange" if fmu.model_exchange else "CoSimulation", {"modelIdentifier": fmu.name, **fmu.flags}
    )
    roles = [role for role in ROLES if role in fmu.names]
    if fmu.units:
        units = ET.SubElement(root, "UnitDefinitions")
        for unit in sorted({_UNITS[r] for r in roles}):
            ET.SubElement(ET.SubElement(units, "Unit", {"name": unit}), "BaseUnit", _BASE_UNITS[unit])
    categories = ET.SubElement(root, "LogCategories")
    for name in fmu.categories:
        ET.SubElement(categories, "Category", {"name": name})
    if fmu.default_experiment:
        ET.SubElement(root, "DefaultExperiment", fmu.default_experiment)
    variables = ET.SubElement(root, "ModelVariables")
    index = {}
    for role in roles:
        vr = ROLES.index(role)
        if role == "force":
            attrs, real = {"causality": "input", "variability": "continuous"}, {"start": "0.0"}
        elif role in _MOTION + _ENERGIES:
            attrs, real = {"causality": "output", "variability": "continuous"}, {}
            if fmu.model_exchange and role != "acceleration":
                attrs["initial"] = "exact"
                real = {"start": repr(float(fmu.starts.get("rest", 0.0))) if role == "position" else "0.0"}
        else:
            attrs, real = {"causality": "parameter", "variability": "fixed"}, {"start": repr(float(fmu.starts[role]))}
        if fmu.model_exchange and role in ("velocity", "acceleration"):
            real["derivative"] = str(index[ROLES[vr - 1]])  # v = der(x), a = der(v)
        if fmu.units:
            real["unit"] = _UNITS[role]
        sv = ET.SubElement(variables, "ScalarVariable", {"name": fmu.names[role], "valueReference": str(vr), **attrs})
        ET.SubElement(sv, "Real", real)
        index[role] = len(index) + 1
    structure = ET.SubElement(root, "ModelStructure")
    outputs = ET.SubElement(structure, "Outputs")
    outputs_declared = [role for role in _MOTION + _ENERGIES if role in index]
    for role in outputs_declared:
        deps = (
            ""
            if role in _ENERGIES or not fmu.model_exchange
            else {
                "position": "",
                "velocity": "",
                "acceleration": " ".join(
                    str(index[r])
                    for r in ("force", "position", "velocity")
                    + tuple(p for p in ("mass", "stiffness", "damping", "rest") if p in index)
                ),
            }[role]
        )
        ET.SubElement(outputs, "Unknown", {"index": str(index[role]), "dependencies": deps})
    if fmu.model_exchange:
        derivatives = ET.SubElement(structure, "Derivatives")
        for role in ("velocity", "acceleration"):
            ET.SubElement(derivatives, "Unknown", {"index": str(index[role])})
    initial = ET.SubElement(structure, "InitialUnknowns")
    parameters = [p for p in ("mass", "stiffness", "damping", "rest") if p in index]
    depends = {
        "position": [p for p in ("rest",) if p in index],
        "velocity": [],
        "acceleration": ["force", "position", "velocity"] + parameters
        if fmu.model_exchange
        else ["force"] + parameters,
        "kinetic": ["mass"],
        "potential": [p for p in ("stiffness", "rest") if p in index],
        "dissipated": [],
    }
    for role in ("acceleration",) if fmu.model_exchange else outputs_declared:
        ET.SubElement(
            initial,
            "Unknown",
            {"index": str(index[role]), "dependencies": " ".join(str(index[r]) for r in depends[role])},
        )
    ET.indent(root, space="  ")
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8") + b"\n"


def build_fmu(fmu: CorpusFMU, out_dir: Path) -> Path:
    sources = {"oscillator.c": (HERE / "oscillator.c").read_bytes(), "profile.h": profile_header(fmu)}
    entries = {"modelDescription.xml": model_description(fmu)}
    for platform in fmu.platforms:
        if platform == "linux64":
            entries[f"binaries/linux64/{fmu.name}.so"] = compile_shared_library(sources, "oscillator.c")
        else:  # never loaded: the master refuses an FMU without a binary for its platform first
            suffix = {"win64": ".dll", "darwin64": ".dylib"}[platform]
            entries[f"binaries/{platform}/{fmu.name}{suffix}"] = f"placeholder for a {platform} binary\n".encode()
    return write_reproducible_zip(Path(out_dir) / f"{fmu.name}.fmu", entries)


def build_corpus(out_dir) -> dict[str, Path]:
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    return {name: build_fmu(fmu, out_dir) for name, fmu in CORPUS.items()}


if __name__ == "__main__":
    for name, path in build_corpus(sys.argv[1] if len(sys.argv) > 1 else "corpus").items():
        print(f"{name}: {path}")
