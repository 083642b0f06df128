"""Schedule arithmetic: due times, latest and next due times, joining after a (re)start, tolerances."""
import pytest

from uav4pe_environments.schedule import CLOCK_TOLERANCE_S, Periodic, reached, same_time


def test_due_times_on_the_tick_grid_and_the_limit():
    decisions = Periodic(10.0, first_s=0.0, limit=3)
    ticks = Periodic.from_rate(5.0)
    due = [ticks.time_of(k) for k in range(200) if decisions.due(ticks.time_of(k))]
    assert due == [0.0, 10.0, 20.0]                     # tick times k x 0.2 s match, the 4th is past the limit
    assert decisions.index_at(20.0) == 2 and decisions.index_at(30.0) is None and decisions.index_at(9.8) is None
    assert Periodic(10.0, first_s=5.0).index_at(0.0) is None and Periodic(10.0, first_s=5.0).index_at(15.0) == 1


def test_latest_next_and_snap():
    frames = Periodic.from_rate(2.5)   # every 0.4 s
    assert [frames.latest_index(0.2 * k) for k in range(6)] == [0, 0, 1, 1, 2, 2]
    assert frames.latest_index(-0.1) is None
    assert frames.latest_index(0.8 - 1e-9) == 2          # a hair short of a frame time is that frame
    assert frames.next_index(0.0) == 0 and frames.next_index(0.41) == 2 and frames.next_index(-3.0) == 0
    ticks = Periodic.from_rate(5.0)
    assert ticks.snap(7.000000001) == ticks.time_of(35) and ticks.nearest_index(0.29) == 1
    assert ticks.next_index(7.1) == 36 and ticks.next_index(720.0) == 3600


def test_joining_at_once_at_the_start_or_at_the_next_due_time_after_a_restart():
    decisions = Periodic(10.0, first_s=100.0)
    assert decisions.join_index(95.0) == 0 and decisions.join_index(104.9) == 0    # starting: the first at once
    assert decisions.join_index(113.4) == 2 and decisions.join_index(120.0) == 2   # restart: the next slot
    assert decisions.time_of(decisions.join_index(113.4)) == 120.0


def test_whole_multiples_and_tolerances():
    ticks = Periodic.from_rate(5.0)
    assert Periodic(10.0).is_whole_multiple_of(ticks) and Periodic(2.0, 0.4).is_whole_multiple_of(ticks)
    assert not Periodic(1.1).is_whole_multiple_of(ticks) and not Periodic(10.0, 0.1).is_whole_multiple_of(ticks)
    assert not Periodic(0.1).is_whole_multiple_of(ticks)
    assert reached(9.9995, 10.0, CLOCK_TOLERANCE_S) and not reached(9.99, 10.0, CLOCK_TOLERANCE_S)
    assert reached(10.0 - 1e-9, 10.0) and not reached(10.0 - 1e-3, 10.0)
    assert same_time(0.1 + 0.2, 0.3) and not same_time(0.3, 0.3002)


@pytest.mark.parametrize("make, message", [
    (lambda: Periodic(0.0, what="planning_period_s"), "planning_period_s must be a positive number of seconds"),
    (lambda: Periodic(float("inf")), "period must be a positive number"),
    (lambda: Periodic(1.0, first_s=float("nan")), "first due time"),
    (lambda: Periodic(1.0, limit=-1), "limit must be a non-negative whole number"),
    (lambda: Periodic.from_rate(-2.0, what="~rate_hz"), "~rate_hz must be a positive number of hertz"),
])
def test_bad_schedules_are_named(make, message):
    with pytest.raises(ValueError, match=message):
        make()
