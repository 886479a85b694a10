"""Fixtures for the study tests: study files written into tmp_path next to copies of nothing —
they point at the project's scenarios by absolute path."""

import pytest
from study_testing import write_study


@pytest.fixture
def study_file(tmp_path):
    """``study_file(text, name="s.yaml") -> Path``: a study file in tmp_path (see study_testing)."""

    def make(text, name="s.yaml"):
        return write_study(tmp_path, text, name)

    return make
