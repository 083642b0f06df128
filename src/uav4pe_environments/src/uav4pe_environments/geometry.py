"""Map cells <-> world positions in the ROS ``map`` frame (ENU, metres), as the original navigation defined them.

The start cell [8, 8] lies at the world origin and cells are 0.25 m. A row increase is -x (west) and a column
increase is -y (south), so the printed grid's "up" (row - 1) is +x (east) and "left" (col - 1) is +y (north).
World to cell rounds half to even like Python's ``round`` (the original's rule).
"""
from __future__ import annotations

from typing import Tuple

CELL_SIZE_M = 0.25
ORIGIN_CELL = (8, 8)
EXPLORE_ALTITUDE_M = 1.2
INSPECT_ALTITUDE_M = 0.7
LANDED_ALTITUDE_M = 0.3


def cell_to_world(row: int, col: int, cell_size_m: float = CELL_SIZE_M,
                  origin_cell: Tuple[int, int] = ORIGIN_CELL) -> Tuple[float, float]:
    """The centre of cell (row, col) as (x_enu_m, y_enu_m)."""
    return (-cell_size_m * (row - origin_cell[0]) + 0.0, -cell_size_m * (col - origin_cell[1]) + 0.0)


def world_to_cell(x_enu_m: float, y_enu_m: float, cell_size_m: float = CELL_SIZE_M,
                  origin_cell: Tuple[int, int] = ORIGIN_CELL) -> Tuple[int, int]:
    """The cell (row, col) containing the point (x, y); exact half-cell borders round half to even."""
    return (origin_cell[0] - round(x_enu_m / cell_size_m), origin_cell[1] - round(y_enu_m / cell_size_m))


def altitude_index(z_m: float, cell_size_m: float = CELL_SIZE_M) -> int:
    """The z of the original's published map pose: altitude in cells."""
    return round(z_m / cell_size_m)
