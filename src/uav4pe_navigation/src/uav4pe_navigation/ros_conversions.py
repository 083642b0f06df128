"""Conversions between the navigation core's objects and ROS messages (used by the nodes only).

Incoming: planner actions to mission-loop decisions, vision results to vision observations, vehicle status checks.
Outgoing: the mission state, the map (uav4pe_msgs/Map and nav_msgs/OccupancyGrid), poses and the rviz view. Cells
are drawn as one CUBE_LIST marker with a colour per cell type (`CELL_COLOURS_RGB`, also used by the rviz screenshot
test to find the map on screen), a little smaller than the cells and just above the ground so that the
OccupancyGrid shows between them, plus the target, the UAV, a legend of the colours beside the map, the battery
(from the vehicle's sensor_msgs/BatteryState) under the legend and a status text line above the map (flight state,
the current action, the belief's most likely state, explored share, battery, target).
Every position is in the map frame of the harnesses: the world origin at the map's own start cell.
"""
import math

from geometry_msgs.msg import Point
from nav_msgs.msg import OccupancyGrid
from std_msgs.msg import ColorRGBA
from uav4pe_msgs.msg import Map as MapMsg
from uav4pe_msgs.msg import MissionState, SurfaceObservation
from visualization_msgs.msg import Marker, MarkerArray

from uav4pe_environments import frames, geometry, ros_frames, rviz_view
from uav4pe_environments.vocabulary import (ACTION_NAMES, FLIGHT_STATE_NAMES, N_ACTIONS, N_FLIGHT_STATES, Surface,
                                            flight_state_label)

from uav4pe_navigation.mission import Decision, VisionObservation

MAP_FRAME = ros_frames.MAP_FRAME

# cell code -> (r, g, b) in 0..1; codes as in uav4pe_msgs/Map
CELL_COLOURS_RGB = {
    MapMsg.TARGET: (0.60, 0.60, 0.60),      # drawn as unexplored: the target is unknown until found
    MapMsg.UNEXPLORED: (0.60, 0.60, 0.60),  # grey
    MapMsg.SAFE: (0.10, 0.80, 0.10),        # green
    MapMsg.EXPLORED: (0.20, 0.45, 1.00),    # blue
    MapMsg.BOUNDARY: (0.15, 0.15, 0.15),    # near black
    MapMsg.DANGEROUS: (0.90, 0.10, 0.10),   # red
}
TARGET_RGB = (1.0, 0.85, 0.0)   # yellow
UAV_RGB = (1.0, 0.5, 0.0)       # orange
LEGEND = ((CELL_COLOURS_RGB[MapMsg.SAFE], "safe"), (CELL_COLOURS_RGB[MapMsg.DANGEROUS], "dangerous"),
          (CELL_COLOURS_RGB[MapMsg.UNEXPLORED], "unexplored"), (CELL_COLOURS_RGB[MapMsg.EXPLORED], "explored"),
          (CELL_COLOURS_RGB[MapMsg.BOUNDARY], "boundary"), (TARGET_RGB, "target (once found)"), (UAV_RGB, "UAV"))


# cell code -> nav_msgs/OccupancyGrid value: unknown (-1) until explored, free (0) once explored or known safe,
# occupied (100) for dangerous ground and the boundary
OCCUPANCY = {MapMsg.TARGET: -1, MapMsg.UNEXPLORED: -1, MapMsg.SAFE: 0, MapMsg.EXPLORED: 0, MapMsg.BOUNDARY: 100,
             MapMsg.DANGEROUS: 100}


def cell_centre(grid, row, col):
    """The map-frame (x, y) of a cell's centre: the world origin is the map's own start cell."""
    return geometry.cell_to_world(row, col, cell_size_m=grid.cell_size_m, origin_cell=grid.start_cell)


def map_message(grid, stamp):
    """The uav4pe_msgs/Map of a navigation grid (cells row-major, origin at the centre of cell (0, 0))."""
    rows, cols = grid.cells.shape
    msg = MapMsg(name=grid.name, width=cols, height=rows, cell_size_m=grid.cell_size_m,
                 cells=[int(c) for c in grid.cells.ravel()], start_row=grid.start_cell[0],
                 start_col=grid.start_cell[1])
    msg.header.stamp = stamp
    msg.header.frame_id = MAP_FRAME
    x0, y0 = cell_centre(grid, 0, 0)
    msg.origin.position.x, msg.origin.position.y = x0, y0
    msg.origin.orientation.w = 1.0
    return msg


