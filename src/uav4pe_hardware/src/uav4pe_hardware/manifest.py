"""The reference UAV as data: load and validate `config/reference_uav.yaml` and `config/px4_params.yaml`.

Errors name the file, the key and what was expected (`ManifestError`)."""
import dataclasses
import pathlib
from typing import Any, Dict, Optional, Tuple

import yaml

from uav4pe_environments import resources


class ManifestError(ValueError):
    """A hardware manifest or parameter file that cannot be used."""


def config_dir() -> pathlib.Path:
    """The package's config folder in its catkin share folder (the source package in devel, share/ installed)."""
    return resources.find("uav4pe_hardware", "config")


@dataclasses.dataclass(frozen=True)
class PreflightThresholds:
    min_battery_fraction: float = 0.6
    min_mocap_rate_hz: float = 30.0
    max_mocap_age_s: float = 0.2
    start_cell_tolerance_m: float = 0.125
    max_start_height_m: float = 0.3
    max_estimate_to_mocap_m: float = 0.15
    sample_s: float = 2.0


@dataclasses.dataclass(frozen=True)
class CameraMount:
    """The downward camera on the body: its optical centre in base_link (FLU, metres) and the turn of the image top
    from the body's forward direction about the vertical axis (radians); the base_link -> camera_optical
    transform."""

    offset_body_m: Tuple[float, float, float] = (0.0, 0.0, 0.0)
    yaw_body_rad: float = 0.0


@dataclasses.dataclass(frozen=True)
class HardwareManifest:
    name: str
    fcu_url: str
    baud: int
    firmware_version: str
    battery_cells: int
    battery_capacity_mah: float
    battery_voltage_range_v: Tuple[float, float]
    endurance_min: float
    mocap_pose_topic: str
    flying_area_m: Tuple[float, float]
    preflight: PreflightThresholds
    parameters_file: str
    camera_mount: CameraMount
    raw: Dict[str, Any]


_REQUIRED = {
    "name": str,
    "airframe": {"frame": str, "type": str, "max_takeoff_mass_kg": float},
    "propulsion": {"motors": {"count": int, "kv": int}, "escs": {"count": int, "continuous_current_a": float}},
    "autopilot": {"board": str, "px4_target": str, "firmware": str, "firmware_version": str, "parameters": str},
    "companion": {"board": str, "os": str, "ros": str},
    "camera": {"model": str, "offset_body_m": list, "yaw_body_rad": float},
    "payload": list,
    "battery": {"chemistry": str, "cells": int, "capacity_mah": float, "voltage_range_v": list,
                "endurance_min": float},
    "link": {"companion_device": str, "autopilot_port": str, "baud": int, "protocol": str, "fcu_url": str},
    "localisation": {"system": str, "pose_topic": str, "min_pose_rate_hz": float, "flying_area_m": list},
    "preflight": dict,
}


def _read_yaml(path: pathlib.Path) -> Any:
    try:
        with open(path) as handle:
            return yaml.safe_load(handle)
    except OSError as exc:
        raise ManifestError("%s: cannot read: %s" % (path, exc.strerror)) from None
    except UnicodeDecodeError:
        raise ManifestError("%s: not a manifest (not UTF-8 text)" % path) from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = ":%d" % (mark.line + 1) if mark is not None else ""
        raise ManifestError("%s%s: invalid YAML: %s" % (path, where, getattr(exc, "problem", exc))) from None


def _check(data: Any, schema: Any, path: pathlib.Path, key: str) -> None:
    if isinstance(schema, dict):
        if not isinstance(data, dict):
            raise ManifestError("%s: key '%s' must be a mapping" % (path, key or "<top>"))
        for name, sub in schema.items():
            full = "%s.%s" % (key, name) if key else name
            if name not in data:
                raise ManifestError("%s: missing key '%s'" % (path, full))
            _check(data[name], sub, path, full)
        return
    if schema is float:
        ok = isinstance(data, (int, float)) and not isinstance(data, bool)
    elif schema is int:
        ok = isinstance(data, int) and not isinstance(data, bool)
    else:
        ok = isinstance(data, schema)
    if not ok:
        raise ManifestError("%s: key '%s' must be a %s, got %r" % (path, key, schema.__name__, data))


