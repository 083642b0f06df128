"""Frame bookkeeping of the vision node, without ROS: only the newest frame waits, stale ones are dropped. (Each
frame's camera pose comes from tf2, looked up at the frame's stamp by the node.)

A camera publishes faster than a busy machine may process; a queue would then grow and the detections would
describe where the UAV was seconds ago. `LatestSlot` keeps one frame: a new one replaces the one still waiting
(counted as `replaced`), and the worker drops the frame it takes if it is already older than the age limit
(counted as `stale`).
"""
import threading
from typing import Generic, Optional, Tuple, TypeVar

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
