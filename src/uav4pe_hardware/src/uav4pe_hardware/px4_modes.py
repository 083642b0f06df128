"""PX4 flight modes as MAVLink carries them: HEARTBEAT.custom_mode = sub_mode << 24 | main_mode << 16.

Values from PX4's px4_custom_mode.h (the same as pymavlink's `mavutil.px4_map`); the names are the vocabulary's
(uav4pe_environments.vocabulary)."""
from typing import Tuple

from uav4pe_environments import vocabulary

MAIN_MANUAL = 1
MAIN_ALTCTL = 2
MAIN_POSCTL = 3
MAIN_AUTO = 4
MAIN_ACRO = 5
MAIN_OFFBOARD = 6
MAIN_STABILIZED = 7
MAIN_RATTITUDE = 8

SUB_AUTO_READY = 1
SUB_AUTO_TAKEOFF = 2
SUB_AUTO_LOITER = 3
SUB_AUTO_MISSION = 4
SUB_AUTO_RTL = 5
SUB_AUTO_LAND = 6

# base_mode flags (MAV_MODE_FLAG)
FLAG_CUSTOM_MODE_ENABLED = 1
FLAG_GUIDED_ENABLED = 8
FLAG_STABILIZE_ENABLED = 16
FLAG_AUTO_ENABLED = 4
FLAG_MANUAL_INPUT_ENABLED = 64
FLAG_SAFETY_ARMED = 128

MODES = {
    vocabulary.MODE_MANUAL: (MAIN_MANUAL, 0),
    vocabulary.MODE_ALTCTL: (MAIN_ALTCTL, 0),
    vocabulary.MODE_POSCTL: (MAIN_POSCTL, 0),
    vocabulary.MODE_ACRO: (MAIN_ACRO, 0),
    vocabulary.MODE_OFFBOARD: (MAIN_OFFBOARD, 0),
    vocabulary.MODE_STABILIZED: (MAIN_STABILIZED, 0),
    vocabulary.MODE_RATTITUDE: (MAIN_RATTITUDE, 0),
    vocabulary.MODE_AUTO_READY: (MAIN_AUTO, SUB_AUTO_READY),
    vocabulary.MODE_AUTO_TAKEOFF: (MAIN_AUTO, SUB_AUTO_TAKEOFF),
    vocabulary.MODE_AUTO_LOITER: (MAIN_AUTO, SUB_AUTO_LOITER),
    vocabulary.MODE_AUTO_MISSION: (MAIN_AUTO, SUB_AUTO_MISSION),
    vocabulary.MODE_AUTO_RTL: (MAIN_AUTO, SUB_AUTO_RTL),
    vocabulary.MODE_AUTO_LAND: (MAIN_AUTO, SUB_AUTO_LAND),
}
_NAMES = {value: name for name, value in MODES.items()}


def encode_custom_mode(main_mode: int, sub_mode: int = 0) -> int:
    return (int(sub_mode) << 24) | (int(main_mode) << 16)


def decode_custom_mode(custom_mode: int) -> Tuple[int, int]:
    """(main_mode, sub_mode) of a HEARTBEAT custom_mode."""
    return (int(custom_mode) >> 16) & 0xFF, (int(custom_mode) >> 24) & 0xFF


def mode_name(main_mode: int, sub_mode: int = 0) -> str:
    """The MAVROS-style name ('OFFBOARD', 'AUTO.LAND', ...) or 'UNKNOWN(main.sub)'."""
    if main_mode != MAIN_AUTO:
        sub_mode = 0
    return _NAMES.get((main_mode, sub_mode), "UNKNOWN(%d.%d)" % (main_mode, sub_mode))


def mode_from_name(name: str) -> Tuple[int, int]:
    """(main_mode, sub_mode) for a name such as 'OFFBOARD' or 'AUTO.LAND'; a clear error otherwise."""
    key = vocabulary.normalise_mode_name(name)
    if key not in MODES:
        raise ValueError("unknown PX4 mode %r (known: %s)" % (name, ", ".join(sorted(MODES))))
    return MODES[key]