def occupancy_grid(grid, stamp):
    """The nav_msgs/OccupancyGrid of a navigation grid (OCCUPANCY values).

    The grid's rows run towards -x and its columns towards -y (uav4pe_environments.geometry), so the occupancy
    grid's origin is the outer corner of cell (0, 0), turned by pi about z: its i axis (width) is the row, its j
    axis (height) the column, and data[i + j * width] is cell (row i, column j).
    """
    rows, cols = grid.cells.shape
    size = grid.cell_size_m
    msg = OccupancyGrid()
    msg.header.stamp, msg.header.frame_id = stamp, MAP_FRAME
    msg.info.map_load_time = stamp
    msg.info.resolution = size
    msg.info.width, msg.info.height = rows, cols
    x0, y0 = cell_centre(grid, 0, 0)
    msg.info.origin.position.x, msg.info.origin.position.y = x0 + size / 2.0, y0 + size / 2.0
    msg.info.origin.orientation = ros_frames.quaternion_msg(frames.yaw_to_quaternion(math.pi))
    msg.data = [OCCUPANCY.get(int(code), -1) for code in grid.cells.T.ravel()]
    return msg


def _colour(rgb, alpha=1.0):
    return ColorRGBA(r=rgb[0], g=rgb[1], b=rgb[2], a=alpha)


def _marker(ns, marker_id, marker_type, stamp):
    marker = Marker(ns=ns, id=marker_id, type=marker_type, action=Marker.ADD)
    marker.header.stamp = stamp
    marker.header.frame_id = MAP_FRAME
    marker.pose.orientation.w = 1.0
    return marker


def mission_markers(grid, target_cell, target_found, position_enu_m, status_text, stamp, battery=None):
    """MarkerArray with the cells coloured by type, the target (once found), the UAV, the legend, the status and,
    given the vehicle's sensor_msgs/BatteryState, the battery."""
    size = grid.cell_size_m
    # cells a little smaller than the grid and just above the ground, so that the OccupancyGrid (drawn at z = 0)
    # shows between them
    cells = _marker("cells", 0, Marker.CUBE_LIST, stamp)
    cells.scale.x = cells.scale.y = size * 0.8
    cells.scale.z = 0.02
    rows, cols = grid.cells.shape
    for row in range(rows):
        for col in range(cols):
            x, y = cell_centre(grid, row, col)
            cells.points.append(Point(x=x, y=y, z=0.02))
            cells.colors.append(_colour(CELL_COLOURS_RGB.get(int(grid.cells[row, col]), (1.0, 0.0, 1.0))))
    markers = [cells]

    target = _marker("target", 0, Marker.CYLINDER, stamp)
    if target_cell is not None:
        target.pose.position.x, target.pose.position.y = cell_centre(grid, *target_cell)
        target.pose.position.z = 0.05
        target.scale.x = target.scale.y = size * 0.8
        target.scale.z = 0.1
        target.color = _colour(TARGET_RGB) if target_found else _colour(TARGET_RGB, 0.35)
    else:
        target.action = Marker.DELETE
    markers.append(target)

    uav = _marker("uav", 0, Marker.SPHERE, stamp)
    uav.pose.position.x, uav.pose.position.y, uav.pose.position.z = position_enu_m
    uav.scale.x = uav.scale.y = uav.scale.z = min(0.2, 0.8 * size)
    uav.color = _colour(UAV_RGB)
    markers.append(uav)

    # the status above the map's top row, the legend right of its last column (uav4pe_environments.rviz_view)
    view = rviz_view.layout(grid)
    text = _marker("status", 0, Marker.TEXT_VIEW_FACING, stamp)
    text.pose.position.x, text.pose.position.y = view.status_xy
    text.pose.position.z = 0.5
    text.scale.z = view.text_height_m
    text.color = _colour((1.0, 1.0, 1.0))
    text.text = status_text
    markers.append(text)
    markers.extend(legend_markers(view, stamp))
    markers.extend(battery_markers(view, battery, stamp))
    return MarkerArray(markers=markers)


