"""Shared set-up of the Python tests: the source tree's data and this build's CLI."""
import os
import pathlib

import pytest

SOURCE = pathlib.Path(os.environ.get("SOILPEN_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))


@pytest.fixture(scope="session")
def source():
    return SOURCE


@pytest.fixture(scope="session")
def cli():
    path = os.environ.get("SOILPEN_CLI", str(SOURCE / "build" / "soilpen"))
    if not os.access(path, os.X_OK):
        pytest.skip(f"no soilpen CLI at {path} (set SOILPEN_CLI)")
    return path
