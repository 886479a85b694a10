"""Every relative link in the README, CONTRIBUTING and the manual leads to a file that exists, and
every document of the manual is reachable from its index."""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

LINK = re.compile(r"\]\(([^)\s#]+)(?:#[^)\s]*)?\)")
CODE = re.compile(r"```.*?```|`[^`\n]*`", re.S)  # code blocks and spans hold no links
DOCUMENTS = [ROOT / "README.md", ROOT / "CONTRIBUTING.md", *sorted((ROOT / "docs").rglob("*.md"))]


def _relative_links(path):
    return [target for target in LINK.findall(CODE.sub("", path.read_text())) if not re.match(r"^[a-z]+:", target)]


@pytest.mark.parametrize("path", DOCUMENTS, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_relative_link_resolves(path):
    broken = [target for target in _relative_links(path) if not (path.parent / target).exists()]
    assert not broken, f"{path.relative_to(ROOT)}: links to missing files: {broken}"


def test_every_document_of_the_manual_is_linked_from_the_index():
    index = ROOT / "docs" / "index.md"
    linked = {(index.parent / target).resolve() for target in _relative_links(index)}
    unlinked = [
        p.relative_to(ROOT) for p in sorted((ROOT / "docs").rglob("*.md")) if p != index and p.resolve() not in linked
    ]
    assert not unlinked, f"docs/index.md does not link {unlinked}"
