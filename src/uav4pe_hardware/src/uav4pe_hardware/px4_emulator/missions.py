"""The MAVLink mission protocol as PX4 v1.14's `mavlink_mission.cpp` speaks it, and the mission's progress.

Upload: MISSION_COUNT (count 0 clears the list and is ACCEPTED; more than the list holds is NO_SPACE) starts a
transfer with that sender; the emulator asks for each item with MISSION_REQUEST_INT (MISSION_REQUEST once the
partner has sent a float MISSION_ITEM), re-asks every 250 ms and gives up after 5 s without an answer
("Operation timeout"); items with another sequence number are ignored; an item PX4 cannot fly is refused with
MISSION_ACK UNSUPPORTED (command), UNSUPPORTED_FRAME, INVALID_PARAM5_X/6_Y (latitude, longitude) or
INVALID_PARAM7 (altitude) and ends the transfer; after the last item MISSION_ACK ACCEPTED replaces the stored
list. A second MISSION_COUNT during a transfer is refused with MISSION_ACK ERROR. Download: MISSION_REQUEST_LIST
-> MISSION_COUNT, MISSION_REQUEST_INT / MISSION_REQUEST -> MISSION_ITEM_INT / MISSION_ITEM. MISSION_CLEAR_ALL,
MISSION_SET_CURRENT and MAV_CMD_DO_SET_MISSION_CURRENT work on the stored mission. Mission, geofence and rally
lists are kept apart (mission_type); geofence and rally points are stored and downloadable, not enforced.

Progress: MISSION_CURRENT (seq, total, mission_state, mission_mode) on every change and at 1 Hz, and
MISSION_ITEM_REACHED for each item reached, repeated with the 1 Hz MISSION_CURRENT up to 10 times (PX4's rule).
Only messages addressed to this system and to component 1, 0 (all) or 190 (mission planner) are handled.
"""
import math
from dataclasses import dataclass
from typing import Dict, List, Optional

from pymavlink.dialects.v20 import common as mavlink2

from uav4pe_environments import vocabulary as V

from .geodesy import valid_lat_lon
from .modes import (DO_CHANGE_SPEED, GLOBAL_AMSL_FRAMES, GLOBAL_RELATIVE_FRAMES, NAV_DELAY, NAV_LAND,
                    NAV_RETURN_TO_LAUNCH, NAV_TAKEOFF, POSITION_COMMANDS)

MISSION, FENCE, RALLY, ALL_TYPES = (mavlink2.MAV_MISSION_TYPE_MISSION, mavlink2.MAV_MISSION_TYPE_FENCE,
                                    mavlink2.MAV_MISSION_TYPE_RALLY, mavlink2.MAV_MISSION_TYPE_ALL)
CAPACITY = {MISSION: 500, FENCE: 64, RALLY: 8}
RETRY_S = 0.25
TIMEOUT_S = 5.0
MISSION_PLANNER_COMPONENT = 190

NAV_COMMANDS = POSITION_COMMANDS + (NAV_TAKEOFF, NAV_LAND, NAV_RETURN_TO_LAUNCH, NAV_DELAY)
# DO items PX4 accepts in a mission that change nothing on this vehicle (no camera, gimbal, servo or ROI)
NEUTRAL_DO_COMMANDS = (mavlink2.MAV_CMD_DO_SET_ROI, mavlink2.MAV_CMD_DO_SET_ROI_LOCATION,
                       mavlink2.MAV_CMD_DO_SET_ROI_NONE, mavlink2.MAV_CMD_DO_SET_ROI_WPNEXT_OFFSET,
                       mavlink2.MAV_CMD_DO_GIMBAL_MANAGER_PITCHYAW, mavlink2.MAV_CMD_DO_GIMBAL_MANAGER_CONFIGURE,
                       mavlink2.MAV_CMD_IMAGE_START_CAPTURE, mavlink2.MAV_CMD_IMAGE_STOP_CAPTURE,
                       mavlink2.MAV_CMD_VIDEO_START_CAPTURE, mavlink2.MAV_CMD_VIDEO_STOP_CAPTURE,
                       mavlink2.MAV_CMD_DO_SET_CAM_TRIGG_DIST, mavlink2.MAV_CMD_DO_DIGICAM_CONTROL,
                       mavlink2.MAV_CMD_DO_MOUNT_CONTROL, mavlink2.MAV_CMD_DO_SET_SERVO)
