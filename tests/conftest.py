"""Project-wide test hygiene."""

import sys

import pytest


@pytest.fixture(autouse=True)
def _restore_import_path():
    """pythonfmu puts each instantiated FMU's resources folder first on ``sys.path``; tests that
    load FMUs with fmpy directly would leave it there for later tests and their child processes."""
    saved = list(sys.path)
    yield
    sys.path[:] = saved
