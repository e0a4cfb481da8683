"""Shared test setup: Rerun analytics off, small configs built from the named experiments."""

import os

import pytest

os.environ.setdefault("CI", "1")

from burnsim.config.files import load_experiment  # noqa: E402


@pytest.fixture
def small_config():
    """Build a named experiment at a reduced resolution and length (fast enough for CI)."""

    def build(name: str = "spread-circle", cells: int = 32, steps: int = 30, extra=()):
        return load_experiment(name, [f"sheet.cells={cells}", *extra], steps=steps)

    return build