def legend_markers(view, stamp):
    """The legend: a colour swatch and its name per entry of LEGEND, down the screen from ``view.legend_xy``."""
    markers = []
    height = view.text_height_m
    for index, (rgb, label) in enumerate(LEGEND):
        (sx, sy), (lx, ly) = rviz_view.legend_entry_xy(view, index, label)
        swatch = _marker("legend", 2 * index, Marker.CUBE, stamp)
        swatch.pose.position.x, swatch.pose.position.y = sx, sy
        swatch.scale.x = swatch.scale.y = height
        swatch.scale.z = 0.02
        swatch.color = _colour(rgb)
        name = _marker("legend", 2 * index + 1, Marker.TEXT_VIEW_FACING, stamp)
        name.pose.position.x, name.pose.position.y, name.pose.position.z = lx, ly, 0.5
        name.scale.z = height
        name.color = _colour((1.0, 1.0, 1.0))
        name.text = label
        markers += [swatch, name]
    return markers


def battery_markers(view, battery, stamp):
    """The battery under the legend, from a sensor_msgs/BatteryState (rviz has no display of its own for it): a bar
    as long as the charge (green, amber below 50 %, red below 25 %) and its reading; deleted while there is none."""
    bar = _marker("battery", 0, Marker.CUBE, stamp)
    label = _marker("battery", 1, Marker.TEXT_VIEW_FACING, stamp)
    if battery is None or not math.isfinite(battery.percentage):
        bar.action = label.action = Marker.DELETE
        return [bar, label]
    fraction = min(1.0, max(0.0, battery.percentage))
    voltage = " %.1f V" % battery.voltage if math.isfinite(battery.voltage) and battery.voltage > 0 else ""
    label.text = "battery %.0f %%%s" % (100.0 * fraction, voltage)
    height = view.text_height_m
    (sx, sy), (lx, ly) = rviz_view.legend_entry_xy(view, len(LEGEND), label.text)
    full = rviz_view.CHAR_WIDTH * height * rviz_view.LEGEND_CHARS
    bar.pose.position.x = sx - 0.8 * height   # a row below the reading, growing to the right from the swatches
    bar.pose.position.y = sy + height / 2.0 - full * fraction / 2.0
    bar.pose.position.z = 0.02
    bar.scale.x, bar.scale.y, bar.scale.z = 0.6 * height, max(0.01, full * fraction), 0.02
    bar.color = _colour((0.1, 0.8, 0.1) if fraction >= 0.5 else (1.0, 0.7, 0.0) if fraction >= 0.25 else
                        (0.9, 0.1, 0.1))
    label.pose.position.x, label.pose.position.y, label.pose.position.z = sx, ly - height, 0.5
    label.scale.z = height
    label.color = _colour((1.0, 1.0, 1.0))
    return [bar, label]


def status_text(flight_state, explored_fraction, battery_fraction, target_found, action=None, belief=None):
    """The status shown in rviz, two lines, e.g. 'EXPLORING | action Explore | belief Exploring 0.82' and
    'explored 42.1 % | battery 87 % | target found': the flight state, the current action and the planner belief's
    most likely state (each left out when not known yet), then the mission's progress."""
    parts = [flight_state_label(flight_state)]
    if action is not None and 0 <= int(action) < N_ACTIONS:
        parts.append("action %s" % ACTION_NAMES[int(action)])
    if belief is not None and len(belief) == N_FLIGHT_STATES and all(math.isfinite(b) for b in belief):
        likely = max(range(N_FLIGHT_STATES), key=lambda i: belief[i])
        parts.append("belief %s %.2f" % (FLIGHT_STATE_NAMES[likely], belief[likely]))
    second = ["explored %.1f %%" % (100.0 * explored_fraction), "battery %.0f %%" % (100.0 * battery_fraction),
              "target found" if target_found else "target not found"]
    return " | ".join(parts) + "\n" + " | ".join(second)


def pose_stamped(position_enu_m, yaw_rad, stamp):
    """A PoseStamped in the map frame from an ENU position and a yaw."""
    return ros_frames.pose_stamped(stamp, position_enu_m, frames.yaw_to_quaternion(yaw_rad))


