"""The standard messages of the navigation (no ROS master): the OccupancyGrid's geometry and values, the battery
gauge of the rviz view, and decisions and vision results put on the mission clock."""
import math

import numpy as np
import pytest
from sensor_msgs.msg import BatteryState
from uav4pe_msgs.msg import Action, MarkerDetection, MarkerDetectionArray
from visualization_msgs.msg import Marker

import rospy
from uav4pe_environments import frames, rviz_view
from uav4pe_environments.geometry import cell_to_world
from uav4pe_environments.maps import load_map
from uav4pe_environments.vocabulary import Cell
from uav4pe_navigation import ros_conversions as conv
from uav4pe_navigation.mission import MissionClock


def test_every_cell_of_the_occupancy_grid_sits_where_the_map_puts_it():
    grid = load_map("map-16AD")
    msg = conv.occupancy_grid(grid, rospy.Time(3))
    info = msg.info
    assert (info.width, info.height, info.resolution, msg.header.frame_id) == (16, 16, 0.25, "map")
    o = info.origin
    rotation = np.array(frames.quaternion_to_matrix(o.orientation.w, o.orientation.x, o.orientation.y,
                                                    o.orientation.z))
    expected = {int(Cell.UNEXPLORED): -1, int(Cell.TARGET): -1, int(Cell.SAFE): 0, int(Cell.EXPLORED): 0,
                int(Cell.BOUNDARY): 100, int(Cell.DANGEROUS): 100}
    for row in range(16):
        for col in range(16):
            # OccupancyGrid convention: cell (i, j) spans [i, i+1) x [j, j+1) resolutions from the origin pose
            i, j = next((i, j) for j in range(16) for i in range(16)
                        if np.allclose((np.array([o.position.x, o.position.y, 0.0]) +
                                        rotation @ np.array([(i + 0.5) * 0.25, (j + 0.5) * 0.25, 0.0]))[:2],
                                       cell_to_world(row, col), atol=1e-9))
            assert msg.data[i + j * info.width] == expected[int(grid.cells[row, col])], (row, col)


def test_the_battery_under_the_legend_follows_the_battery_state_and_is_removed_without_one():
    view = rviz_view.layout(load_map("map-16A"))
    full, low = (conv.battery_markers(view, BatteryState(percentage=p, voltage=v), rospy.Time(0))
                 for p, v in ((1.0, 12.6), (0.2, 10.4)))
    assert low[0].scale.y == pytest.approx(0.2 * full[0].scale.y) and full[0].scale.y > 1.0   # the bar's length
    assert (low[0].color.r, low[0].color.g) == pytest.approx((0.9, 0.1)) and low[1].text == "battery 20 % 10.4 V"
    # below the legend's last entry, in its column
    (last_x, last_y), _ = rviz_view.legend_entry_xy(view, len(conv.LEGEND) - 1, conv.LEGEND[-1][1])
    assert low[1].pose.position.x < last_x and low[0].pose.position.x < last_x
    assert [m.action for m in conv.battery_markers(view, None, rospy.Time(0))] == [Marker.DELETE] * 2
    nan = BatteryState(percentage=math.nan)
    assert [m.action for m in conv.battery_markers(view, nan, rospy.Time(0))] == [Marker.DELETE] * 2


def test_decisions_and_vision_results_are_put_on_the_mission_clock():
    clock = MissionClock(starts_at_first_tick=True)
    origin = rospy.Time(1_765_000_000, 100_000_000)
    clock.start(origin.to_nsec())
    action = Action(action=Action.EXPLORE)
    action.header.stamp = origin + rospy.Duration(20.0)
    assert conv.decision(action, clock).stamp_s == pytest.approx(20.0, abs=1e-9)
    markers = MarkerDetectionArray(markers=[MarkerDetection(marker_id=0, is_target=True, located=True, cell_row=3,
                                                            cell_col=3)])
    markers.header.stamp = origin + rospy.Duration(7.4)
    observation = conv.target_observation(markers, clock)
    assert observation.stamp_s == pytest.approx(7.4, abs=1e-9) and observation.target_cell == (3, 3)
