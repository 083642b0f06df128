"""The emulated downward camera node: renders what the UAV's camera sees over the map, from the emulator's pose.

Subscribes
  pose (geometry_msgs/PoseStamped, ENU map frame): the UAV pose; remap to the emulator's /uavasr/pose.
Publishes
  ~image_raw (sensor_msgs/Image, rgb8) and ~camera_info (sensor_msgs/CameraInfo, plumb_bob without distortion),
      at ~rate_hz of ROS time, each stamped with the pose it shows (so the vision node pairs them exactly). No
      new pose since the last frame means no new frame (a paused lock-step simulation publishes nothing).
Parameters
  ~map (str, "map-16A"): map name or .map file. ~rate_hz (25), ~width_px (256), ~height_px (192),
  ~hfov_rad (1.166746), ~noise_std (7.65, 8-bit units), ~marker_id (0), ~camera_offset_body_m ([0, 0, 0]):
  uav4pe_environments.camera.CameraConfig. ~seed (int, 0): textures and pixel noise. ~frame_id (str,
  "camera_optical"): frame of the images. ~min_height_m (0.05): a landed UAV's camera is rendered from this height.
Bad parameters stop the node with a one-line error naming the parameter.
"""
import sys
import threading

import numpy as np
import rospy
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import CameraInfo, Image
from std_msgs.msg import Header

from uav4pe_environments.camera import CameraConfig, DownwardCamera
from uav4pe_environments.maps import MapError, load_map
from uav4pe_navigation.frames import quaternion_to_euler

_CONFIG_PARAMS = {"width_px": int, "height_px": int, "hfov_rad": float, "rate_hz": float, "noise_std": float,
                  "marker_id": int}


def camera_config_from_params(get_param) -> CameraConfig:
    """CameraConfig from private parameters (get_param(name, default)); ValueError naming the parameter."""
    defaults = CameraConfig()
    kwargs = {}
    for name, kind in _CONFIG_PARAMS.items():
        value = get_param("~" + name, getattr(defaults, name))
        wrong_type = isinstance(value, bool) or not isinstance(value, (int, float))
        if wrong_type or (kind is int and not isinstance(value, int)):
            raise ValueError("~%s: expected %s, got %r" % (name, "an integer" if kind is int else "a number", value))
        kwargs[name] = kind(value)
    offset = get_param("~camera_offset_body_m", list(defaults.camera_offset_body_m))
    if not isinstance(offset, (list, tuple)) or len(offset) != 3:
        raise ValueError("~camera_offset_body_m: expected [x, y, z] in metres, got %r" % (offset,))
    kwargs["camera_offset_body_m"] = tuple(float(v) for v in offset)
    return CameraConfig(**kwargs)


def image_message(frame: np.ndarray, header) -> Image:
    height, width = frame.shape[:2]
    return Image(header=header, height=height, width=width, encoding="rgb8", is_bigendian=0, step=width * 3,
                 data=frame.tobytes())


def camera_info_message(camera: DownwardCamera, header) -> CameraInfo:
    info = camera.camera_info()
    return CameraInfo(header=header, width=info["width"], height=info["height"],
                      distortion_model=info["distortion_model"], D=info["D"], K=info["K"], R=info["R"], P=info["P"])


class CameraNode:
    def __init__(self, camera: DownwardCamera, rate_hz: float, frame_id: str, min_height_m: float):
        self._camera = camera
        self._frame_id = frame_id
        self._min_height_m = min_height_m
        self._lock = threading.Lock()
        self._pose = None
        self._last_stamp = None
        self._period = rospy.Duration(1.0 / rate_hz)
        self._image_pub = rospy.Publisher("~image_raw", Image, queue_size=2)
        self._info_pub = rospy.Publisher("~camera_info", CameraInfo, queue_size=2)
        self._pose_sub = rospy.Subscriber("pose", PoseStamped, self._on_pose, queue_size=5)
        self._timer = None

    def start(self):
        self._timer = rospy.Timer(self._period, self._tick)

    def _on_pose(self, msg):
        with self._lock:
            self._pose = msg

    def _tick(self, _event):
        with self._lock:
            msg = self._pose
        if msg is None or msg.header.stamp == self._last_stamp:
            return
        self._last_stamp = msg.header.stamp
        p, q = msg.pose.position, msg.pose.orientation
        roll, pitch, yaw = quaternion_to_euler(q.w, q.x, q.y, q.z)
        pose = self._camera.pose(p.x, p.y, max(p.z, self._min_height_m), yaw, roll, pitch)
        try:
            frame = self._camera.render(pose)
        except ValueError as err:  # e.g. the camera tilted so far that it is not above the ground any more
            rospy.logwarn_throttle(5.0, "camera: no frame at this pose: %s" % err)
            return
        header = Header(stamp=msg.header.stamp, frame_id=self._frame_id)
        self._image_pub.publish(image_message(frame, header))
        self._info_pub.publish(camera_info_message(self._camera, header))


def main(argv=None):
    rospy.init_node("camera", argv=argv)
    try:
        config = camera_config_from_params(rospy.get_param)
        grid_map = load_map(str(rospy.get_param("~map", "map-16A")))
        seed = rospy.get_param("~seed", 0)
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise ValueError("~seed: expected a non-negative integer, got %r" % (seed,))
        min_height = float(rospy.get_param("~min_height_m", 0.05))
        if not min_height > 0.0:
            raise ValueError("~min_height_m: must be positive, got %r" % min_height)
    except (ValueError, MapError) as err:
        rospy.logfatal("camera: %s" % err)
        sys.exit(2)
    camera = DownwardCamera.from_grid_map(grid_map, config, np.random.default_rng(seed))
    CameraNode(camera, config.rate_hz, str(rospy.get_param("~frame_id", "camera_optical")), min_height).start()
    rospy.loginfo("camera: %dx%d at %.1f Hz over %s, pose from %s" % (config.width_px, config.height_px,
                                                                   config.rate_hz, grid_map.name,
                                                                   rospy.resolve_name("pose")))
    rospy.spin()


if __name__ == "__main__":
    main()
