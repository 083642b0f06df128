"""The planner watchdog: the navigation's failsafe when the planner falls silent (ROS-free).

If no action arrives for `timeout_periods` planning periods while the UAV is airborne, the watchdog asks for a
Hover (hold where it is), then, `hover_s` later and still without a planner action, a Land on the nearest safe
cell. A planner action that arrives meanwhile ends the failsafe: the planner is back in charge.
"""
from __future__ import annotations

from typing import Optional

from uav4pe_environments.vocabulary import Action


class PlannerWatchdog:
    def __init__(self, period_s: float, timeout_periods: float = 3.0, hover_s: float = 5.0, start_s: float = 0.0):
        if not (period_s > 0 and timeout_periods > 0 and hover_s >= 0):
            raise ValueError("planner watchdog: period_s and timeout_periods must be > 0 and hover_s >= 0")
        self.timeout_s = period_s * timeout_periods
        self.hover_s = hover_s
        self.last_command_s = start_s
        self.stage = "ok"           # ok -> hovering -> landing
        self.tripped_at_s: Optional[float] = None
        self.trips = 0

    def on_command(self, now_s: float) -> None:
        self.last_command_s = now_s
        self.stage = "ok"
        self.tripped_at_s = None

    def check(self, now_s: float, airborne: bool) -> Optional[Action]:
        """The action the navigation must execute now on its own (Action.HOVER or Action.LAND), or None."""
        if self.stage == "ok":
            if airborne and now_s - self.last_command_s > self.timeout_s:
                self.stage, self.tripped_at_s = "hovering", now_s
                self.trips += 1
                return Action.HOVER
            return None
        if self.stage == "hovering" and now_s - self.tripped_at_s >= self.hover_s:
            self.stage = "landing"
            return Action.LAND
        return None

    @property
    def active(self) -> bool:
        return self.stage != "ok"
