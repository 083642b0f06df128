"""Thread-safe inboxes between the ROS navigation node's callbacks and its mission loop (ROS-free).

rospy runs each subscriber callback on its own thread: a callback converts its message (``ros_conversions``) and
puts the result into an inbox, nothing else. The mission loop (:class:`~uav4pe_navigation.mission.MissionLoop`),
on the node's main thread, takes what a tick needs through the inboxes' ``take`` methods (its decision and vision
sources), which wait for a due decision or a due camera frame's results up to a bound of wall-clock time. The
clock (``monotonic``) and the stop check (``should_stop``, e.g. ``rospy.is_shutdown``) are injected.
"""
from __future__ import annotations

import threading
import time
from typing import Callable, Dict, List, Optional

from uav4pe_environments.schedule import STAMP_TOLERANCE_S, reached, same_time

from uav4pe_navigation.mission import Decision, VisionObservation

#: how often a waiting inbox looks at ``should_stop`` (wall seconds)
POLL_S = 0.05


class _Inbox:
    def __init__(self, should_stop: Callable[[], bool], monotonic: Callable[[], float]):
        self._should_stop = should_stop
        self._monotonic = monotonic
        self._cond = threading.Condition()

    def _wait_for(self, ready: Callable[[], bool], wait_s: float) -> bool:
        """Wait (holding the condition) until ``ready()``, for at most ``wait_s`` wall seconds or until stopped;
        False on a timeout."""
        deadline = self._monotonic() + wait_s
        while not ready():
            if self._should_stop():
                return True   # shutting down: nothing to warn about
            left = deadline - self._monotonic()
            if left <= 0:
                return False
            self._cond.wait(min(POLL_S, left))
        return True


class DecisionInbox(_Inbox):
    """Planner decisions in arrival order; a decision source of the mission loop."""

    def __init__(self, should_stop: Callable[[], bool] = lambda: False,
                 monotonic: Callable[[], float] = time.monotonic):
        super().__init__(should_stop, monotonic)
        self._items: List[Decision] = []

    def put(self, decision: Decision) -> None:
        with self._cond:
            self._items.append(decision)
            self._cond.notify_all()

    def take(self, now_s: float, due: bool, observed_state: int, wait_s: float) -> List[Decision]:
        """The decisions to apply at the tick at ``now_s``: when one is ``due``, first wait up to ``wait_s`` for the
        one stamped ``now_s``; then every decision stamped at or before ``now_s`` (late or manual ones too), in
        arrival order. Decisions stamped later stay for their own tick."""
        with self._cond:
            if due:
                self._wait_for(lambda: any(same_time(d.stamp_s, now_s) for d in self._items), wait_s)
            taken = [d for d in self._items if d.stamp_s <= now_s + STAMP_TOLERANCE_S]
            self._items = [d for d in self._items if d.stamp_s > now_s + STAMP_TOLERANCE_S]
        return taken


class VisionInbox(_Inbox):
    """Vision results (the surface and the marker detections of each camera frame); a vision source of the
    mission loop. A frame is complete when both its surface and its markers result have come."""

    KINDS = ("surface", "markers")

    def __init__(self, should_stop: Callable[[], bool] = lambda: False,
                 monotonic: Callable[[], float] = time.monotonic):
        super().__init__(should_stop, monotonic)
        self._items: List[VisionObservation] = []
        self._latest: Dict[str, float] = {kind: float("-inf") for kind in self.KINDS}

    def put(self, kind: str, stamp_s: float, observation: Optional[VisionObservation] = None) -> None:
        """The ``kind`` result of the frame stamped ``stamp_s`` has come, with what it saw (None: nothing to tell
        the executor, e.g. no located target)."""
        if kind not in self.KINDS:
            raise ValueError("unknown vision result kind %r (expected %s)" % (kind, ", ".join(self.KINDS)))
        with self._cond:
            if observation is not None:
                self._items.append(observation)
            self._latest[kind] = max(self._latest[kind], stamp_s)
            self._cond.notify_all()

    def take(self, now_s: float, frame_s: Optional[float],
             wait_s: Optional[float]) -> Optional[List[VisionObservation]]:
        """With ``frame_s``: the results of that frame and later ones (older ones are dropped), after waiting up
        to ``wait_s`` for the frame to be complete; None if it was not (the results stay for the next take).
        Without ``frame_s``: everything that came."""
        with self._cond:
            if frame_s is not None and wait_s is not None:
                complete = lambda: reached(min(self._latest.values()), frame_s)  # noqa: E731
                if not self._wait_for(complete, wait_s):
                    return None
            taken = [o for o in self._items if frame_s is None or reached(o.stamp_s, frame_s)]
            self._items = []
        return taken
