"""The SSP 1.0 namespaces, file names and schema validation (the XSD files fmpy ships).

Every document the project writes is validated before it is written, and every document it reads
before it is read: a problem names the file, the line and what the schema allows.
"""

from __future__ import annotations

from functools import lru_cache

from lxml import etree

from ..fmi import ssp_schema_dir

SSD = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC = "http://ssp-standard.org/SSP1/SystemStructureCommon"
SSV = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
#: the prefixes SSP's own examples use; libcosim reads the documents by these literal prefixes
NSMAP = {"ssd": SSD, "ssc": SSC, "ssv": SSV}

#: the system structure description at the root of a package
SSD_FILE = "SystemStructure.ssd"
RESOURCES = "resources"
VERSION = "1.0"

#: document kind -> (its root element, its schema file)
DOCUMENTS = {
    "ssd": (f"{{{SSD}}}SystemStructureDescription", "SystemStructureDescription.xsd"),
    "ssv": (f"{{{SSV}}}ParameterSet", "SystemStructureParameterValues.xsd"),
}


@lru_cache(maxsize=None)
def _schema(file_name: str) -> etree.XMLSchema:
    return etree.XMLSchema(etree.parse(str(ssp_schema_dir() / file_name)))


def schema_problems(root: etree._Element, kind: str, where: str) -> list[str]:
    """Why the document ``root`` of ``kind`` (``ssd`` | ``ssv``) is not valid SSP 1.0 ([] when it is)."""
    tag, file_name = DOCUMENTS[kind]
    if root.tag != tag:
        local = etree.QName(root).localname
        return [
            f"{where}: the root element is <{local}> of namespace {etree.QName(root).namespace}; allowed: "
            f"<{etree.QName(tag).localname}> of {etree.QName(tag).namespace} (SSP 1.0)"
        ]
    schema = _schema(file_name)
    if schema.validate(root):
        return []
    return [f"{where} line {entry.line}: {entry.message} (schema {file_name})" for entry in schema.error_log]


def tag(namespace: str, name: str) -> str:
    return f"{{{namespace}}}{name}"
