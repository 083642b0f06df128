"""The frames of the tf2 tree and the ROS messages of poses and transforms: the node side of
uav4pe_environments.frames (which does the quaternion arithmetic, without ROS).

The tree, in every mode::

    map (ENU world: the mission map, x east, y north, z up)
     └─ base_link (FLU body of the UAV)          from the vehicle's owner: the emulator or the MAVLink bridge
         └─ camera_optical (OpenCV optical axes)  static, from the hardware manifest's camera mount

A mission in a namespace (mission.launch's ``uav`` argument) prefixes its own frames, ``uav1/base_link`` and
``uav1/camera_optical``, so that two UAVs share one tree under one ``map`` (``frame_names``).
"""
import time
from typing import Callable, Optional, Sequence, Tuple

import numpy as np
from geometry_msgs.msg import PoseStamped, Quaternion, TransformStamped

from uav4pe_environments import frames

MAP_FRAME = "map"
BODY_FRAME = "base_link"
CAMERA_FRAME = "camera_optical"


def frame_names(prefix: str = "") -> Tuple[str, str]:
    """(body frame, camera frame) of a mission whose frames carry ``prefix`` ("" for none, else e.g. "uav1")."""
    prefix = prefix.strip("/")
    if not prefix:
        return BODY_FRAME, CAMERA_FRAME
    return "%s/%s" % (prefix, BODY_FRAME), "%s/%s" % (prefix, CAMERA_FRAME)


def quaternion_msg(q: frames.Quaternion) -> Quaternion:
    """A geometry_msgs/Quaternion of (w, x, y, z)."""
    w, x, y, z = q
    return Quaternion(x=x, y=y, z=z, w=w)


def quaternion_tuple(msg) -> frames.Quaternion:
    """(w, x, y, z) of a geometry_msgs/Quaternion."""
    return (msg.w, msg.x, msg.y, msg.z)


def pose_stamped(stamp, position: Sequence[float], q: frames.Quaternion, frame_id: str = MAP_FRAME) -> PoseStamped:
    msg = PoseStamped()
    msg.header.stamp, msg.header.frame_id = stamp, frame_id
    msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = (float(v) for v in position)
    msg.pose.orientation = quaternion_msg(q)
    return msg


def transform_stamped(stamp, parent: str, child: str, translation: Sequence[float],
                      q: frames.Quaternion) -> TransformStamped:
    msg = TransformStamped()
    msg.header.stamp, msg.header.frame_id, msg.child_frame_id = stamp, parent, child
    t = msg.transform.translation
    t.x, t.y, t.z = (float(v) for v in translation)
    msg.transform.rotation = quaternion_msg(q)
    return msg


def rotation_translation(msg: TransformStamped) -> Tuple[np.ndarray, np.ndarray]:
    """(3x3 rotation, translation) of a TransformStamped: a point p in the child frame is R @ p + t in the parent."""
    t = msg.transform.translation
    rotation = np.array(frames.quaternion_to_matrix(*quaternion_tuple(msg.transform.rotation)))
    return rotation, np.array([t.x, t.y, t.z])


def wait_for_transform(buffer, target: str, source: str, stamp, timeout_s: float,
                       should_stop: Callable[[], bool] = lambda: False) -> Optional[TransformStamped]:
    """``buffer.lookup_transform(target, source, stamp)`` once the tf2 buffer can answer it, waiting up to
    ``timeout_s`` seconds of the wall clock; None if it cannot by then.

    The wait is on the wall clock, not on ROS time (tf2's own timeout): in a lock-step simulation ROS time stands
    still until the frame being waited for is processed, so a ROS-time timeout would never expire.
    """
    deadline = time.monotonic() + timeout_s
    while not buffer.can_transform(target, source, stamp):
        if should_stop() or time.monotonic() >= deadline:
            return None
        time.sleep(0.002)
    return buffer.lookup_transform(target, source, stamp)
