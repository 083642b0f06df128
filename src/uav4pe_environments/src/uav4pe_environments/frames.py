"""The one place where ROS frames (ENU world, FLU body) and PX4 frames (NED world, FRD body) are converted, and the
one module of quaternion arithmetic (quaternions as (w, x, y, z) tuples; ``ros_frames`` puts them into messages).

ROS (REP 103) uses x east, y north, z up for the world and x forward, y left, z up for the body; PX4 and MAVLink use
x north, y east, z down and x forward, y right, z down. The world rotation is R_ned_enu = Rz(pi/2) Rx(pi) and the
body rotation is R_flu_frd = Rx(pi), so for an attitude given as Z-Y-X Euler angles:

    roll_frd = roll_flu,  pitch_frd = -pitch_flu,  yaw_ned = pi/2 - yaw_enu

which is exact (tested against rotation matrices). Yaw angles are wrapped to (-pi, pi].
"""
import math
from typing import Sequence, Tuple

Vector3 = Tuple[float, float, float]
Quaternion = Tuple[float, float, float, float]  # (w, x, y, z)


def wrap_angle_rad(angle_rad: float) -> float:
    """The angle wrapped to (-pi, pi]."""
    wrapped = math.fmod(angle_rad + math.pi, 2.0 * math.pi)
    if wrapped <= 0.0:
        wrapped += 2.0 * math.pi
    return wrapped - math.pi


def enu_to_ned(x_east: float, y_north: float, z_up: float) -> Vector3:
    """A position or velocity in ENU to NED (the map is its own inverse)."""
    return (float(y_north), float(x_east), -float(z_up))


def ned_to_enu(x_north: float, y_east: float, z_down: float) -> Vector3:
    """A position or velocity in NED to ENU."""
    return (float(y_east), float(x_north), -float(z_down))


def yaw_enu_to_ned(yaw_enu_rad: float) -> float:
    """Heading about ENU z (0 = east, counter-clockwise) to heading about NED z (0 = north, clockwise)."""
    return wrap_angle_rad(math.pi / 2.0 - yaw_enu_rad)


def yaw_ned_to_enu(yaw_ned_rad: float) -> float:
    """Heading about NED z to heading about ENU z (the map is its own inverse)."""
    return wrap_angle_rad(math.pi / 2.0 - yaw_ned_rad)


def euler_flu_enu_to_frd_ned(roll_rad: float, pitch_rad: float, yaw_rad: float) -> Vector3:
    """Z-Y-X Euler angles of a FLU body in the ENU world to those of the FRD body in the NED world."""
    return (wrap_angle_rad(roll_rad), -pitch_rad, yaw_enu_to_ned(yaw_rad))


def euler_frd_ned_to_flu_enu(roll_rad: float, pitch_rad: float, yaw_rad: float) -> Vector3:
    """Z-Y-X Euler angles of a FRD body in the NED world to those of the FLU body in the ENU world."""
    return (wrap_angle_rad(roll_rad), -pitch_rad, yaw_ned_to_enu(yaw_rad))


def quaternion_to_euler(w: float, x: float, y: float, z: float) -> Vector3:
    """A unit quaternion (w, x, y, z) to Z-Y-X Euler angles (roll, pitch, yaw) in radians."""
    norm = math.sqrt(w * w + x * x + y * y + z * z)
    if norm == 0.0:
        raise ValueError("quaternion_to_euler: zero quaternion")
    w, x, y, z = w / norm, x / norm, y / norm, z / norm
    roll = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2.0 * (w * y - z * x))))
    yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return (roll, pitch, yaw)


def euler_to_quaternion(roll_rad: float, pitch_rad: float, yaw_rad: float) -> Tuple[float, float, float, float]:
    """Z-Y-X Euler angles to a unit quaternion (w, x, y, z)."""
    cr, sr = math.cos(roll_rad / 2.0), math.sin(roll_rad / 2.0)
    cp, sp = math.cos(pitch_rad / 2.0), math.sin(pitch_rad / 2.0)
    cy, sy = math.cos(yaw_rad / 2.0), math.sin(yaw_rad / 2.0)
    return (cr * cp * cy + sr * sp * sy,
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy)


def yaw_to_quaternion(yaw_rad: float) -> Quaternion:
    """The rotation by ``yaw_rad`` about z, as a unit quaternion (w, x, y, z)."""
    return (math.cos(yaw_rad / 2.0), 0.0, 0.0, math.sin(yaw_rad / 2.0))


def quaternion_to_yaw(w: float, x: float, y: float, z: float) -> float:
    """The Z-Y-X yaw of a quaternion (0 for a zero quaternion: an orientation that was never set)."""
    if w == 0.0 and x == 0.0 and y == 0.0 and z == 0.0:
        return 0.0
    return quaternion_to_euler(w, x, y, z)[2]


def quaternion_to_matrix(w: float, x: float, y: float, z: float):
    """The 3x3 rotation matrix (rows of a nested tuple) of a quaternion (normalised first)."""
    norm = math.sqrt(w * w + x * x + y * y + z * z)
    if norm == 0.0:
        raise ValueError("quaternion_to_matrix: zero quaternion")
    w, x, y, z = w / norm, x / norm, y / norm, z / norm
    return ((1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)),
            (2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)),
            (2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)))


def matrix_to_quaternion(matrix: Sequence[Sequence[float]]) -> Quaternion:
    """The unit quaternion (w, x, y, z, with w >= 0) of a 3x3 rotation matrix (Shepperd's method)."""
    (m00, m01, m02), (m10, m11, m12), (m20, m21, m22) = [[float(v) for v in row] for row in matrix]
    trace = m00 + m11 + m22
    if trace > 0.0:
        s = 2.0 * math.sqrt(trace + 1.0)
        q = (0.25 * s, (m21 - m12) / s, (m02 - m20) / s, (m10 - m01) / s)
    elif m00 > m11 and m00 > m22:
        s = 2.0 * math.sqrt(1.0 + m00 - m11 - m22)
        q = ((m21 - m12) / s, 0.25 * s, (m01 + m10) / s, (m02 + m20) / s)
    elif m11 > m22:
        s = 2.0 * math.sqrt(1.0 + m11 - m00 - m22)
        q = ((m02 - m20) / s, (m01 + m10) / s, 0.25 * s, (m12 + m21) / s)
    else:
        s = 2.0 * math.sqrt(1.0 + m22 - m00 - m11)
        q = ((m10 - m01) / s, (m02 + m20) / s, (m12 + m21) / s, 0.25 * s)
    if q[0] < 0.0:
        q = tuple(-c for c in q)
    norm = math.sqrt(sum(c * c for c in q))
    return tuple(c / norm for c in q)