FENCE_COMMANDS = (mavlink2.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION,
                  mavlink2.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION,
                  mavlink2.MAV_CMD_NAV_FENCE_CIRCLE_INCLUSION, mavlink2.MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION)
RALLY_COMMANDS = (mavlink2.MAV_CMD_NAV_RALLY_POINT,)
GLOBAL_FRAMES = GLOBAL_AMSL_FRAMES + GLOBAL_RELATIVE_FRAMES


@dataclass(frozen=True)
class MissionItem:
    """One stored item as received; x and y are degrees in the global frames (MISSION_ITEM_INT carries them in
    1e-7 degrees), the raw values otherwise."""
    seq: int
    frame: int
    command: int
    autocontinue: int
    param1: float
    param2: float
    param3: float
    param4: float
    x: float
    y: float
    z: float
    mission_type: int

    @property
    def lat_deg(self) -> float:
        return self.x

    @property
    def lon_deg(self) -> float:
        return self.y

    @property
    def has_position(self) -> bool:
        return (self.frame in GLOBAL_FRAMES and valid_lat_lon(self.x, self.y)
                and not (self.x == 0.0 and self.y == 0.0))


def _item_problem(m, mission_type: int, lat_deg: float, lon_deg: float) -> Optional[int]:
    """The MAV_MISSION_RESULT that refuses this item, or None."""
    command, frame = m.command, m.frame
    allowed = {MISSION: NAV_COMMANDS + (DO_CHANGE_SPEED,) + NEUTRAL_DO_COMMANDS, FENCE: FENCE_COMMANDS,
               RALLY: RALLY_COMMANDS}[mission_type]
    if command not in allowed:
        return mavlink2.MAV_MISSION_UNSUPPORTED
    positional = command in NAV_COMMANDS + FENCE_COMMANDS + RALLY_COMMANDS and command != NAV_DELAY
    if positional:
        if frame not in GLOBAL_FRAMES and not (command == NAV_RETURN_TO_LAUNCH and frame == mavlink2.MAV_FRAME_MISSION):
            return mavlink2.MAV_MISSION_UNSUPPORTED_FRAME
    elif frame not in (mavlink2.MAV_FRAME_MISSION,) + GLOBAL_FRAMES:
        return mavlink2.MAV_MISSION_UNSUPPORTED_FRAME
    if positional and command not in (NAV_RETURN_TO_LAUNCH, NAV_TAKEOFF, NAV_LAND):
        if not (math.isfinite(lat_deg) and -90.0 <= lat_deg <= 90.0):
            return mavlink2.MAV_MISSION_INVALID_PARAM5_X
        if not (math.isfinite(lon_deg) and -180.0 <= lon_deg <= 180.0):
            return mavlink2.MAV_MISSION_INVALID_PARAM6_Y
        if not math.isfinite(m.z):
            return mavlink2.MAV_MISSION_INVALID_PARAM7
    if command == NAV_TAKEOFF and not math.isfinite(m.z):
        return mavlink2.MAV_MISSION_INVALID_PARAM7
    return None