def load_manifest(path: Optional[str] = None) -> HardwareManifest:
    """Load the reference UAV manifest (default: the package's config/reference_uav.yaml)."""
    path = pathlib.Path(path) if path else config_dir() / "reference_uav.yaml"
    data = _read_yaml(path)
    _check(data, _REQUIRED, path, "")
    known = {f.name for f in dataclasses.fields(PreflightThresholds)}
    for name, value in data["preflight"].items():
        if name not in known:
            raise ManifestError("%s: unknown key 'preflight.%s' (known: %s)" % (path, name, ", ".join(sorted(known))))
        if isinstance(value, bool) or not isinstance(value, (int, float)) or value < 0:
            raise ManifestError("%s: key 'preflight.%s' must be a number >= 0, got %r" % (path, name, value))
    battery = data["battery"]
    if len(battery["voltage_range_v"]) != 2 or not battery["voltage_range_v"][0] < battery["voltage_range_v"][1]:
        raise ManifestError("%s: key 'battery.voltage_range_v' must be [low, high] with low < high" % path)
    if data["link"]["fcu_url"].rsplit(":", 1)[-1] != str(data["link"]["baud"]):
        raise ManifestError("%s: key 'link.fcu_url' must end with the baud rate of 'link.baud' (%d)"
                            % (path, data["link"]["baud"]))
    offset = data["camera"]["offset_body_m"]
    if len(offset) != 3 or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in offset):
        raise ManifestError("%s: key 'camera.offset_body_m' must be [x, y, z] in metres (body axes)" % path)
    area = data["localisation"]["flying_area_m"]
    if len(area) != 2 or min(area) <= 0:
        raise ManifestError("%s: key 'localisation.flying_area_m' must be [x_m, y_m], both > 0" % path)
    return HardwareManifest(
        name=data["name"], fcu_url=data["link"]["fcu_url"], baud=data["link"]["baud"],
        firmware_version=str(data["autopilot"]["firmware_version"]), battery_cells=battery["cells"],
        battery_capacity_mah=float(battery["capacity_mah"]),
        battery_voltage_range_v=tuple(float(v) for v in battery["voltage_range_v"]),
        endurance_min=float(battery["endurance_min"]), mocap_pose_topic=data["localisation"]["pose_topic"],
        flying_area_m=tuple(float(v) for v in area),
        preflight=PreflightThresholds(**{k: float(v) for k, v in data["preflight"].items()}),
        parameters_file=data["autopilot"]["parameters"],
        camera_mount=CameraMount(tuple(float(v) for v in offset), float(data["camera"]["yaw_body_rad"])), raw=data)


def load_px4_params(path: Optional[str] = None) -> Dict[str, float]:
    """The documented PX4 parameter set as {name: value} (default: config/px4_params.yaml)."""
    path = pathlib.Path(path) if path else config_dir() / "px4_params.yaml"
    data = _read_yaml(path)
    if not isinstance(data, dict) or not isinstance(data.get("parameters"), dict):
        raise ManifestError("%s: expected a mapping with key 'parameters'" % path)
    params = {}
    for name, entry in data["parameters"].items():
        if not isinstance(name, str) or not name.isupper() or len(name) > 16:
            raise ManifestError("%s: parameter name %r must be upper case, at most 16 characters" % (path, name))
        if not isinstance(entry, dict) or "value" not in entry or "why" not in entry:
            raise ManifestError("%s: key 'parameters.%s' needs 'value' and 'why'" % (path, name))
        value = entry["value"]
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ManifestError("%s: key 'parameters.%s.value' must be a number, got %r" % (path, name, value))
        params[name] = value
    return params


def qgc_param_file(params: Dict[str, float], system_id: int = 1, component_id: int = 1) -> str:
    """The parameters as a QGroundControl parameter file (tab separated; type 6 = INT32, 9 = REAL32)."""
    lines = ["# Vehicle-Id\tComponent-Id\tName\tValue\tType"]
    for name in sorted(params):
        value = params[name]
        kind = 6 if isinstance(value, int) else 9
        lines.append("%d\t%d\t%s\t%s\t%d" % (system_id, component_id, name, value, kind))
    return "\n".join(lines) + "\n"
