"""The battery reserve that triggers the emergency landing: enough charge to reach the nearest safe cell and land.

A fixed threshold (the original's 10 %) is not enough for a UAV with a short endurance: from the far end of a map
the flight to the nearest safe (G) cell, the alignment over it and the descent can cost more than 10 % of a
60 s battery. The reserve at a position is therefore

    reserve = max(critical_fraction, reserve_margin * landing_time_s / flight_endurance_s)

where ``landing_time_s`` is an upper estimate of what the executor's emergency landing takes from there:

* the way to the nearest safe cell (the cell path the executor flies, :func:`strategy.nearest_safe_path`): in a
  rectangular area one straight line, otherwise one straight leg per run of equal moves, each leg at
  ``velocity_horizontal_m_s`` plus the tracker's convergence to ``position_radius_m`` at its end, a settle over
  every turn, and the climb to the exploring altitude;
* the alignment over the safe cell (to ``land_alignment_radius_m``) and the descent at ``velocity_vertical_m_s``
  until the touchdown.

Convergence times are those of the emulated vehicle's critically damped tracker (``dynamics.w0_xy``, ``w0_z``):
an error ``e0`` shrinks to ``e`` in the time ``t`` with ``(1 + w0 t) exp(-w0 t) = e / e0``. ``reserve_margin``
(1.5 by default) covers a real autopilot that converges more slowly. With the defaults (600 s endurance, the
16x16 maps) the reserve never exceeds the 10 % floor, so missions of the published configurations are unchanged;
with a 60 s battery it reaches about 40 % at the far corners.

ROS-free; per-cell results are cached, so a call per navigation tick costs a dictionary lookup.
"""
from __future__ import annotations

import math
from typing import Dict, List, Tuple

import numpy as np

from uav4pe_environments.maps import BOUNDARY, SAFE, GridMap

from uav4pe_navigation.config import NavigationConfig
from uav4pe_navigation.strategy import nearest_safe_path

Cell = Tuple[int, int]
TOUCHDOWN_DEPTH_M = 0.2  # the executor's descent aims this far below the ground (see ActionExecutor._land)


def tracker_time_s(w0: float, ratio: float) -> float:
    """Time for a critically damped tracker (natural frequency ``w0``) at rest to shrink its error by ``ratio``."""
    if ratio >= 1.0:
        return 0.0
    ratio = max(ratio, 1e-9)
    low, high = 0.0, 1.0
    while (1.0 + high) * math.exp(-high) > ratio:
        high *= 2.0
    for _ in range(60):  # bisection on w0 t; (1 + u) exp(-u) decreases for u > 0
        mid = 0.5 * (low + high)
        if (1.0 + mid) * math.exp(-mid) > ratio:
            low = mid
        else:
            high = mid
    return high / w0


def _runs(path: List[Cell]) -> List[Tuple[Cell, Cell]]:
    """The path split into straight runs of equal moves: (first cell, last cell) of each run."""
    runs = []
    start = 0
    for i in range(1, len(path)):
        step = (path[i][0] - path[i - 1][0], path[i][1] - path[i - 1][1])
        if i + 1 == len(path) or (path[i + 1][0] - path[i][0], path[i + 1][1] - path[i][1]) != step:
            runs.append((path[start], path[i]))
            start = i
    return runs


class LandingReserve:
    """The battery fraction an emergency landing from a position needs (see the module docstring)."""

    def __init__(self, grid_map: GridMap, config: NavigationConfig):
        self.grid_map = grid_map
        self.config = config
        self.floor = config.battery_safety.critical_fraction
        self.margin = config.battery_safety.reserve_margin
        # A battery model that never drains needs no more than the floor.
        self.endurance_s = config.battery.flight_endurance_s if config.battery.model == "draining" else math.inf
        self._safe_mask = grid_map.cells == SAFE
        self._rectangular = not (grid_map.cells[1:-1, 1:-1] == BOUNDARY).any()
        self._cache: Dict[Cell, Tuple[float, bool]] = {}
        fg, dyn = config.flight_goals, config.dynamics
        cell = grid_map.cell_size_m
        self._leg_end_s = lambda length: tracker_time_s(dyn.w0_xy, fg.position_radius_m / max(length, 1e-9))
        self._settle_s = tracker_time_s(dyn.w0_xy, fg.land_alignment_radius_m / max(fg.position_radius_m, 0.71 * cell))
        self._descent = lambda z: ((z + TOUCHDOWN_DEPTH_M) / fg.velocity_vertical_m_s
                                   + tracker_time_s(dyn.w0_z, TOUCHDOWN_DEPTH_M / (z + TOUCHDOWN_DEPTH_M)))

    def _horizontal_s(self, cell: Cell) -> Tuple[float, bool]:
        """(time to fly from the centre of ``cell`` to the centre of its nearest safe cell, whether it moves)."""
        if cell not in self._cache:
            path = nearest_safe_path(self.grid_map.cells, self._safe_mask, cell)
            if path is None or len(path) < 2:
                self._cache[cell] = (0.0, False)
            else:
                size = self.grid_map.cell_size_m
                speed = self.config.flight_goals.velocity_horizontal_m_s
                legs = [(path[0], path[-1])] if self._rectangular else _runs(path)
                seconds = (len(legs) + 1) * self._settle_s  # a settle before the first leg and at every turn
                for a, b in legs:
                    length = size * math.hypot(b[0] - a[0], b[1] - a[1])
                    seconds += length / speed + self._leg_end_s(length)
                self._cache[cell] = (seconds, True)
        return self._cache[cell]

    def landing_time_s(self, cell: Cell, offset_m: float, z_m: float) -> float:
        """Upper estimate of an emergency landing's duration from ``offset_m`` off the centre of ``cell`` at
        height ``z_m``."""
        fg = self.config.flight_goals
        horizontal, moves = self._horizontal_s(cell)
        explore = self.config.altitudes.explore_m
        seconds = horizontal + offset_m / fg.velocity_horizontal_m_s + self._settle_s
        if moves:
            seconds += max(0.0, explore - z_m) / fg.velocity_vertical_m_s
            z_m = max(z_m, explore)
        return seconds + self._descent(max(z_m, 0.0))

    def fraction(self, cell: Cell, offset_m: float, z_m: float) -> float:
        """The reserve (battery fraction) below which the UAV must land now."""
        if not math.isfinite(self.endurance_s):
            return self.floor
        return max(self.floor, self.margin * self.landing_time_s(cell, offset_m, z_m) / self.endurance_s)

    def table(self) -> np.ndarray:
        """The reserve over cell centres at the exploring altitude (NaN on X cells), for reports and tests."""
        out = np.full(self.grid_map.cells.shape, np.nan)
        for r, c in zip(*np.nonzero(self.grid_map.cells != BOUNDARY)):
            out[r, c] = self.fraction((int(r), int(c)), 0.0, self.config.altitudes.explore_m)
        return out
