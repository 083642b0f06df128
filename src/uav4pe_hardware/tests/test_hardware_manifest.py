"""The reference UAV manifest and the PX4 parameter set load, and bad files give errors naming file and key."""
import pytest

from uav4pe_hardware.manifest import ManifestError, config_dir, load_manifest, load_px4_params, qgc_param_file


def test_reference_uav_manifest_matches_the_paper():
    m = load_manifest()
    assert m.fcu_url == "/dev/ttyAMA0:921600" and m.baud == 921600
    assert m.firmware_version == "1.11.3"
    assert (m.battery_cells, m.battery_capacity_mah, m.endurance_min) == (3, 4000.0, 10.0)
    assert m.battery_voltage_range_v == (10.5, 12.6)
    assert m.flying_area_m == (4.0, 4.0)
    assert m.raw["airframe"]["frame"] == "S300" and m.raw["propulsion"]["motors"]["kv"] == 1400
    assert m.raw["propulsion"]["escs"]["continuous_current_a"] == 20
    assert m.raw["autopilot"]["board"] == "mRo Pixracer R15" and m.raw["autopilot"]["px4_target"] == "px4_fmu-v4"
    assert m.raw["companion"]["board"] == "Raspberry Pi 4 model B"
    assert "OAK-D Lite" in m.raw["camera"]["model"] and m.raw["payload"][0]["model"] == "Pimoroni Enviro+"
    assert m.preflight.min_mocap_rate_hz == 30.0
    assert (config_dir() / m.parameters_file).is_file()


def test_px4_parameters_cover_offboard_and_motion_capture():
    params = load_px4_params()
    assert params["SER_TEL2_BAUD"] == 921600 and params["MAV_1_MODE"] == 2
    assert params["EKF2_AID_MASK"] == 24 and params["EKF2_HGT_MODE"] == 3
    assert params["BAT_N_CELLS"] == 3 and params["COM_OF_LOSS_T"] > 0
    text = qgc_param_file(params)
    assert "1\t1\tSER_TEL2_BAUD\t921600\t6" in text and "1\t1\tCOM_OF_LOSS_T\t0.5\t9" in text


def test_bad_manifests_name_the_file_and_key(tmp_path):
    good = (config_dir() / "reference_uav.yaml").read_text()
    cases = [
        (good.replace("  baud: 921600\n", "  baud: fast\n"), "key 'link.baud' must be a int"),
        (good.replace("  min_mocap_rate_hz: 30.0\n", "  min_mocap_rate_hz: 30.0\n  colour: 3\n"),
         "unknown key 'preflight.colour'"),
        (good.replace("  cells: 3\n", ""), "missing key 'battery.cells'"),
        (good.replace("fcu_url: /dev/ttyAMA0:921600", "fcu_url: /dev/ttyAMA0:57600"), "must end with the baud"),
        ("name: [unclosed\n", "invalid YAML"),
    ]
    for i, (text, needle) in enumerate(cases):
        path = tmp_path / ("m%d.yaml" % i)
        path.write_text(text)
        with pytest.raises(ManifestError, match=needle) as err:
            load_manifest(str(path))
        assert str(path) in str(err.value)
    bad = tmp_path / "p.yaml"
    bad.write_text("parameters:\n  COM_OF_LOSS_T: {value: fast, why: x}\n")
    with pytest.raises(ManifestError, match="parameters.COM_OF_LOSS_T.value"):
        load_px4_params(str(bad))


def test_the_camera_mount_is_the_static_transform_of_the_tf_tree():
    import numpy as np
    from uav4pe_environments import frames
    from uav4pe_environments.camera_model import mount_rotation
    from uav4pe_hardware.camera_mount_node import mount_transform
    from uav4pe_hardware.manifest import CameraMount
    mount = load_manifest().camera_mount
    assert len(mount.offset_body_m) == 3 and isinstance(mount.yaw_body_rad, float)
    tf = mount_transform(CameraMount((0.05, -0.01, -0.04), 0.5), "uav1/base_link", "uav1/camera_optical", None)
    assert (tf.header.frame_id, tf.child_frame_id) == ("uav1/base_link", "uav1/camera_optical")
    t, q = tf.transform.translation, tf.transform.rotation
    assert (t.x, t.y, t.z) == (0.05, -0.01, -0.04)
    assert np.allclose(frames.quaternion_to_matrix(q.w, q.x, q.y, q.z), mount_rotation(0.5), atol=1e-12)


def test_a_camera_mount_that_is_not_three_numbers_is_named(tmp_path):
    good = (config_dir() / "reference_uav.yaml").read_text()
    bad = tmp_path / "bad.yaml"
    bad.write_text(good.replace("offset_body_m: [0.0, 0.0, 0.0]", "offset_body_m: [0.0, 0.0]"))
    with pytest.raises(ManifestError, match="key 'camera.offset_body_m' must be \\[x, y, z\\]"):
        load_manifest(str(bad))


def test_link_ends_on_a_free_port_are_handed_over_through_a_parameter():
    from uav4pe_hardware import link_params
    link = link_params.free_link()
    port = int(link["companion"].rsplit(":", 1)[1])
    assert link == {"companion": "udpin://127.0.0.1:%d" % port, "autopilot": "udp://127.0.0.1:0@127.0.0.1:%d" % port}
    params = {"mavlink_link/companion": link["companion"]}
    assert link_params.resolve("param:mavlink_link/companion", params.__getitem__) == link["companion"]
    assert link_params.resolve("/dev/ttyAMA0:921600", params.__getitem__) == "/dev/ttyAMA0:921600"
    with pytest.raises(ValueError, match="no parameter mavlink_link/autopilot"):
        link_params.resolve("param:mavlink_link/autopilot", params.__getitem__)
