"""The emulated vehicle's PX4 parameters and the MAVLink parameter protocol as PX4 speaks it.

* PARAM_VALUE and PARAM_SET carry INT32 parameters *byte-wise*: the four bytes of the int32 travel in the float
  field (PX4's `mavlink_parameters.cpp` copies them with memcpy; MAVSDK and MAVProxy decode them that way for
  PX4). The emulator reads those four bytes from the received frame itself, so every int32, even one whose bit
  pattern is a signalling NaN, round-trips exactly.
* PARAM_REQUEST_LIST sends every parameter; PARAM_REQUEST_READ by name or index sends one; an unknown name or
  index gets no answer (PX4 v1.14 has no PARAM_ERROR).
* PARAM_SET with an unknown name: STATUSTEXT "[pm] unknown param: NAME", nothing else; with the wrong type:
  STATUSTEXT "[pm] param types mismatch param: NAME" and the value is not written (both as PX4 v1.14).
  A value outside the parameter's documented range, or a float that is not finite, is refused with a PARAM_VALUE
  carrying the unchanged value (the protocol's way to say "not written") and a STATUSTEXT naming the range. PX4
  itself writes any value of the right type; the emulator keeps its vehicle model valid instead (a BAT1_N_CELLS
  of 0 would divide by zero).
* Only messages addressed to this system and to its component (or component 0) are handled, as PX4 does.
"""
import math
import struct
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Dict, Iterator, Optional, Union

from pymavlink.dialects.v20 import common as mavlink2

INT32 = mavlink2.MAV_PARAM_TYPE_INT32     # 6
REAL32 = mavlink2.MAV_PARAM_TYPE_REAL32   # 9
TYPE_NAMES = {INT32: "INT32", REAL32: "REAL32"}

Number = Union[int, float]


@dataclass(frozen=True)
class ParamSpec:
    """One PX4 parameter: default, MAVLink type and the range of PX4's parameter metadata."""
    default: Number
    kind: int
    minimum: float
    maximum: float
    doc: str = ""


# PX4 parameters the emulator uses. Defaults are PX4 v1.14's unless the comment says why not; ranges are the
# @min/@max of PX4's parameter metadata (what QGroundControl enforces).
PX4_PARAMETERS: Dict[str, ParamSpec] = {
    "COM_OF_LOSS_T": ParamSpec(1.0, REAL32, 0.0, 60.0, "s, offboard setpoint loss timeout"),
    "COM_FAIL_ACT_T": ParamSpec(5.0, REAL32, 0.0, 25.0, "s, hold before the failsafe action"),
    "COM_DISARM_LAND": ParamSpec(2.0, REAL32, -1.0, 20.0, "s, auto-disarm after landing (< 0 disables)"),
    "COM_DISARM_PRFLT": ParamSpec(10.0, REAL32, -1.0, 20.0, "s, auto-disarm after arming without take-off"),
    "COM_LOW_BAT_ACT": ParamSpec(0, INT32, 0, 3, "0 warning, 2 land at critical, 3 land at critical"),
    "COM_RC_IN_MODE": ParamSpec(4, INT32, 0, 4, "4: no RC (offboard with a companion; PX4's default is 3)"),
    "COM_MOT_TEST_EN": ParamSpec(1, INT32, 0, 1, "1: MAV_CMD_DO_MOTOR_TEST allowed"),
    "COM_HOME_EN": ParamSpec(1, INT32, 0, 1, "1: home position set on arming, DO_SET_HOME allowed"),
    "BAT_LOW_THR": ParamSpec(0.15, REAL32, 0.12, 0.5, "low battery fraction"),
    "BAT_CRIT_THR": ParamSpec(0.07, REAL32, 0.05, 0.5, "critical battery fraction"),
    "BAT_EMERGEN_THR": ParamSpec(0.05, REAL32, 0.03, 0.5, "emergency battery fraction"),
    "BAT1_N_CELLS": ParamSpec(3, INT32, 1, 16, "cells in series"),
    "BAT1_V_EMPTY": ParamSpec(3.5, REAL32, 2.5, 4.5, "V per cell when empty"),
    "BAT1_V_CHARGED": ParamSpec(4.05, REAL32, 3.0, 5.0, "V per cell when full"),
    "BAT1_CAPACITY": ParamSpec(4000.0, REAL32, -1.0, 100000.0, "mAh"),
    "SIM_BAT_DRAIN": ParamSpec(60.0, REAL32, 1.0, 86400.0, "s to drain from full while armed (PX4 SITL)"),
    "SIM_BAT_MIN_PCT": ParamSpec(50.0, REAL32, 0.0, 100.0, "% floor of the simulated battery (PX4 SITL)"),
    "MPC_LAND_SPEED": ParamSpec(0.7, REAL32, 0.6, 4.0, "m/s descent in AUTO.LAND"),
    "MPC_TKO_SPEED": ParamSpec(1.5, REAL32, 1.0, 5.0, "m/s climb in AUTO.TAKEOFF"),
    "MPC_XY_VEL_MAX": ParamSpec(2.5, REAL32, 0.0, 20.0, "m/s (PX4: 12; the arena's limit)"),
    "MPC_XY_CRUISE": ParamSpec(5.0, REAL32, 3.0, 20.0, "m/s in AUTO modes, capped by MPC_XY_VEL_MAX"),
    "MIS_TAKEOFF_ALT": ParamSpec(2.5, REAL32, 0.0, 80.0, "m above home for a take-off without altitude"),
    "NAV_ACC_RAD": ParamSpec(10.0, REAL32, 0.05, 200.0, "m, waypoint acceptance radius when the item has none"),
    "NAV_MC_ALT_RAD": ParamSpec(0.8, REAL32, 0.05, 200.0, "m, multicopter altitude acceptance radius"),
    "RTL_RETURN_ALT": ParamSpec(1.2, REAL32, 0.0, 150.0, "m (PX4: 60; the arena's ceiling)"),
    "NAV_DLL_ACT": ParamSpec(0, INT32, 0, 6, "data link loss action"),
    "EKF2_EV_CTRL": ParamSpec(15, INT32, 0, 15, "external vision aiding bits"),
    "SYS_AUTOSTART": ParamSpec(4001, INT32, 0, 9999999, "airframe (4001: generic quadcopter)"),
    "SYS_HITL": ParamSpec(0, INT32, -1, 2, "0: SITL/real (MAVSDK reads it on connect)"),
    "MAV_SYS_ID": ParamSpec(1, INT32, 1, 250, "MAVLink system id (takes effect after a reboot)"),
}


