"""Reading an SSP 1.0 package into a :class:`~.model.SystemStructure`, refusing what it cannot be.

A package is an ``.ssp`` archive, a ``SystemStructure.ssd`` file, or a folder holding one (the
resources are resolved against the archive's root or the description's folder). Reading checks,
before anything is built, and lists every problem at once naming the file, the line and the
element: the description exists and every document validates against the SSP 1.0 schemas; the
system is one level of FMU components (no sub-systems, signal dictionaries or parameter mappings);
every connection joins an output connector to an input connector of components that exist, with a
linear transformation at most; the FMUs and parameter files are where the description says
(:mod:`.check` then checks the connectors and parameters against each FMU's own description).

FMUs inside an ``.ssp`` archive are extracted once into a folder named by their SHA-256 under the
project's build folder (:func:`fmus.build.default_build_dir`), so a package read twice names the
same files and a run's scenario records where its FMUs are.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
import zipfile
from pathlib import Path, PurePosixPath
from typing import Mapping

from lxml import etree

from fmus.build import default_build_dir

from ..errors import ScenarioError
from .annotation import SCENE_TYPE, STEP_TYPE, AnnotationError, SceneAnnotation, coupling_step, osp_base_step
from .model import TYPES, Component, Connection, Connector, Experiment, Origin, Parameter, SystemStructure
from .schemas import NSMAP, SSD_FILE, schema_problems

PACKAGE_SUFFIXES = (".ssp", ".ssd")
_FMU_TYPE = "application/x-fmu-sharedlibrary"


def is_package_path(path: str | os.PathLike[str]) -> bool:
    """A path naming an SSP package: ``*.ssp``, ``*.ssd``, or a folder holding ``SystemStructure.ssd``."""
    path = Path(path)
    return path.suffix.lower() in PACKAGE_SUFFIXES or (path.is_dir() and (path / SSD_FILE).is_file())


class _Archive:
    """The files of a package: an ``.ssp`` zip, or the folder of an ``.ssd`` file."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.label = str(path)
        self.zip: zipfile.ZipFile | None
        self.root: Path | None  # the folder of the files (None: they are in the zip)
        if path.is_dir():
            self.zip, self.root, self.ssd = None, path, SSD_FILE
        elif path.suffix.lower() == ".ssd":
            self.zip, self.root, self.ssd = None, path.parent, path.name
        else:
            try:
                self.zip = zipfile.ZipFile(path)
            except (zipfile.BadZipFile, OSError) as exc:
                raise ScenarioError(
                    [f"{path}: not an SSP package ({exc}); allowed: a zip archive with {SSD_FILE} at its root"],
                    str(path),
                ) from None
            self.root, self.ssd = None, SSD_FILE

    def names(self) -> list[str]:
        if self.zip is not None:
            return self.zip.namelist()
        root = self._folder()
        return [str(p.relative_to(root)) for p in root.rglob("*") if p.is_file()]

    def exists(self, member: str) -> bool:
        if self.zip is not None:
            return member in self.zip.namelist()
        return (self._folder() / member).is_file()

    def read(self, member: str) -> bytes:
        return self.zip.read(member) if self.zip is not None else (self._folder() / member).read_bytes()

    def file(self, member: str) -> Path:
        """The member as a file on disk (extracted once, by content, from an archive)."""
        if self.zip is None:
            return (self._folder() / member).resolve()
        data = self.zip.read(member)
        folder = default_build_dir() / "ssp_resources" / hashlib.sha256(data).hexdigest()[:24]
        target = folder / PurePosixPath(member).name
        if not target.is_file():
            folder.mkdir(parents=True, exist_ok=True)
            handle, temporary = tempfile.mkstemp(dir=folder)
            with os.fdopen(handle, "wb") as out:
                out.write(data)
            os.replace(temporary, target)  # another process extracting the same file writes the same bytes
        return target

    def _folder(self) -> Path:
        assert self.root is not None, "a package read from a zip has no folder"
        return self.root

    def close(self) -> None:
        if self.zip is not None:
            self.zip.close()


