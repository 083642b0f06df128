"""Lock-step schedule arithmetic (ROS-free): when periodic events fall due on the simulated or mission clock.

Every harness runs on the same grids of time: navigation ticks at the loop rate, planner decisions every planning
period from the first decision time, camera frames at the camera rate. This module is the one place that turns a
clock reading into "due now", "the latest due time", "the next due time after a (re)start", with the tolerances
that make float stamps agree. The navigation's mission loop (headless and ROS), the planner node, the emulator
node and the camera models use it; nobody re-derives these sums by hand.

Tolerances:

* ``PERIOD_TOLERANCE`` (a millionth of a period): stamps computed from tick counts (``k * dt``) agree with due
  times computed from periods (``first + n * period``) to far better than this, so a time within it of a due time
  *is* that due time.
* ``STAMP_TOLERANCE_S`` (1 us): the same for absolute comparisons of two stamps (a command acknowledging a tick).
* ``CLOCK_TOLERANCE_S`` (1 ms): a ROS clock read through nanoseconds may be a hair short of a due time; ROS time
  moves in steps of at least one dynamics tick (20 ms), so 1 ms short counts as reached (otherwise a decision
  would wait a whole tick).
"""
from __future__ import annotations

import math
from typing import Optional

PERIOD_TOLERANCE = 1e-6
STAMP_TOLERANCE_S = 1e-6
CLOCK_TOLERANCE_S = 1e-3


def reached(clock_s: float, due_s: float, tolerance_s: float = STAMP_TOLERANCE_S) -> bool:
    """True when a clock (or a stamp) reading ``clock_s`` is at or past ``due_s``, within the tolerance."""
    return clock_s >= due_s - tolerance_s


def same_time(a_s: float, b_s: float, tolerance_s: float = STAMP_TOLERANCE_S) -> bool:
    """True when two stamps name the same instant (a decision stamped with the tick it is due at)."""
    return abs(a_s - b_s) < tolerance_s


class Periodic:
    """Due times ``first_s + k * period_s`` for k = 0, 1, ... (the first ``limit`` of them when a limit is given).

    Indices are whole numbers of periods from ``first_s``; times are computed from indices, never summed.
    """

    def __init__(self, period_s: float, first_s: float = 0.0, limit: Optional[int] = None, what: str = "period"):
        if not (isinstance(period_s, (int, float)) and period_s > 0 and math.isfinite(period_s)):
            raise ValueError("%s must be a positive number of seconds, got %r" % (what, period_s))
        if not (isinstance(first_s, (int, float)) and math.isfinite(first_s)):
            raise ValueError("the first due time of the %s must be a finite number of seconds, got %r"
                             % (what, first_s))
        if limit is not None and (isinstance(limit, bool) or not isinstance(limit, int) or limit < 0):
            raise ValueError("the %s limit must be a non-negative whole number, got %r" % (what, limit))
        self.period_s = float(period_s)
        self.first_s = float(first_s)
        self.limit = limit

    @classmethod
    def from_rate(cls, rate_hz: float, first_s: float = 0.0, what: str = "rate") -> "Periodic":
        if not (isinstance(rate_hz, (int, float)) and rate_hz > 0 and math.isfinite(rate_hz)):
            raise ValueError("%s must be a positive number of hertz, got %r" % (what, rate_hz))
        return cls(1.0 / rate_hz, first_s, what=what)

    def _periods(self, now_s: float) -> float:
        return (now_s - self.first_s) / self.period_s

    def _within_limit(self, index: int) -> bool:
        return self.limit is None or index < self.limit

    def time_of(self, index: int) -> float:
        """The due time of ``index``."""
        return self.first_s + index * self.period_s

    def nearest_index(self, now_s: float) -> int:
        """The index whose due time is closest to ``now_s`` (a stamp on the grid, e.g. a navigation tick)."""
        return int(round(self._periods(now_s)))

    def snap(self, now_s: float) -> float:
        """``now_s`` moved onto the grid: the due time of :meth:`nearest_index` (a tick time computed as index x
        period, as the headless simulator computes it, rather than rounded through nanoseconds)."""
        return self.time_of(self.nearest_index(now_s))

    def index_at(self, now_s: float) -> Optional[int]:
        """The index whose due time ``now_s`` is (within the tolerance); None between due times, before the first
        one or past the limit."""
        k = self._periods(now_s)
        n = int(round(k))
        if n < 0 or abs(k - n) >= PERIOD_TOLERANCE or not self._within_limit(n):
            return None
        return n

    def due(self, now_s: float) -> bool:
        """True when ``now_s`` is one of the due times."""
        return self.index_at(now_s) is not None

    def latest_index(self, now_s: float) -> Optional[int]:
        """The index of the latest due time at or before ``now_s`` (None before the first one); not limited."""
        n = math.floor(self._periods(now_s) + PERIOD_TOLERANCE)
        return None if n < 0 else int(n)

    def next_index(self, now_s: float) -> int:
        """The index of the first due time at or after ``now_s`` (0 before the first one); not limited."""
        return max(0, int(math.ceil(self._periods(now_s) - PERIOD_TOLERANCE)))

    def join_index(self, now_s: float) -> int:
        """The first due index for a participant that starts (or restarts) at ``now_s``.

        Within the first period after the first due time the mission is just starting (an autopilot bridge's clock
        may already run while a node starts up): it takes the first due time (index 0) at once. Later it is a
        restart: it joins at the next due time instead of replaying the ones it missed.
        """
        if self._periods(now_s) < 1.0:
            return 0
        return self.next_index(now_s)

    def is_whole_multiple_of(self, other: "Periodic") -> bool:
        """True when every due time of this schedule falls on ``other``'s grid (decisions on navigation ticks)."""
        ratio = self.period_s / other.period_s
        offset = (self.first_s - other.first_s) / other.period_s
        return (round(ratio) >= 1 and abs(ratio - round(ratio)) < PERIOD_TOLERANCE
                and abs(offset - round(offset)) < PERIOD_TOLERANCE)
