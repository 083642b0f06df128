"""The planner node's conversions (no master needed): a MissionState becomes the formulation's navigation report,
and a decision's values go out by navigation command whatever the formulation's actions are."""
import math

import pytest

from uav4pe_mission_planner.config import load_config
from uav4pe_mission_planner.formulation import Formulation, NavigationReport
from uav4pe_mission_planner.policy import make_policy
from uav4pe_mission_planner.tiger import build_tiger_pomdp


def test_a_mission_state_becomes_a_navigation_report():
    from uav4pe_msgs.msg import MissionState

    from uav4pe_mission_planner import planner_node
    msg = MissionState(flight_state=2, battery_fraction=0.734, explored_fraction=0.41, target_found=True,
                       surface_type=-3, mission_time_s=219.8)
    assert planner_node.report_of(msg) == NavigationReport(2, 0.734, 0.41, -3, True, 219.8)
    with pytest.raises(ValueError, match="surface_type"):
        planner_node.report_of(MissionState(flight_state=1, surface_type=5))


def test_the_node_feeds_the_energy_policy_the_whole_report_and_publishes_five_values():
    from rospy import Time

    from uav4pe_mission_planner import planner_node
    policy = make_policy(load_config("uav4pe-energy"), seed=0)
    action, info = policy.act()
    planner_node.observe(policy, action, NavigationReport(2, 0.98, 0.02, 0, False, 9.8))
    action, info = policy.act()
    msg = planner_node.action_message(action, 2, info, Time.from_sec(20.0), policy.formulation)
    assert msg.action == 2 and len(msg.root_values) == 5 and sum(msg.root_visits) == 1000
    assert msg.belief[2] == pytest.approx(1.0, abs=0.1)


def test_root_values_go_out_by_navigation_command():
    from rospy import Time

    from uav4pe_mission_planner import planner_node
    f = Formulation("tiger", build_tiger_pomdp(), commands=[1, 2, 2])
    info = {"tree_queries": 30, "root_values": [1.0, -4.0, 3.0], "root_visits": [10, 5, 15],
            "belief": [0.2, 0.8, 0, 0, 0]}
    msg = planner_node.action_message(2, 1, info, Time.from_sec(0.0), f)
    assert list(msg.root_visits) == [0, 10, 20, 0, 0] and list(msg.root_values[1:3]) == [1.0, 3.0]
    assert math.isnan(msg.root_values[0]) and math.isnan(msg.root_values[4])
