"""Shared paths of the Python tests."""

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture
def cli():
    """The command-line binary the CI build made (``ROVER_SIM`` overrides the path)."""
    path = Path(os.environ.get("ROVER_SIM", REPO / "target" / "release" / "rover-sim"))
    if not path.exists():
        pytest.fail(f"{path} does not exist: build it with `cargo build --release` first")
    return path
