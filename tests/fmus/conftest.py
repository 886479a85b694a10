"""Build the real FMUs once per test session, into a temporary folder."""

from __future__ import annotations

import fmpy
import pytest

from fmus.build import build_all


@pytest.fixture(scope="session")
def built_fmus(tmp_path_factory):
    """{name: path} of freshly built FMUs (not the user's build folder)."""
    return build_all(tmp_path_factory.mktemp("fmus"))


@pytest.fixture(scope="session")
def unzipped(built_fmus, tmp_path_factory):
    """{name: folder} of each FMU extracted once."""
    return {
        name: fmpy.extract(str(path), str(tmp_path_factory.mktemp(f"unzip_{name}")))
        for name, path in built_fmus.items()
    }
