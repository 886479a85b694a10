"""An exported seed package, once per session."""

import pytest
from ssp_testing import SEED, export


@pytest.fixture(scope="session")
def seed_package(tmp_path_factory):
    """(scenario, package) of the seed scene exported as it stands."""
    return export(SEED, tmp_path_factory.mktemp("ssp") / "seed.ssp")