# --- incoming -----------------------------------------------------------------------------------------------------
def decision(msg, clock):
    """The mission-loop Decision of a uav4pe_msgs/Action (its stamp put on the mission clock: a MissionClock), or
    None for an unknown action number."""
    if not 0 <= msg.action < N_ACTIONS:
        return None
    info = {"tree_queries": msg.tree_queries, "root_values": list(msg.root_values), "belief": list(msg.belief)}
    return Decision(clock.mission_s(msg.header.stamp.to_nsec()), int(msg.action), info)


def status_is_finite(msg):
    """False when a uav4pe_msgs/VehicleStatus carries a NaN or infinite position, velocity or battery."""
    p, v = msg.position, msg.velocity
    return all(math.isfinite(x) for x in (p.x, p.y, p.z, v.x, v.y, v.z, msg.battery_fraction))


def surface_observation(msg, clock):
    """The VisionObservation (stamped on the mission clock) of a uav4pe_msgs/SurfaceObservation, or None for an
    unknown surface type."""
    if msg.surface_type not in tuple(Surface):
        return None
    return VisionObservation(clock.mission_s(msg.header.stamp.to_nsec()), surface_type=int(msg.surface_type))


def target_observation(msg, clock):
    """The VisionObservation (stamped on the mission clock) of the first located target marker of a
    uav4pe_msgs/MarkerDetectionArray, or None."""
    for marker in msg.markers:
        x, y = marker.position.x, marker.position.y
        if marker.is_target and marker.located and math.isfinite(x) and math.isfinite(y):
            return VisionObservation(clock.mission_s(msg.header.stamp.to_nsec()),
                                     target_cell=(marker.cell_row, marker.cell_col), target_position_m=(x, y))
    return None


# --- outgoing -----------------------------------------------------------------------------------------------------
def live_grid(grid, executor):
    """The map as the navigation knows it now (explored cells marked)."""
    return type(grid)(name=grid.name, cells=executor.exploration.cells, cell_size_m=grid.cell_size_m,
                      start_cell=grid.start_cell)


def mission_state(executor, vehicle_state, grid, emergency_reason, stamp, mission_time_s, mission_start,
                  tick_period_s):
    """The uav4pe_msgs/MissionState of a navigation tick (stamped with the ROS time of its vehicle state)."""
    x, y, z = vehicle_state.position_enu_m
    row, col = geometry.world_to_cell(x, y, grid.cell_size_m, grid.start_cell)
    exploration = executor.exploration
    msg = MissionState(flight_state=executor.flight_state, cell_row=row, cell_col=col, altitude_m=z,
                       explored_fraction=exploration.fraction, target_found=exploration.target_found,
                       battery_fraction=vehicle_state.battery_fraction, takeoff_count=executor.takeoffs,
                       command_count=executor.commands_received, emergency=bool(emergency_reason),
                       emergency_reason=emergency_reason, mission_time_s=mission_time_s,
                       mission_start=mission_start, tick_period_s=tick_period_s,
                       surface_type=SurfaceObservation.UNKNOWN if executor.surface_type is None
                       else executor.surface_type)
    if executor.target_found_position_m is not None:
        msg.target_position.x, msg.target_position.y = executor.target_found_position_m
    msg.header.stamp, msg.header.frame_id = stamp, MAP_FRAME
    return msg


def mission_view(executor, grid, vehicle_state, stamp, decision=None, battery=None):
    """The rviz MarkerArray of the mission now: the live map, the target, the UAV, the legend, the status text
    (with the current action and the belief of the last planner ``decision``, a mission-loop Decision) and the
    battery (the vehicle's BatteryState, if any)."""
    targets = grid.target_cells()
    found = executor.exploration.target_found
    info = getattr(decision, "info", None)
    belief = info.get("belief") if isinstance(info, dict) else getattr(info, "belief", None)
    text = status_text(executor.flight_state, executor.exploration.fraction, vehicle_state.battery_fraction, found,
                       None if decision is None else decision.action, belief)
    return mission_markers(live_grid(grid, executor), targets[0] if targets else None, found,
                           vehicle_state.position_enu_m, text, stamp, battery)
