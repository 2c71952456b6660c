"""A DensityGrid message is only taken as a grid when the planner can use it: F in [0, 1], a corner
near its origin, a draught class a ship can have, an origin on the Earth."""

from __future__ import annotations

import math

import numpy as np
import pytest

from garrt_planner.density.grid import DensityGrid
from garrt_planner.nodes.density_message import from_message, to_message

pytestmark = pytest.mark.integration


def message():
    values = np.linspace(0.0, 1.0, 12, dtype=np.float32).reshape(3, 4)
    return to_message(DensityGrid(55.5, 10.5, -100.0, -200.0, 50.0, values, 100.0, 100.0, 9.0, 42))


def test_a_good_grid_round_trips():
    grid = from_message(message())
    assert (grid.rows, grid.cols, grid.min_draught_m, grid.positions) == (3, 4, 9.0, 42)
    assert grid.values.max() == 1.0 and (grid.north0, grid.east0) == (-100.0, -200.0)


@pytest.mark.parametrize(
    ("field", "value", "reason"),
    [
        ("values", [1.5] * 12, r"F in \[0, 1\]"),
        ("values", [-0.1] * 12, r"F in \[0, 1\]"),
        ("north0", 1e300, "within 1e\\+07 m"),
        ("east0", -2e7, "within 1e\\+07 m"),
        ("min_draught", -1.0, "min_draught"),
        ("min_draught", 1e6, "min_draught"),
        ("origin_latitude", 91.0, "not a position"),
        ("origin_longitude", math.nan, "not a position"),
    ],
)
def test_an_unusable_grid_is_refused_with_the_reason(field, value, reason):
    msg = message()
    setattr(msg, field, value)
    with pytest.raises(ValueError, match=reason):
        from_message(msg)