def _member(source: str) -> str | None:
    """A ``source`` URI as a path inside the package (None when it points outside or is a URL)."""
    if "://" in source or source.startswith("/"):
        return None
    parts = PurePosixPath(source.removeprefix("./")).parts
    return None if ".." in parts else str(PurePosixPath(*parts))


def read_package(path: str | os.PathLike[str]) -> SystemStructure:
    """Read the package at ``path``; raise :class:`~cosim.errors.ScenarioError` with every problem."""
    path = Path(path).expanduser()
    if not path.exists():
        raise ScenarioError([f"no such SSP package: {path}"], str(path))
    archive = _Archive(path)
    try:
        return _Reader(archive).read()
    finally:
        archive.close()


class _Reader:
    def __init__(self, archive: _Archive) -> None:
        self.archive = archive
        self.problems: list[str] = []

    def origin(self, member: str, element: etree._Element, what: str) -> Origin:
        return Origin(self.archive.label, member, element.sourceline, what)

    def problem(self, origin: Origin, text: str) -> None:
        self.problems.append(f"{origin}: {text}")

    def parse(self, member: str, kind: str) -> etree._Element | None:
        """The root of ``member`` when it exists, parses and validates; else None (problems noted)."""
        where = f"{self.archive.label}: {member}"
        if not self.archive.exists(member):
            present = ", ".join(sorted(self.archive.names())[:12]) or "nothing"
            self.problems.append(f"{where}: not found in the package (it holds: {present})")
            return None
        try:
            root = etree.fromstring(self.archive.read(member))
        except etree.XMLSyntaxError as exc:
            self.problems.append(f"{where}: not well-formed XML: {exc}")
            return None
        found = schema_problems(root, kind, where)
        self.problems += found
        return None if found else root

    def read(self) -> SystemStructure:
        archive = self.archive
        root = self.parse(archive.ssd, "ssd")
        if root is None:
            if not archive.exists(archive.ssd) and archive.zip is not None:
                self.problems[-1] += f"; allowed: an SSP package with {SSD_FILE} at its root"
            raise ScenarioError(self.problems, archive.label)
        system = root.find("ssd:System", NSMAP)
        elements = system.find("ssd:Elements", NSMAP)
        components = tuple(
            c for c in (self.component(e) for e in (elements if elements is not None else [])) if c is not None
        )
        names = {c.name: c for c in components}
        connections = tuple(
            c
            for c in (self.connection(e, names) for e in system.iterfind("ssd:Connections/ssd:Connection", NSMAP))
            if c is not None
        )
        for element in system.iterfind("ssd:SignalDictionaries", NSMAP):
            self.problem(
                self.origin(archive.ssd, element, "<SignalDictionaries>"),
                "signal dictionaries are not supported; allowed: connections between component connectors",
            )
        result = SystemStructure(
            name=root.get("name"),
            components=components,
            connections=connections,
            experiment=self.experiment(root),
            units=self.units(root),
            scene=self.scene(root),
            description=system.get("description") or "",
            source=archive.label,
        )
        if self.problems:
            raise ScenarioError(self.problems, archive.label)
        return result

    # -- elements ---------------------------------------------------------------------------------

    def component(self, element: etree._Element) -> Component | None:
        ssd = self.archive.ssd
        local = etree.QName(element).localname
        name = element.get("name")
        origin = self.origin(ssd, element, f"<{local} name={name!r}>")
        if local != "Component":
            what = "sub-systems" if local == "System" else "signal dictionary references"
            self.problem(origin, f"{what} are not supported; allowed: one system of FMU components")
            return None
        kind = element.get("type", _FMU_TYPE)
        source = element.get("source")
        if kind != _FMU_TYPE:
            self.problem(origin, f"type = {kind!r} is not supported; allowed: {_FMU_TYPE!r} (an FMU)")
            return None
        member = _member(source)
        path = None
        if member is None:
            self.problem(origin, f"source = {source!r}: allowed is a file inside the package (e.g. resources/x.fmu)")
        elif not self.archive.exists(member):
            fmus = [n for n in self.archive.names() if n.lower().endswith(".fmu")]
            self.problem(origin, f"source = {source!r} is not in the package; its FMUs: {', '.join(fmus) or 'none'}")
        else:
            path = self.archive.file(member)
        connectors = tuple(self.connector(c, name) for c in element.iterfind("ssd:Connectors/ssd:Connector", NSMAP))
        parameters: list[Parameter] = []
        for binding in element.iterfind("ssd:ParameterBindings/ssd:ParameterBinding", NSMAP):
            parameters += self.binding(binding, name)
        return Component(name, source, connectors, tuple(parameters), path, origin)

    def connector(self, element: etree._Element, component: str) -> Connector:
        name = element.get("name")
        origin = self.origin(self.archive.ssd, element, f"<Connector name={name!r}> of component {component!r}")
        kind, unit = element.get("kind"), None
        typed = next(
            (child for child in element if etree.QName(child).localname in TYPES + ("Enumeration", "Binary")), None
        )
        type_name = etree.QName(typed).localname if typed is not None else None
        if type_name is not None and type_name not in TYPES:
            self.problem(origin, f"type {type_name} is not supported; allowed: {', '.join(TYPES)}")
        if typed is not None:
            unit = typed.get("unit")
        if kind not in ("input", "output", "parameter", "calculatedParameter"):
            self.problem(
                origin, f"kind = {kind!r} is not supported; allowed: input, output, parameter, calculatedParameter"
            )
        return Connector(name, kind, type_name, unit, origin)

    def binding(self, element: etree._Element, component: str) -> list[Parameter]:
        ssd = self.archive.ssd
        origin = self.origin(ssd, element, f"<ParameterBinding> of component {component!r}")
        if element.get("prefix"):
            self.problem(
                origin,
                f"prefix = {element.get('prefix')!r} is not supported; allowed: parameter names as "
                "the FMU's variables (no prefix)",
            )
        if element.find("ssd:ParameterMapping", NSMAP) is not None:
            self.problem(
                origin, "parameter mappings are not supported; allowed: parameter sets naming the FMU's variables"
            )
        source = element.get("source")
        if source is not None:
            member = _member(source)
            if member is None:
                self.problem(origin, f"source = {source!r}: allowed is a file inside the package")
                return []
            root = self.parse(member, "ssv")
            return [] if root is None else self.parameters(root, member, component)
        inline = element.find("ssd:ParameterValues/ssv:ParameterSet", NSMAP)
        return [] if inline is None else self.parameters(inline, ssd, component)

    def parameters(self, parameter_set: etree._Element, member: str, component: str) -> list[Parameter]:
        out: list[Parameter] = []
        for element in parameter_set.iterfind("ssv:Parameters/ssv:Parameter", NSMAP):
            name = element.get("name")
            origin = self.origin(member, element, f"<Parameter name={name!r}> of component {component!r}")
            typed = element[0]
            kind = etree.QName(typed).localname
            if kind not in TYPES:
                self.problem(origin, f"type {kind} is not supported; allowed: {', '.join(TYPES)}")
                continue
            out.append(Parameter(name, kind, _value(kind, typed.get("value")), typed.get("unit"), origin))
        return out

    def connection(self, element: etree._Element, components: Mapping[str, Component]) -> Connection | None:
        ssd = self.archive.ssd
        ends = [(element.get(f"{end}Element"), element.get(f"{end}Connector")) for end in ("start", "end")]
        text = " -> ".join(f"{e}.{c}" if e else c for e, c in ends)
        origin = self.origin(ssd, element, f"<Connection {text}>")
        for (comp, conn), end in zip(ends, ("start", "end")):
            if comp is None:
                self.problem(
                    origin,
                    f"{end}Element is missing: connections to the system's own connectors are "
                    "not supported; allowed: connections between component connectors",
                )
                return None
            if comp not in components:
                self.problem(
                    origin, f"{end}Element = {comp!r}: no such component; allowed: {', '.join(components) or 'none'}"
                )
                return None
            connector = components[comp].connector(conn)
            if connector is None:
                names = [c.name for c in components[comp].connectors]
                self.problem(
                    origin,
                    f"{end}Connector = {conn!r}: component {comp!r} has no such connector; allowed: "
                    f"{', '.join(names) or 'none'}",
                )
                return None
            wanted = ("output", "calculatedParameter") if end == "start" else ("input", "parameter")
            if connector.kind not in wanted:
                self.problem(
                    origin,
                    f"the {end} connector {comp}.{conn} has kind {connector.kind!r}; allowed: the "
                    "start an output, the end an input (the data flows from start to end)",
                )
                return None
        factor, offset = 1.0, 0.0
        transformation = element.find("ssc:LinearTransformation", NSMAP)
        other = [
            etree.QName(c).localname
            for c in element
            if etree.QName(c).localname.endswith("Transformation")
            and etree.QName(c).localname != "LinearTransformation"
        ]
        if other:
            self.problem(origin, f"{other[0]} is not supported; allowed: a LinearTransformation or none")
        if transformation is not None:
            factor = float(transformation.get("factor", 1.0))
            offset = float(transformation.get("offset", 0.0))
        suppress = element.get("suppressUnitConversion") in ("true", "1")
        return Connection(ends[0][0], ends[0][1], ends[1][0], ends[1][1], factor, offset, suppress, origin)

    def units(self, root: etree._Element) -> dict[str, dict[str, float]]:
        units: dict[str, dict[str, float]] = {}
        for unit in root.iterfind("ssd:Units/ssc:Unit", NSMAP):
            base = unit.find("ssc:BaseUnit", NSMAP)
            attrs = dict(base.attrib) if base is not None else {}
            units[unit.get("name")] = {key: float(value) for key, value in attrs.items()}
        return units

    def experiment(self, root: etree._Element) -> Experiment:
        element = root.find("ssd:DefaultExperiment", NSMAP)
        if element is None:
            return Experiment()
        origin = self.origin(self.archive.ssd, element, "<DefaultExperiment>")
        step = osp_step = None
        for annotation in element.iterfind("ssd:Annotations/ssc:Annotation", NSMAP):
            content = annotation[0] if len(annotation) else None
            if annotation.get("type") == STEP_TYPE and content is not None:
                try:
                    step = coupling_step(content, str(origin))
                except AnnotationError as exc:
                    self.problems.append(str(exc))
            elif content is not None:
                osp_step = osp_step or osp_base_step(content)
        start, stop = element.get("startTime"), element.get("stopTime")
        return Experiment(
            float(start) if start is not None else None,
            float(stop) if stop is not None else None,
            step if step is not None else osp_step,
            origin,
        )

    def scene(self, root: etree._Element) -> SceneAnnotation | None:
        for annotation in root.iterfind("ssd:Annotations/ssc:Annotation", NSMAP):
            if annotation.get("type") != SCENE_TYPE:
                continue
            where = str(self.origin(self.archive.ssd, annotation, f"<Annotation type={SCENE_TYPE!r}>"))
            if not len(annotation):
                self.problems.append(f"{where}: empty; allowed: one <Scene> element")
                return None
            try:
                return SceneAnnotation.read(annotation[0], where)
            except AnnotationError as exc:
                self.problems.append(str(exc))
        return None


def _value(kind: str, text: str) -> float | int | bool | str:
    if kind == "Real":
        return float(text)
    if kind == "Integer":
        return int(text)
    if kind == "Boolean":
        return text in ("true", "1")
    return text
