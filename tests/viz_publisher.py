"""Publish a latched view of a map (markers, map, trajectory, TF) as the navigation node does, for the rviz test.

    python viz_publisher.py MAP_NAME_OR_FILE

The UAV hovers over the map's start cell; the cells of the first four rows are marked explored.
"""
import sys

import rospy
import tf2_ros
from geometry_msgs.msg import TransformStamped
from nav_msgs.msg import Path
from uav4pe_msgs.msg import Map as MapMsg
from visualization_msgs.msg import MarkerArray

from uav4pe_environments.maps import load_map
from uav4pe_navigation import ros_conversions as conv


def main():
    rospy.init_node("viz_publisher")
    grid = load_map(sys.argv[1] if len(sys.argv) > 1 else "map-16A")
    cells = grid.cells.copy()
    cells[1:5, 1:8][cells[1:5, 1:8] == MapMsg.UNEXPLORED] = MapMsg.EXPLORED
    grid = type(grid)(name=grid.name, cells=cells, cell_size_m=grid.cell_size_m, start_cell=grid.start_cell)
    stamp = rospy.Time.now()
    start_x, start_y = conv.cell_centre(grid, *grid.start_cell)
    status = conv.status_text(2, 0.2, 0.8, True, action=2, belief=[0.05, 0.05, 0.8, 0.05, 0.05])
    markers = conv.mission_markers(grid, grid.target_cells()[0], True, (start_x, start_y, 1.2), status, stamp)
    pub_markers = rospy.Publisher("/uav4pe_navigation/markers", MarkerArray, queue_size=1, latch=True)
    pub_map = rospy.Publisher("/uav4pe_navigation/map", MapMsg, queue_size=1, latch=True)
    pub_path = rospy.Publisher("/uav4pe_navigation/path", Path, queue_size=1, latch=True)
    path = Path()
    path.header.frame_id = conv.MAP_FRAME
    path.poses = [conv.pose_stamped((start_x + 0.25 * i, start_y + 0.1 * i, 1.2), 0.0, stamp) for i in range(6)]
    broadcaster = tf2_ros.StaticTransformBroadcaster()
    tf = TransformStamped()
    tf.header.stamp, tf.header.frame_id, tf.child_frame_id = stamp, "map", "base_link"
    tf.transform.translation.x, tf.transform.translation.y = start_x, start_y
    tf.transform.rotation.w = 1.0
    broadcaster.sendTransform(tf)
    pub_markers.publish(markers)
    pub_map.publish(conv.map_message(grid, stamp))
    pub_path.publish(path)
    rospy.spin()


if __name__ == "__main__":
    main()
