import pytest

from uav4pe_environments.vocabulary import Action
from uav4pe_navigation.watchdog import PlannerWatchdog


def test_silent_planner_gives_hover_then_land():
    dog = PlannerWatchdog(period_s=10.0, timeout_periods=3, hover_s=5.0)
    dog.on_command(10.0)
    assert dog.check(39.9, airborne=True) is None
    assert dog.check(40.1, airborne=True) == Action.HOVER
    assert dog.check(42.0, airborne=True) is None
    assert dog.check(45.1, airborne=True) == Action.LAND
    assert dog.check(60.0, airborne=True) is None and dog.active and dog.trips == 1


def test_landed_uav_is_left_alone_and_a_new_command_resets():
    dog = PlannerWatchdog(period_s=10.0)
    assert dog.check(100.0, airborne=False) is None
    assert dog.check(100.0, airborne=True) == Action.HOVER
    dog.on_command(101.0)
    assert not dog.active
    assert dog.check(125.0, airborne=True) is None


def test_bad_parameters_are_rejected():
    with pytest.raises(ValueError):
        PlannerWatchdog(period_s=0.0)
