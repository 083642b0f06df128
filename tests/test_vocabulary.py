"""The vocabulary module is the one source of action, flight-state, cell and PX4 mode names: the message
constants, the services' documented mode names and the modules that used to keep their own copies agree with it."""
import re

import pytest
from uav4pe_environments import resources
from uav4pe_environments import vocabulary as V


def _msg_text(name):
    return resources.find("uav4pe_msgs", name).read_text()


def test_action_message_constants_are_the_vocabulary():
    from uav4pe_msgs.msg import Action
    assert {a.name: int(a) for a in V.Action} == {a.name: getattr(Action, a.name) for a in V.Action}
    sizes = {field: int(size) for size, field in re.findall(r"^\w+\[(\d+)\]\s+(\w+)", _msg_text("msg/Action.msg"), re.M)}
    assert sizes == {"root_values": V.N_ACTIONS, "root_visits": V.N_ACTIONS, "belief": V.N_FLIGHT_STATES}


def test_mission_state_constants_are_the_vocabulary():
    from uav4pe_msgs.msg import MissionState
    assert {s.name: int(s) for s in V.FlightState} == {s.name: getattr(MissionState, s.name) for s in V.FlightState}


def test_map_and_surface_constants_are_the_vocabulary():
    from uav4pe_msgs.msg import Map, SurfaceObservation
    for cell in V.Cell:
        assert getattr(Map, cell.name) == int(cell), cell.name
    for surface in V.Surface:
        assert getattr(SurfaceObservation, surface.name) == int(surface), surface.name


def test_set_mode_documents_only_modes_the_emulator_accepts():
    from uav4pe_environments.dynamics import UavasrDynamics
    text = _msg_text("srv/SetMode.srv")
    documented = re.findall(r'"([A-Z.]+)"', text.split("---")[0])
    assert documented, "SetMode.srv documents no mode names"
    dynamics = UavasrDynamics()
    for name in documented:
        assert name in V.PX4_MODE_NAMES, "SetMode.srv documents %r, which is no vocabulary mode" % name
        assert dynamics.set_mode(name) and dynamics.mode == name


def test_vehicle_status_documents_vocabulary_spelling():
    documented = re.findall(r'"([A-Z_.]+)"', _msg_text("msg/VehicleStatus.msg"))
    assert documented and all(name in V.PX4_MODE_NAMES for name in documented), documented


def test_px4_mode_numbers_cover_exactly_the_vocabulary():
    from uav4pe_hardware import px4_modes
    assert set(px4_modes.MODES) == set(V.PX4_MODE_NAMES)
    for name in V.PX4_MODE_NAMES:
        main, sub = px4_modes.mode_from_name(name)
        assert px4_modes.mode_name(main, sub) == name
    assert px4_modes.mode_from_name("auto_land") == px4_modes.MODES[V.MODE_AUTO_LAND]
    with pytest.raises(ValueError, match="unknown PX4 mode"):
        px4_modes.mode_from_name("HOLD")


def test_planner_model_and_config_use_the_vocabulary():
    from uav4pe_mission_planner import config, uav4pe_model
    assert uav4pe_model.Action is V.Action and uav4pe_model.FlightState is V.FlightState
    assert uav4pe_model.STATE_NAMES == V.FLIGHT_STATE_NAMES and uav4pe_model.ACTION_NAMES == V.ACTION_NAMES
    assert config.ACTION_KEYS is V.ACTION_KEYS


def test_labels_and_errors():
    assert V.action_label(2) == "Explore" and V.flight_state_label(4) == "LANDING"
    assert V.flight_state_label(9) == "9"
    for bad in (5, -1, True, 2.0):
        with pytest.raises(ValueError, match="unknown action"):
            V.action_label(bad)
    assert V.normalise_mode_name(" auto_land ") == "AUTO.LAND" and V.normalise_mode_name("hold") == "HOLD"
