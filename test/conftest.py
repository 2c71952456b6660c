"""Shared test set-up: import paths for the ROS-free cores and the real-data fixtures."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from data_paths import shared_data

REPO = Path(__file__).resolve().parents[1]

# The cores are plain Python: unit tests import them from the source tree, no build needed.
for package in ("garrt_enc", "garrt_ais_sim", "garrt_planner"):
    sys.path.insert(0, str(REPO / "src" / package))


@pytest.fixture
def chesapeake_cell() -> Path:
    """The NOAA S-57 cell US4MD81M (Chesapeake Bay), with its updates beside it."""
    return shared_data("enc/US4MD81M/US4MD81M.000")
