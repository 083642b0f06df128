"""Conversions between the navigation core's objects and ROS messages (used by the nodes only).

Cells are drawn as one CUBE_LIST marker with a colour per cell type (`CELL_COLOURS_RGB`, also used by the rviz
screenshot test to find the map on screen), plus the target, the UAV and a status text line.
"""
import math

from geometry_msgs.msg import Point, Pose, PoseStamped
from std_msgs.msg import ColorRGBA
from uav4pe_msgs.msg import Map as MapMsg
from visualization_msgs.msg import Marker, MarkerArray

from uav4pe_environments import geometry
from uav4pe_navigation.executor import STATE_NAMES

MAP_FRAME = "map"

# cell code -> (r, g, b) in 0..1; codes as in uav4pe_msgs/Map
CELL_COLOURS_RGB = {
    MapMsg.TARGET: (0.60, 0.60, 0.60),      # drawn as unexplored: the target is unknown until found
    MapMsg.UNEXPLORED: (0.60, 0.60, 0.60),  # grey
    MapMsg.SAFE: (0.10, 0.80, 0.10),        # green
    MapMsg.EXPLORED: (0.20, 0.45, 1.00),    # blue
    MapMsg.BOUNDARY: (0.15, 0.15, 0.15),    # near black
    MapMsg.DANGEROUS: (0.90, 0.10, 0.10),   # red
}


def map_message(grid, stamp):
    """The uav4pe_msgs/Map of a navigation grid (cells row-major, origin at the centre of cell (0, 0))."""
    rows, cols = grid.cells.shape
    msg = MapMsg(name=grid.name, width=cols, height=rows, cell_size_m=grid.cell_size_m,
                 cells=[int(c) for c in grid.cells.ravel()], start_row=grid.start_cell[0],
                 start_col=grid.start_cell[1])
    msg.header.stamp = stamp
    msg.header.frame_id = MAP_FRAME
    x0, y0 = geometry.cell_to_world(0, 0)
    msg.origin.position.x, msg.origin.position.y = x0, y0
    msg.origin.orientation.w = 1.0
    return msg


def _colour(rgb, alpha=1.0):
    return ColorRGBA(r=rgb[0], g=rgb[1], b=rgb[2], a=alpha)


def _marker(ns, marker_id, marker_type, stamp):
    marker = Marker(ns=ns, id=marker_id, type=marker_type, action=Marker.ADD)
    marker.header.stamp = stamp
    marker.header.frame_id = MAP_FRAME
    marker.pose.orientation.w = 1.0
    return marker


def mission_markers(grid, target_cell, target_found, position_enu_m, status_text, stamp):
    """MarkerArray with the cells coloured by type, the target (once found), the UAV and a status text."""
    size = grid.cell_size_m
    cells = _marker("cells", 0, Marker.CUBE_LIST, stamp)
    cells.scale.x = cells.scale.y = size * 0.95
    cells.scale.z = 0.02
    rows, cols = grid.cells.shape
    for row in range(rows):
        for col in range(cols):
            x, y = geometry.cell_to_world(row, col)
            cells.points.append(Point(x=x, y=y, z=0.0))
            cells.colors.append(_colour(CELL_COLOURS_RGB.get(int(grid.cells[row, col]), (1.0, 0.0, 1.0))))
    markers = [cells]

    target = _marker("target", 0, Marker.CYLINDER, stamp)
    if target_cell is not None:
        target.pose.position.x, target.pose.position.y = geometry.cell_to_world(*target_cell)
        target.pose.position.z = 0.05
        target.scale.x = target.scale.y = size * 0.8
        target.scale.z = 0.1
        target.color = _colour((1.0, 0.85, 0.0)) if target_found else _colour((1.0, 0.85, 0.0), 0.35)
    else:
        target.action = Marker.DELETE
    markers.append(target)

    uav = _marker("uav", 0, Marker.SPHERE, stamp)
    uav.pose.position.x, uav.pose.position.y, uav.pose.position.z = position_enu_m
    uav.scale.x = uav.scale.y = uav.scale.z = 0.2
    uav.color = _colour((1.0, 0.5, 0.0))
    markers.append(uav)

    text = _marker("status", 0, Marker.TEXT_VIEW_FACING, stamp)
    x_top, _ = geometry.cell_to_world(0, cols // 2)
    _, y_mid = geometry.cell_to_world(0, cols // 2)
    text.pose.position.x, text.pose.position.y, text.pose.position.z = x_top + 0.3, y_mid, 0.5
    text.scale.z = 0.14
    text.color = _colour((1.0, 1.0, 1.0))
    text.text = status_text
    markers.append(text)
    return MarkerArray(markers=markers)


def status_text(flight_state, explored_fraction, battery_fraction, target_found):
    """The one-line status shown in rviz, e.g. 'EXPLORING | explored 42.1 % | battery 87 % | target found'."""
    return "%s | explored %.1f %% | battery %.0f %% | %s" % (
        STATE_NAMES[flight_state] if 0 <= flight_state < len(STATE_NAMES) else str(flight_state), 100.0 * explored_fraction, 100.0 * battery_fraction,
        "target found" if target_found else "target not found")


def pose_stamped(position_enu_m, yaw_rad, stamp):
    """A PoseStamped in the map frame from an ENU position and a yaw."""
    msg = PoseStamped()
    msg.header.stamp = stamp
    msg.header.frame_id = MAP_FRAME
    msg.pose = Pose()
    msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = position_enu_m
    msg.pose.orientation.z = math.sin(yaw_rad / 2.0)
    msg.pose.orientation.w = math.cos(yaw_rad / 2.0)
    return msg
