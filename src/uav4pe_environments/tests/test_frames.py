"""ENU <-> NED conversions checked against explicit rotation matrices."""
import math

import numpy as np
import pytest

from uav4pe_environments import frames


def _rz(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _ry(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _rx(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _euler_matrix(roll, pitch, yaw):
    return _rz(yaw) @ _ry(pitch) @ _rx(roll)


R_NED_ENU = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
R_FLU_FRD = np.diag([1.0, -1.0, -1.0])


def test_position_east_becomes_north_east_and_up_becomes_negative_down():
    assert frames.enu_to_ned(1.0, 2.0, 3.0) == (2.0, 1.0, -3.0)
    assert frames.ned_to_enu(2.0, 1.0, -3.0) == (1.0, 2.0, 3.0)
    vec = np.array([0.3, -1.7, 2.2])
    assert np.allclose(frames.enu_to_ned(*vec), R_NED_ENU @ vec)


def test_yaw_facing_east_in_enu_is_ninety_degrees_in_ned():
    assert frames.yaw_enu_to_ned(0.0) == pytest.approx(math.pi / 2)
    assert frames.yaw_enu_to_ned(math.pi / 2) == pytest.approx(0.0)  # north
    assert frames.yaw_ned_to_enu(math.pi) == pytest.approx(-math.pi / 2)  # south
    for yaw in np.linspace(-3.1, 3.1, 13):
        assert frames.yaw_ned_to_enu(frames.yaw_enu_to_ned(yaw)) == pytest.approx(yaw)


@pytest.mark.parametrize("roll,pitch,yaw", [(0.0, 0.0, 0.0), (0.1, -0.2, 0.3), (-0.4, 0.5, 2.9), (0.7, 0.3, -2.0)])
def test_attitude_conversion_matches_rotation_matrices(roll, pitch, yaw):
    expected = R_NED_ENU @ _euler_matrix(roll, pitch, yaw) @ R_FLU_FRD
    got = _euler_matrix(*frames.euler_flu_enu_to_frd_ned(roll, pitch, yaw))
    assert np.allclose(got, expected, atol=1e-12)
    back = frames.euler_frd_ned_to_flu_enu(*frames.euler_flu_enu_to_frd_ned(roll, pitch, yaw))
    assert np.allclose(_euler_matrix(*back), _euler_matrix(roll, pitch, yaw), atol=1e-12)


def test_quaternion_round_trip_and_zero_quaternion_error():
    q = frames.euler_to_quaternion(0.2, -0.3, 1.1)
    assert frames.quaternion_to_euler(*q) == pytest.approx((0.2, -0.3, 1.1))
    with pytest.raises(ValueError, match="zero quaternion"):
        frames.quaternion_to_euler(0.0, 0.0, 0.0, 0.0)


def test_wrap_angle_range():
    assert frames.wrap_angle_rad(math.pi) == pytest.approx(math.pi)
    assert frames.wrap_angle_rad(-math.pi) == pytest.approx(math.pi)
    assert frames.wrap_angle_rad(3 * math.pi / 2) == pytest.approx(-math.pi / 2)


@pytest.mark.parametrize("roll,pitch,yaw", [(0.0, 0.0, 0.0), (0.1, -0.2, 0.3), (-0.4, 0.5, 2.9), (3.0, 0.1, -3.1)])
def test_quaternion_and_matrix_agree_with_the_euler_rotation(roll, pitch, yaw):
    q = frames.euler_to_quaternion(roll, pitch, yaw)
    matrix = np.array(frames.quaternion_to_matrix(*q))
    assert np.allclose(matrix, _euler_matrix(roll, pitch, yaw), atol=1e-12)
    back = frames.matrix_to_quaternion(matrix)
    assert back[0] >= 0.0 and np.allclose(np.array(frames.quaternion_to_matrix(*back)), matrix, atol=1e-12)
    assert np.allclose(np.abs(back), np.abs(q), atol=1e-12)   # the same rotation (q and -q)


def test_yaw_quaternions_and_the_camera_mount_rotation():
    from uav4pe_environments.camera_model import R_BODY_CAMERA, mount_rotation, mount_yaw
    assert frames.yaw_to_quaternion(math.pi / 2) == pytest.approx((math.sqrt(0.5), 0.0, 0.0, math.sqrt(0.5)))
    assert frames.quaternion_to_yaw(*frames.yaw_to_quaternion(-2.5)) == pytest.approx(-2.5)
    assert frames.quaternion_to_yaw(0.0, 0.0, 0.0, 0.0) == 0.0      # an orientation never set
    # the downward camera (OpenCV optical axes) as a quaternion and back, at any yaw of the mount
    for yaw in (0.0, 0.4, math.pi / 2, -3.0):
        q = frames.matrix_to_quaternion(mount_rotation(yaw))
        assert mount_yaw(np.array(frames.quaternion_to_matrix(*q))) == pytest.approx(yaw)
    assert np.allclose(mount_rotation(0.0), R_BODY_CAMERA)
