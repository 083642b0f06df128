"""Conversions between the navigation core's objects and ROS messages (used by the nodes only).

Incoming: planner actions to mission-loop decisions, vision results to vision observations, vehicle status checks.
Outgoing: the mission state, the map, the map -> base_link transform, poses and the rviz view. Cells are drawn as
one CUBE_LIST marker with a colour per cell type (`CELL_COLOURS_RGB`, also used by the rviz screenshot test to
find the map on screen), plus the target, the UAV and a status text line.
"""
import math

from geometry_msgs.msg import Point, Pose, PoseStamped, TransformStamped
from std_msgs.msg import ColorRGBA
from uav4pe_msgs.msg import Map as MapMsg
from uav4pe_msgs.msg import MissionState, SurfaceObservation
from visualization_msgs.msg import Marker, MarkerArray

from uav4pe_environments import geometry
from uav4pe_environments.vocabulary import N_ACTIONS, Surface, flight_state_label

from uav4pe_navigation.mission import Decision, VisionObservation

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
        flight_state_label(flight_state), 100.0 * explored_fraction, 100.0 * battery_fraction,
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


# --- incoming -----------------------------------------------------------------------------------------------------
def decision(msg):
    """The mission-loop Decision of a uav4pe_msgs/Action, or None for an unknown action number."""
    if not 0 <= msg.action < N_ACTIONS:
        return None
    info = {"tree_queries": msg.tree_queries, "root_values": list(msg.root_values), "belief": list(msg.belief)}
    return Decision(msg.header.stamp.to_sec(), int(msg.action), info)


def status_is_finite(msg):
    """False when a uav4pe_msgs/VehicleStatus carries a NaN or infinite position, velocity or battery."""
    p, v = msg.position, msg.velocity
    return all(math.isfinite(x) for x in (p.x, p.y, p.z, v.x, v.y, v.z, msg.battery_fraction))


def surface_observation(msg):
    """The VisionObservation of a uav4pe_msgs/SurfaceObservation, or None for an unknown surface type."""
    if msg.surface_type not in tuple(Surface):
        return None
    return VisionObservation(msg.header.stamp.to_sec(), surface_type=int(msg.surface_type))


def target_observation(msg):
    """The VisionObservation of the first located target marker of a uav4pe_msgs/MarkerDetectionArray, or None."""
    for marker in msg.markers:
        x, y = marker.position.x, marker.position.y
        if marker.is_target and marker.located and math.isfinite(x) and math.isfinite(y):
            return VisionObservation(msg.header.stamp.to_sec(), target_cell=(marker.cell_row, marker.cell_col),
                                     target_position_m=(x, y))
    return None


# --- outgoing -----------------------------------------------------------------------------------------------------
def live_grid(grid, executor):
    """The map as the navigation knows it now (explored cells marked)."""
    return type(grid)(name=grid.name, cells=executor.exploration.cells, cell_size_m=grid.cell_size_m,
                      start_cell=grid.start_cell)


def mission_state(executor, vehicle_state, grid, emergency_reason, stamp):
    """The uav4pe_msgs/MissionState of a navigation tick."""
    x, y, z = vehicle_state.position_enu_m
    row, col = geometry.world_to_cell(x, y, grid.cell_size_m, grid.start_cell)
    exploration = executor.exploration
    msg = MissionState(flight_state=executor.flight_state, cell_row=row, cell_col=col, altitude_m=z,
                       explored_fraction=exploration.fraction, target_found=exploration.target_found,
                       battery_fraction=vehicle_state.battery_fraction, takeoff_count=executor.takeoffs,
                       command_count=executor.commands_received, emergency=bool(emergency_reason),
                       emergency_reason=emergency_reason, mission_time_s=stamp.to_sec(),
                       surface_type=SurfaceObservation.UNKNOWN if executor.surface_type is None
                       else executor.surface_type)
    if executor.target_found_position_m is not None:
        msg.target_position.x, msg.target_position.y = executor.target_found_position_m
    msg.header.stamp, msg.header.frame_id = stamp, MAP_FRAME
    return msg


def base_link_transform(position_enu_m, yaw_rad, stamp):
    """The map -> base_link TransformStamped of the UAV's pose."""
    tf = TransformStamped()
    tf.header.stamp, tf.header.frame_id, tf.child_frame_id = stamp, MAP_FRAME, "base_link"
    tf.transform.translation.x, tf.transform.translation.y, tf.transform.translation.z = position_enu_m
    tf.transform.rotation.z, tf.transform.rotation.w = math.sin(yaw_rad / 2.0), math.cos(yaw_rad / 2.0)
    return tf


def mission_view(executor, grid, vehicle_state, stamp):
    """The rviz MarkerArray of the mission now: the live map, the target, the UAV and the status text."""
    targets = grid.target_cells()
    found = executor.exploration.target_found
    text = status_text(executor.flight_state, executor.exploration.fraction, vehicle_state.battery_fraction, found)
    return mission_markers(live_grid(grid, executor), targets[0] if targets else None, found,
                           vehicle_state.position_enu_m, text, stamp)