class Missions:
    """The stored lists, the transfer state machine and the progress of the mission in flight; `out` has
    emit(message), statustext(severity, text) and `mode` (the current PX4 mode name)."""

    def __init__(self, out, system_id: int, component_id: int):
        self.out = out
        self.system_id = system_id
        self.component_id = component_id
        self.lists: Dict[int, List[MissionItem]] = {MISSION: [], FENCE: [], RALLY: []}
        self.current_seq = 0
        self.complete = False
        self.started = False
        self._reached = -1
        self._reached_repeats = 0
        self._next_report_s = 0.0
        self._transfer: Optional[dict] = None
        self._int_mode = True
        self._last_current_sent = None

    @property
    def items(self) -> List[MissionItem]:
        return self.lists[MISSION]

    def addressed_to_us(self, m) -> bool:
        return (m.target_system == self.system_id
                and m.target_component in (self.component_id, 0, MISSION_PLANNER_COMPONENT))

    def _ack(self, system: int, component: int, result: int, mission_type: int) -> None:
        self.out.emit(mavlink2.MAVLink_mission_ack_message(system, component, result, mission_type))

    def _request(self, now: float) -> None:
        t = self._transfer
        cls = (mavlink2.MAVLink_mission_request_int_message if self._int_mode
               else mavlink2.MAVLink_mission_request_message)
        self.out.emit(cls(t["system"], t["component"], t["next"], t["type"]))
        t["asked_s"] = now

    # ------------------------------------------------------------------ upload
    def on_count(self, m, now: float) -> None:
        if not self.addressed_to_us(m):
            return
        mission_type = getattr(m, "mission_type", MISSION)
        system, component = m.get_srcSystem(), m.get_srcComponent()
        if mission_type not in CAPACITY:
            self._ack(system, component, mavlink2.MAV_MISSION_UNSUPPORTED, mission_type)
            return
        t = self._transfer
        if t is not None:
            if (system, component, mission_type) == (t["system"], t["component"], t["type"]) and t["next"] == 0:
                t["last_heard_s"] = now
                self._request(now)    # our first MISSION_REQUEST was lost: ask again
            else:
                self.out.statustext(mavlink2.MAV_SEVERITY_CRITICAL, "WPM: REJ. CMD: Busy")
                self._ack(system, component, mavlink2.MAV_MISSION_ERROR, mission_type)
            return
        if m.count > CAPACITY[mission_type]:
            self._ack(system, component, mavlink2.MAV_MISSION_NO_SPACE, mission_type)
            return
        if m.count == 0:
            self._replace(mission_type, [], 0)
            self._ack(system, component, mavlink2.MAV_MISSION_ACCEPTED, mission_type)
            return
        self._transfer = {"system": system, "component": component, "type": mission_type, "count": m.count,
                          "next": 0, "items": [], "current": -1, "last_heard_s": now, "asked_s": now}
        self._request(now)

    def on_item(self, m, now: float, is_int: bool) -> None:
        if not self.addressed_to_us(m):
            return
        t = self._transfer
        mission_type = getattr(m, "mission_type", MISSION)
        if t is None or mission_type != t["type"]:
            return
        if m.seq != t["next"]:
            return   # PX4 ignores it and asks again on its retry timer
        if not is_int:
            self._int_mode = False
        t["last_heard_s"] = now
        if is_int and m.frame in GLOBAL_FRAMES:
            lat, lon = m.x / 1e7, m.y / 1e7
        else:
            lat, lon = float(m.x), float(m.y)
        problem = _item_problem(m, mission_type, lat, lon)
        if problem is not None:
            self._transfer = None
            self._ack(t["system"], t["component"], problem, mission_type)
            return
        t["items"].append(MissionItem(m.seq, m.frame, m.command, m.autocontinue, m.param1, m.param2, m.param3,
                                      m.param4, lat, lon, m.z, mission_type))
        if m.current:
            t["current"] = m.seq
        t["next"] += 1
        if t["next"] < t["count"]:
            self._request(now)
            return
        self._transfer = None
        self._replace(mission_type, t["items"], max(0, t["current"]))
        self._ack(t["system"], t["component"], mavlink2.MAV_MISSION_ACCEPTED, mission_type)

    def _replace(self, mission_type: int, items: List[MissionItem], current: int) -> None:
        self.lists[mission_type] = list(items)
        if mission_type == MISSION:
            self.current_seq = min(current, max(0, len(items) - 1))
            self.complete = False
            self.started = False
            self._reached = -1
            self._reached_repeats = 0
            self.out.mission_replaced()
            self._send_current()

    # ------------------------------------------------------------------ download
    def on_request_list(self, m, now: float) -> None:
        if not self.addressed_to_us(m):
            return
        mission_type = getattr(m, "mission_type", MISSION)
        count = len(self.lists.get(mission_type, []))
        self.out.emit(mavlink2.MAVLink_mission_count_message(m.get_srcSystem(), m.get_srcComponent(), count,
                                                             mission_type))

    def on_request(self, m, now: float, is_int: bool) -> None:
        if not self.addressed_to_us(m):
            return
        mission_type = getattr(m, "mission_type", MISSION)
        items = self.lists.get(mission_type, [])
        if not 0 <= m.seq < len(items):
            self._ack(m.get_srcSystem(), m.get_srcComponent(), mavlink2.MAV_MISSION_INVALID_SEQUENCE, mission_type)
            return
        it = items[m.seq]
        current = int(mission_type == MISSION and it.seq == self.current_seq)
        if is_int:
            def wire(value):
                if not math.isfinite(value):
                    return 0
                scaled = value * 1e7 if it.frame in GLOBAL_FRAMES else value
                return int(max(-2 ** 31, min(2 ** 31 - 1, round(scaled))))
            message = mavlink2.MAVLink_mission_item_int_message(
                m.get_srcSystem(), m.get_srcComponent(), it.seq, it.frame, it.command, current, it.autocontinue,
                it.param1, it.param2, it.param3, it.param4, wire(it.x), wire(it.y), it.z, mission_type)
        else:
            message = mavlink2.MAVLink_mission_item_message(
                m.get_srcSystem(), m.get_srcComponent(), it.seq, it.frame, it.command, current, it.autocontinue,
                it.param1, it.param2, it.param3, it.param4, it.x, it.y, it.z, mission_type)
        self.out.emit(message)

    def on_ack(self, m, now: float) -> None:
        """The end of a download; nothing to do (PX4 goes back to idle)."""

    def on_clear_all(self, m, now: float) -> None:
        if not self.addressed_to_us(m):
            return
        mission_type = getattr(m, "mission_type", MISSION)
        for kind in (CAPACITY if mission_type == ALL_TYPES else (mission_type,)):
            if kind in CAPACITY:
                self._replace(kind, [], 0)
        self._ack(m.get_srcSystem(), m.get_srcComponent(), mavlink2.MAV_MISSION_ACCEPTED, mission_type)

    def on_set_current(self, m, now: float) -> None:
        if self.addressed_to_us(m):
            self.set_current(m.seq)

    def set_current(self, seq: int) -> bool:
        if not 0 <= seq < len(self.items):
            return False
        self.current_seq = seq
        self.complete = False
        self.out.mission_replaced()
        self._send_current()
        return True

    # ------------------------------------------------------------------ progress
    def mission_state(self) -> int:
        if not self.items:
            return mavlink2.MISSION_STATE_NO_MISSION
        if self.complete:
            return mavlink2.MISSION_STATE_COMPLETE
        if not self.started:
            return mavlink2.MISSION_STATE_NOT_STARTED
        return mavlink2.MISSION_STATE_ACTIVE if self.out.mode == V.MODE_AUTO_MISSION else mavlink2.MISSION_STATE_PAUSED

    def current_message(self):
        mode = 1 if self.out.mode == V.MODE_AUTO_MISSION else 2
        return mavlink2.MAVLink_mission_current_message(self.current_seq, len(self.items), self.mission_state(), mode)

    def _send_current(self) -> None:
        message = self.current_message()
        self._last_current_sent = (message.seq, message.total, message.mission_state, message.mission_mode)
        self.out.emit(message)

    def item_reached(self, seq: int) -> None:
        self.started = True
        self._reached = seq
        self._reached_repeats = 0
        self.out.emit(mavlink2.MAVLink_mission_item_reached_message(seq))

    def advance(self) -> bool:
        """Make the next item current; False when the mission has ended (it stays on the last item)."""
        if self.current_seq + 1 < len(self.items):
            self.current_seq += 1
            self._send_current()
            return True
        self.finish()
        return False

    def finish(self) -> None:
        if not self.complete:
            self.complete = True
            self.out.statustext(mavlink2.MAV_SEVERITY_INFO, "Mission finished")
            self._send_current()

    def on_disarmed(self) -> None:
        """PX4 rewinds a finished mission once the vehicle has landed and disarmed."""
        if self.complete and self.items:
            self.current_seq = 0
            self.complete = False
            self.started = False
            self._send_current()

    def tick(self, now: float) -> None:
        """Retries and timeouts of a transfer, and the 1 Hz progress report."""
        t = self._transfer
        if t is not None:
            if now - t["last_heard_s"] > TIMEOUT_S:
                self._transfer = None
                self.out.statustext(mavlink2.MAV_SEVERITY_CRITICAL, "Operation timeout")
            elif now - t["asked_s"] > RETRY_S:
                self._request(now)
        message = self.current_message()
        state = (message.seq, message.total, message.mission_state, message.mission_mode)
        if state != self._last_current_sent:
            self._send_current()
        if now >= self._next_report_s:
            self._next_report_s = now + 1.0
            self._send_current()
            if self._reached >= 0 and self._reached_repeats < 10:
                self._reached_repeats += 1
                self.out.emit(mavlink2.MAVLink_mission_item_reached_message(self._reached))
