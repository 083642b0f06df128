"""A rospy node that publishes one sample of each uav4pe_msgs message, latched, for the message smoke test.

The samples come from `samples()`, which the test imports too, so both sides agree on the expected content.
"""
import math
import sys

import rospy
from geometry_msgs.msg import Pose
from uav4pe_msgs.msg import Action, Map, MissionState

TOPICS = {"/smoke/mission_state": MissionState, "/smoke/action": Action, "/smoke/map": Map}


def samples():
    state = MissionState(flight_state=MissionState.INSPECTING, cell_row=7, cell_col=5, altitude_m=0.7,
                         explored_fraction=0.25, target_found=True, battery_fraction=0.42, takeoff_count=3,
                         command_count=17, emergency=True, emergency_reason="battery at 9 %", mission_time_s=170.5)
    state.header.frame_id = "map"
    action = Action(action=Action.LAND, decision_number=12, tree_queries=1000, planning_time_s=0.0011,
                    root_values=[1.5, -2.0, 30.25, float("nan"), 0.0], root_visits=[10, 20, 900, 0, 70],
                    belief=[0.0, 0.1, 0.8, 0.05, 0.05])
    cells = [Map.BOUNDARY] * 16 + [Map.SAFE, Map.UNEXPLORED, Map.TARGET, Map.EXPLORED, Map.DANGEROUS] * 4
    grid = Map(name="map-smoke", width=4, height=9, cell_size_m=0.25, origin=Pose(), cells=cells,
               start_row=5, start_col=2)
    grid.origin.position.x = 2.0
    grid.origin.orientation.w = 1.0
    grid.header.frame_id = "map"
    return {"/smoke/mission_state": state, "/smoke/action": action, "/smoke/map": grid}


def main():
    rospy.init_node("uav4pe_msg_smoke_publisher", argv=sys.argv)
    pubs = [rospy.Publisher(topic, TOPICS[topic], queue_size=1, latch=True) for topic in TOPICS]
    for pub, msg in zip(pubs, samples().values()):
        msg.header.stamp = rospy.Time(1234, 5678)
        pub.publish(msg)
    rospy.spin()


if __name__ == "__main__":
    main()
