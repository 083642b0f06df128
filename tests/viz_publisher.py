"""Publish a latched view of a map as the navigation, vision and vehicle nodes do (markers with the legend and the
battery, the map and its OccupancyGrid, trajectory, TF, an annotated camera image), for the rviz test.

    python viz_publisher.py MAP_NAME_OR_FILE

The UAV hovers over the map's start cell; the cells of the first four rows are marked explored.
"""
import sys

import numpy as np
import rospy
import tf2_ros
from geometry_msgs.msg import TransformStamped
from nav_msgs.msg import OccupancyGrid, Path
from sensor_msgs.msg import BatteryState, Image
from uav4pe_msgs.msg import Map as MapMsg
from visualization_msgs.msg import MarkerArray

from uav4pe_environments.camera import DownwardCamera
from uav4pe_environments.maps import load_map
from uav4pe_navigation import ros_conversions as conv
from uav4pe_vision.pipeline import VisionPipeline, annotate


def camera_view(grid, stamp):
    """The annotated frame of the camera over the target (what the vision node publishes on its image topic)."""
    camera = DownwardCamera.from_grid_map(grid, rng=np.random.default_rng(0))
    x, y = conv.cell_centre(grid, *grid.target_cells()[0])
    pose = camera.pose(x + 0.2, y - 0.1, 1.2, 0.3)
    frame = camera.render(pose)
    view = annotate(frame, VisionPipeline(camera.camera).process(frame, pose))
    msg = Image(height=view.shape[0], width=view.shape[1], encoding="rgb8", step=view.shape[1] * 3,
                data=view.tobytes())
    msg.header.stamp, msg.header.frame_id = stamp, "camera_optical"
    return msg


def main():
    rospy.init_node("viz_publisher")
    original = grid = load_map(sys.argv[1] if len(sys.argv) > 1 else "map-16A")
    cells = grid.cells.copy()
    cells[1:5, 1:8][cells[1:5, 1:8] == MapMsg.UNEXPLORED] = MapMsg.EXPLORED
    grid = type(grid)(name=grid.name, cells=cells, cell_size_m=grid.cell_size_m, start_cell=grid.start_cell)
    stamp = rospy.Time.now()
    start_x, start_y = conv.cell_centre(grid, *grid.start_cell)
    status = conv.status_text(2, 0.2, 0.8, True, action=2, belief=[0.05, 0.05, 0.8, 0.05, 0.05])
    image = camera_view(original, stamp)
    battery = BatteryState(percentage=0.8, voltage=12.06, present=True)
    markers = conv.mission_markers(grid, grid.target_cells()[0], True, (start_x, start_y, 1.2), status, stamp,
                                   battery)
    pub_markers = rospy.Publisher("/uav4pe_navigation/markers", MarkerArray, queue_size=1, latch=True)
    pub_map = rospy.Publisher("/uav4pe_navigation/map", MapMsg, queue_size=1, latch=True)
    pub_path = rospy.Publisher("/uav4pe_navigation/path", Path, queue_size=1, latch=True)
    pub_occupancy = rospy.Publisher("/uav4pe_navigation/occupancy", OccupancyGrid, queue_size=1, latch=True)
    pub_image = rospy.Publisher("/uav4pe_vision/image", Image, queue_size=1, latch=True)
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
    pub_occupancy.publish(conv.occupancy_grid(grid, stamp))
    pub_image.publish(image)
    rospy.spin()


if __name__ == "__main__":
    main()