def int32_as_float_bytes(value: int) -> bytes:
    return struct.pack("<i", int(value))


def bytewise_float(value: int) -> float:
    """The float whose four bytes are those of int32 `value` (what PX4 puts in PARAM_VALUE.param_value)."""
    return struct.unpack("<f", int32_as_float_bytes(value))[0]


def raw_param_value_bytes(message) -> bytes:
    """The four bytes of the float field that opens PARAM_SET/PARAM_VALUE's payload, from the received frame (a
    decoded float may have lost a signalling NaN's bit pattern); from the decoded value otherwise."""
    buf = message.get_msgbuf() if hasattr(message, "get_msgbuf") else None
    if buf:
        header = 10 if buf[0] == 0xFD else 6 if buf[0] == 0xFE else None
        if header is not None and len(buf) > 1:
            payload = bytes(buf[header:header + buf[1]])
            return (payload + bytes(4))[:4]      # MAVLink 2 trims trailing zero bytes of the payload
    return struct.pack("<f", message.param_value)


class BytewiseParamValue(mavlink2.MAVLink_param_value_message):
    """PARAM_VALUE whose float field carries exactly the given four bytes (an int32's, for INT32 parameters)."""

    def __init__(self, param_id: bytes, raw_value: bytes, param_type: int, param_count: int, param_index: int):
        super().__init__(param_id, struct.unpack("<f", raw_value)[0], param_type, param_count, param_index)
        self._raw_value = raw_value

    def pack(self, mav, force_mavlink1: bool = False) -> bytes:
        payload = self._raw_value + struct.pack("<HH16sB", self.param_count, self.param_index, self._param_id_raw,
                                                self.param_type)
        return self._pack(mav, self.crc_extra, payload, force_mavlink1=force_mavlink1)


