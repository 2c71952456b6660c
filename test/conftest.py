"""Shared test set-up: import paths for the ROS-free cores and access to the real data."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SHARED_DATA = Path(os.environ.get("GARRT_SHARED_DATA", REPO.parent / "shared" / "data"))

# The cores are plain Python: unit tests import them from the source tree, no build needed.
for package in ("garrt_enc", "garrt_ais_sim", "garrt_planner"):
    sys.path.insert(0, str(REPO / "src" / package))


def shared_data(relative: str) -> Path:
    """Path of a real data file under ../shared/data; skip the test when it is absent.

    With GARRT_REQUIRE_DATA=1 (set by CI) a missing file fails the test instead, so a run
    can never pass by skipping the tests on real data.
    """
    path = SHARED_DATA / relative
    if path.exists():
        return path
    reason = f"real data not found: {path} (see README: tests on real data read ../shared/data)"
    if os.environ.get("GARRT_REQUIRE_DATA") == "1":
        pytest.fail(reason)
    pytest.skip(reason)


@pytest.fixture
def chesapeake_cell() -> Path:
    """The NOAA S-57 cell US4MD81M (Chesapeake Bay), with its updates beside it."""
    return shared_data("enc/US4MD81M/US4MD81M.000")
