"""The navigation node's diagnostic_updater task: the mission's health on /diagnostics (rqt_robot_monitor, or
``rostopic echo /diagnostics``).

Levels: ERROR during a battery emergency landing; WARN while the planner is silent (the navigation's failsafe
hovers, then lands) or once the camera has stopped answering in time (the loop then carries on without waiting for
vision); OK otherwise, with the flight state, the mission time, exploration, target, decisions and battery.
"""
from diagnostic_msgs.msg import DiagnosticStatus

from uav4pe_environments.vocabulary import flight_state_label


def diagnose_mission(stat, node):
    """Fill a diagnostic_updater DiagnosticStatusWrapper from a NavigationNode (its loop, executor and state)."""
    loop, executor, state = node.loop, node.executor, node.state
    reason = loop.emergency_reason
    vision_late = loop.settings.vision_rate_hz > 0 and loop.frames is None and \
        executor.config.target_detection == "vision"
    if reason == "battery":
        stat.summary(DiagnosticStatus.ERROR, "battery emergency: landing")
    elif reason:
        stat.summary(DiagnosticStatus.WARN, "failsafe: %s" % reason)
    elif vision_late:
        stat.summary(DiagnosticStatus.WARN, "the camera stopped answering in time; not waiting for vision")
    elif state is None:
        stat.summary(DiagnosticStatus.OK, "waiting for the vehicle's first state")
    else:
        stat.summary(DiagnosticStatus.OK, flight_state_label(executor.flight_state))
    stat.add("flight state", flight_state_label(executor.flight_state))
    stat.add("mission time (s)", "%.1f" % node.now_s)
    stat.add("explored", "%.1f %%" % (100.0 * executor.exploration.fraction))
    stat.add("target found", str(executor.exploration.target_found))
    stat.add("planner decisions applied", str(loop.decisions))
    stat.add("vision ticks", str(loop.vision_ticks))
    if state is not None:
        stat.add("battery", "%.0f %%" % (100.0 * state.battery_fraction))
        stat.add("position (m)", "%.2f, %.2f, %.2f" % tuple(state.position_enu_m))
    return stat
