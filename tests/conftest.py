"""Shared test setup: Rerun analytics off, Hypothesis's profiles, small configs built from the
named experiments."""

import os

import pytest

os.environ.setdefault("CI", "1")

from hypothesis import settings  # noqa: E402

from burnsim.config.files import load_experiment  # noqa: E402

#: Hypothesis draws 400 configs under ``ci`` (the default, what .ci/run runs) and 40 under
#: ``dev`` (``HYPOTHESIS_PROFILE=dev``, a developer's loop).
settings.register_profile("ci", max_examples=400)
settings.register_profile("dev", max_examples=40)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


@pytest.fixture
def small_config():
    """Build a named experiment at a reduced resolution and length (fast enough for CI)."""

    def build(name: str = "spread-circle", cells: int = 32, steps: int = 30, extra=()):
        return load_experiment(name, [f"sheet.cells={cells}", *extra], steps=steps)

    return build
