"""Cell <-> world conversions in the ENU map frame."""
import pytest

from uav4pe_environments.geometry import (EXPLORE_ALTITUDE_M, INSPECT_ALTITUDE_M, LANDED_ALTITUDE_M, altitude_index,
                                        cell_to_world, world_to_cell)


def test_start_cell_is_the_origin_and_axes_follow_the_original():
    assert cell_to_world(8, 8) == (0.0, 0.0)
    assert cell_to_world(7, 8) == (0.25, 0.0)     # row - 1 (printed "up") is +x (east)
    assert cell_to_world(8, 7) == (0.0, 0.25)     # col - 1 (printed "left") is +y (north)
    assert cell_to_world(3, 3) == (1.25, 1.25)    # the A maps' target
    assert cell_to_world(13, 3) == (-1.25, 1.25)  # the B maps' target
    assert cell_to_world(1, 1) == (1.75, 1.75) and cell_to_world(14, 14) == (-1.5, -1.5)


@pytest.mark.parametrize("row", range(16))
def test_round_trip_every_cell(row):
    for col in range(16):
        x, y = cell_to_world(row, col)
        assert world_to_cell(x, y) == (row, col)
        for dx, dy in ((0.12, 0.0), (-0.12, 0.12), (0.0, -0.12)):
            assert world_to_cell(x + dx, y + dy) == (row, col)


def test_half_cell_borders_round_half_to_even_like_the_original():
    assert world_to_cell(0.125, 0.0) == (8, 8)   # round(0.5) == 0
    assert world_to_cell(0.375, 0.0) == (6, 8)   # round(1.5) == 2
    assert world_to_cell(-0.125, -0.375) == (8, 10)


def test_altitudes():
    assert (EXPLORE_ALTITUDE_M, INSPECT_ALTITUDE_M, LANDED_ALTITUDE_M) == (1.2, 0.7, 0.3)
    assert altitude_index(1.2) == 5 and altitude_index(0.7) == 3
