"""The navigation node's inboxes: bounded waits for a due decision and a due camera frame, callbacks on other
threads (no ROS)."""
import itertools
import threading

from uav4pe_navigation.inboxes import DecisionInbox, VisionInbox
from uav4pe_navigation.mission import Decision, VisionObservation


def fast_clock():
    """A monotonic clock that moves 1 s per reading: every bounded wait times out at once."""
    return itertools.count().__next__


def test_a_due_decision_is_waited_for_late_ones_come_along_and_future_ones_stay():
    inbox = DecisionInbox()
    inbox.put(Decision(8.0, 1))              # late (or manual)
    inbox.put(Decision(20.0, 4))             # from the future: its own tick
    putter = threading.Timer(0.05, inbox.put, args=(Decision(10.0, 2),))
    putter.start()
    taken = inbox.take(10.0, True, 0, 30.0)
    putter.join()
    assert [(d.stamp_s, d.action) for d in taken] == [(8.0, 1), (10.0, 2)]
    assert inbox.take(19.8, False, 0, 30.0) == []
    assert [d.stamp_s for d in inbox.take(20.0, True, 0, 30.0)] == [20.0]


def test_a_missing_decision_times_out_and_a_stop_ends_the_wait():
    inbox = DecisionInbox(monotonic=fast_clock())
    assert inbox.take(10.0, True, 0, 5.0) == []
    stopped = DecisionInbox(should_stop=lambda: True)
    assert stopped.take(10.0, True, 0, 3600.0) == []


def test_a_frame_is_complete_with_its_surface_and_markers_and_older_results_are_dropped():
    inbox = VisionInbox()
    inbox.put("surface", 0.0, VisionObservation(0.0, surface_type=0))
    inbox.put("markers", 0.0)
    inbox.put("surface", 0.4, VisionObservation(0.4, surface_type=-3))

    def markers():
        inbox.put("markers", 0.4, VisionObservation(0.4, target_cell=(3, 3), target_position_m=(1.25, 1.25)))

    putter = threading.Timer(0.05, markers)
    putter.start()
    taken = inbox.take(0.4, 0.4, 30.0)
    putter.join()
    assert [(o.stamp_s, o.surface_type, o.target_cell) for o in taken] == [(0.4, -3, None), (0.4, None, (3, 3))]


def test_an_incomplete_frame_times_out_and_free_running_takes_everything():
    inbox = VisionInbox(monotonic=fast_clock())
    inbox.put("surface", 0.8, VisionObservation(0.8, surface_type=0))
    assert inbox.take(0.8, 0.8, 5.0) is None                    # no markers result for the frame
    assert [o.stamp_s for o in inbox.take(0.8, None, None)] == [0.8]
    assert inbox.take(1.0, None, None) == []
