"""The workspace's one vocabulary: mission actions, flight states, map cell codes and PX4 flight-mode names.

Every other module (the POMDP model, the planner's configuration keys, the executor, the watchdog, the nodes, the
result records) imports these names from here; the message constants in ``uav4pe_msgs`` (Action.msg,
MissionState.msg) and the mode names that ``SetMode.srv`` documents are tied to them by a test
(``tests/test_vocabulary.py``), so a change in one place that is not made in the other fails the test command.

Numbering is the 2022 framework's: action ids are the original command ids, flight states its status codes.
"""
from __future__ import annotations

import enum
from typing import Tuple


class Action(enum.IntEnum):
    """Planner actions (the commands on ``uav4pe_mission_planner/command``)."""

    STAY_ON_GROUND = 0
    HOVER = 1
    EXPLORE = 2
    INSPECT = 3
    LAND = 4


class FlightState(enum.IntEnum):
    """The navigation's flight states (the POMDP's states and observations in the published formulation)."""

    LANDED = 0
    HOVERING = 1
    EXPLORING = 2
    INSPECTING = 3
    LANDING = 4


N_ACTIONS = len(Action)
N_FLIGHT_STATES = len(FlightState)

#: Short action labels of logs, summaries and the CSV's action-count columns (Stay, Hover, Explore, ...).
ACTION_LABELS: Tuple[str, ...] = ("Stay", "Hover", "Explore", "Inspect", "Land")
#: The paper's action names (Table 1 and 2 rows), as the planner's model names its actions.
ACTION_NAMES: Tuple[str, ...] = ("StayOnGround", "Hover", "Explore", "Inspect", "Land")
#: Configuration keys of the actions (reward and solver settings in the YAML configurations).
ACTION_KEYS: Tuple[str, ...] = ("stay_on_ground", "hover", "explore", "inspect", "land")
#: The paper's state names, as the planner's model names its states and observations.
FLIGHT_STATE_NAMES: Tuple[str, ...] = ("Landed", "Hovering", "Exploring", "Inspecting", "Landing")
#: Upper-case state labels of the navigation's event log and the rviz status text.
FLIGHT_STATE_LABELS: Tuple[str, ...] = tuple(state.name for state in FlightState)


def action_label(action: int) -> str:
    """'Explore' for 2; a clear error for a number that is no action."""
    if isinstance(action, bool) or not isinstance(action, int) or not 0 <= action < N_ACTIONS:
        raise ValueError("unknown action %r (expected 0..%d: %s)" % (action, N_ACTIONS - 1, ", ".join(ACTION_LABELS)))
    return ACTION_LABELS[action]


def flight_state_label(state: int) -> str:
    """'EXPLORING' for 2, or the number itself as text for a value outside the flight states (display only)."""
    return FLIGHT_STATE_LABELS[state] if 0 <= state < N_FLIGHT_STATES else str(state)


class Cell(enum.IntEnum):
    """Map cell codes (original-framework.md section 3: the 2022 map files' numbers)."""

    TARGET = 2
    UNEXPLORED = 1
    SAFE = 0
    EXPLORED = -1
    BOUNDARY = -2
    DANGEROUS = -3


class Surface(enum.IntEnum):
    """What the camera reports of the ground under the UAV (uav4pe_msgs/SurfaceObservation codes)."""

    SAFE = 0
    UNKNOWN = 1
    DANGEROUS = -3


# PX4 flight modes, spelled everywhere as PX4's commander and MAVROS print them (a dot after AUTO). The numbers
# HEARTBEAT carries for each live in uav4pe_hardware.px4_modes.
MODE_MANUAL = "MANUAL"
MODE_ALTCTL = "ALTCTL"
MODE_POSCTL = "POSCTL"
MODE_ACRO = "ACRO"
MODE_OFFBOARD = "OFFBOARD"
MODE_STABILIZED = "STABILIZED"
MODE_RATTITUDE = "RATTITUDE"
MODE_AUTO_READY = "AUTO.READY"
MODE_AUTO_TAKEOFF = "AUTO.TAKEOFF"
MODE_AUTO_LOITER = "AUTO.LOITER"
MODE_AUTO_MISSION = "AUTO.MISSION"
MODE_AUTO_RTL = "AUTO.RTL"
MODE_AUTO_LAND = "AUTO.LAND"

PX4_MODE_NAMES: Tuple[str, ...] = (MODE_MANUAL, MODE_ALTCTL, MODE_POSCTL, MODE_ACRO, MODE_OFFBOARD, MODE_STABILIZED,
                                   MODE_RATTITUDE, MODE_AUTO_READY, MODE_AUTO_TAKEOFF, MODE_AUTO_LOITER,
                                   MODE_AUTO_MISSION, MODE_AUTO_RTL, MODE_AUTO_LAND)

#: The modes the uavasr-style emulator's set_mode service (uav4pe_msgs/SetMode) accepts.
EMULATOR_MODE_NAMES: Tuple[str, ...] = PX4_MODE_NAMES


def normalise_mode_name(name: str) -> str:
    """A user's spelling of a PX4 mode ('auto_land', 'AUTO.LAND', ' offboard ') as the vocabulary spells it;
    the text unchanged (upper-cased) when it names no mode, so the caller can refuse it by name."""
    text = str(name).strip().upper()
    if text.startswith("AUTO_"):
        text = "AUTO." + text[len("AUTO_"):]
    return text