class ParameterStore(Mapping):
    """name -> value (int for INT32, float for REAL32), in PX4's order (sorted by name, which is the index)."""

    def __init__(self, overrides: Optional[Dict[str, Number]] = None):
        self._values: Dict[str, Number] = {name: spec.default for name, spec in PX4_PARAMETERS.items()}
        self._names = sorted(self._values)
        for name, value in (overrides or {}).items():
            problem = self.check(name, value)
            if problem:
                raise ValueError(problem)
            self._values[name] = self._typed(name, value)

    # Mapping
    def __getitem__(self, name: str) -> Number:
        return self._values[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._names)

    def __len__(self) -> int:
        return len(self._names)

    def index(self, name: str) -> int:
        return self._names.index(name)

    def name_at(self, index: int) -> Optional[str]:
        return self._names[index] if 0 <= index < len(self._names) else None

    @staticmethod
    def _typed(name: str, value: Number) -> Number:
        return int(value) if PX4_PARAMETERS[name].kind == INT32 else float(value)

    @staticmethod
    def check(name: str, value: Number) -> Optional[str]:
        """Why `value` cannot be written to `name`, or None."""
        spec = PX4_PARAMETERS.get(name)
        if spec is None:
            return "unknown PX4 parameter %r (known: %s)" % (name, ", ".join(sorted(PX4_PARAMETERS)))
        try:
            number = float(value)
        except (TypeError, ValueError):
            return "%s: %r is not a number" % (name, value)
        if not math.isfinite(number):
            return "%s: %r is not a finite number" % (name, value)
        if spec.kind == INT32 and number != int(number):
            return "%s is an INT32 parameter, got %r" % (name, value)
        if not spec.minimum <= number <= spec.maximum:
            return "%s: %g outside %g..%g" % (name, number, spec.minimum, spec.maximum)
        return None

    def set(self, name: str, value: Number) -> Optional[str]:
        """Write `value` unless check() objects; returns the objection or None."""
        problem = self.check(name, value)
        if problem is None:
            self._values[name] = self._typed(name, value)
        return problem

    def force(self, name: str, value: Number) -> None:
        """Write without the range check (the emulator's own settings, e.g. MAV_SYS_ID from its config)."""
        self._values[name] = self._typed(name, value)

    def value_message(self, name: str) -> BytewiseParamValue:
        spec = PX4_PARAMETERS[name]
        value = self._values[name]
        raw = int32_as_float_bytes(value) if spec.kind == INT32 else struct.pack("<f", float(value))
        return BytewiseParamValue(name.encode(), raw, spec.kind, len(self._names), self.index(name))


def _text(value) -> str:
    if isinstance(value, bytes):
        value = value.decode("utf-8", "replace")
    return value.split("\x00", 1)[0]


class ParameterProtocol:
    """PARAM_REQUEST_LIST / PARAM_REQUEST_READ / PARAM_SET on a store; `out` has emit(message) and
    statustext(severity, text)."""

    def __init__(self, store: ParameterStore, out, system_id: int, component_id: int):
        self.store = store
        self.out = out
        self.system_id = system_id
        self.component_id = component_id

    def addressed_to_us(self, m) -> bool:
        return m.target_system == self.system_id and m.target_component in (self.component_id, 0)

    def on_request_list(self, m) -> None:
        if not self.addressed_to_us(m):
            return
        for name in self.store:
            self.out.emit(self.store.value_message(name))

    def on_request_read(self, m) -> None:
        if not self.addressed_to_us(m):
            return
        name = self.store.name_at(m.param_index) if m.param_index >= 0 else _text(m.param_id)
        if name in self.store:
            self.out.emit(self.store.value_message(name))

    def on_set(self, m) -> None:
        if not self.addressed_to_us(m):
            return
        name = _text(m.param_id)
        spec = PX4_PARAMETERS.get(name)
        if spec is None:
            self.out.statustext(mavlink2.MAV_SEVERITY_INFO, "[pm] unknown param: %s" % name)
            return
        if m.param_type != spec.kind:
            self.out.statustext(mavlink2.MAV_SEVERITY_INFO, "[pm] param types mismatch param: %s" % name)
            return
        raw = raw_param_value_bytes(m)
        value = struct.unpack("<i", raw)[0] if spec.kind == INT32 else struct.unpack("<f", raw)[0]
        problem = self.store.set(name, value)
        if problem:
            self.out.statustext(mavlink2.MAV_SEVERITY_WARNING, "[pm] refused %s" % problem)
        self.out.emit(self.store.value_message(name))   # the new value, or the old one when refused
