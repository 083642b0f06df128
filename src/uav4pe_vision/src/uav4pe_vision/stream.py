"""Frame and pose bookkeeping of the vision node, without ROS: only the newest frame waits, stale ones are dropped,
and each frame is paired with the pose nearest to its stamp.

A camera publishes faster than a busy machine may process; a queue would then grow and the detections would
describe where the UAV was seconds ago. `LatestSlot` keeps one frame: a new one replaces the one still waiting
(counted as `replaced`), and the worker drops the frame it takes if it is already older than the age limit
(counted as `stale`).
"""
import bisect
import threading
import time
from collections import deque
from typing import Any, Deque, Generic, Optional, Tuple, TypeVar

Item = TypeVar("Item")


class LatestSlot(Generic[Item]):
    """A one-place mailbox between a subscriber callback (put) and a worker thread (take)."""

    def __init__(self):
        self._condition = threading.Condition()
        self._item: Optional[Tuple[float, Item]] = None
        self._closed = False
        self.replaced = 0
        self.stale = 0

    def put(self, stamp_s: float, item: Item) -> None:
        with self._condition:
            if self._item is not None:
                self.replaced += 1
            self._item = (stamp_s, item)
            self._condition.notify()

    def take(self, now_s, max_age_s: float, timeout_s: float) -> Optional[Tuple[float, Item]]:
        """The waiting (stamp, item), removed; None after `timeout_s` without one, when closed, or when the frame
        is older than `max_age_s` at `now_s()` (then it is dropped and counted stale)."""
        with self._condition:
            if self._item is None and not self._closed:
                self._condition.wait(timeout_s)
            if self._item is None or self._closed:
                return None
            stamp_s, item = self._item
            self._item = None
        if now_s() - stamp_s > max_age_s:
            self.stale += 1
            return None
        return stamp_s, item

    def close(self) -> None:
        with self._condition:
            self._closed = True
            self._condition.notify_all()


class PoseHistory:
    """The last poses by stamp (seconds), to find the one nearest to an image stamp. Thread-safe."""

    def __init__(self, capacity: int = 1000):
        self._stamps: Deque[float] = deque(maxlen=capacity)
        self._poses: Deque[Any] = deque(maxlen=capacity)
        self._lock = threading.Condition()

    def add(self, stamp_s: float, pose: Any) -> None:
        with self._lock:
            if self._stamps and stamp_s < self._stamps[-1]:  # time went backwards (a restarted simulation)
                self._stamps.clear()
                self._poses.clear()
            self._stamps.append(stamp_s)
            self._poses.append(pose)
            self._lock.notify_all()

    def wait_until_covered(self, stamp_s: float, timeout_s: float) -> bool:
        """Wait (at most timeout_s of wall time) for a pose stamped at or after `stamp_s`; True if there is one.

        A frame may overtake the pose it was taken at (different topics, different threads); a short wait lets the
        pairing use that pose instead of an older one."""
        deadline = time.monotonic() + timeout_s
        with self._lock:
            while not (self._stamps and self._stamps[-1] >= stamp_s - 1e-9):
                left = deadline - time.monotonic()
                if left <= 0.0:
                    return False
                self._lock.wait(left)
            return True

    def nearest(self, stamp_s: float) -> Optional[Tuple[Any, float]]:
        """(pose, |pose stamp - stamp_s|) of the nearest stored pose, or None when empty."""
        with self._lock:
            if not self._stamps:
                return None
            stamps = list(self._stamps)
            i = bisect.bisect_left(stamps, stamp_s)
            candidates = [j for j in (i - 1, i) if 0 <= j < len(stamps)]
            best = min(candidates, key=lambda j: abs(stamps[j] - stamp_s))
            return self._poses[best], abs(stamps[best] - stamp_s)
