"""The emulated downward camera node: renders what the UAV's camera sees over the map, from the emulator's pose.

Subscribes (one of, by ~pose_source)
  pose (geometry_msgs/PoseStamped, ENU map frame), ~pose_source "pose": the UAV pose, e.g. the emulator's
      /uavasr/pose (50 Hz: the emulator then publishes every dynamics step, which slows a lock-step simulation);
  vehicle_status (uav4pe_msgs/VehicleStatus), ~pose_source "vehicle_status": the emulator's /uavasr/status,
      once per navigation tick (position and yaw), the cheap choice for the simulation mode.
  TF ~body_frame -> ~frame_id (the static camera mount, from the camera_mount node of uav4pe_hardware): the camera's
      place on the body, read once at start-up (waiting up to ~mount_timeout_s wall seconds).
Publishes
  ~image_raw (sensor_msgs/Image, rgb8, frame ~frame_id) and ~camera_info (sensor_msgs/CameraInfo, plumb_bob
      without distortion), at ~rate_hz of the poses' time: the first pose at or after each frame time (a multiple
      of 1/rate_hz) is rendered, and the frame carries that pose's stamp (so that the vision node, looking the
      camera up in tf2 at the image stamp, finds the very pose the frame was rendered from). Frames follow
      the pose stream, not a timer: with sim time running many times faster than the wall clock, or paused by a
      lock-step simulation, the camera keeps exactly the rate of simulated time. A pose repeated with the stamp
      of the last frame (the lock-step emulator repeats its first state until the navigation answers)
      republishes that frame unchanged, for subscribers that came late.
Parameters
  ~map (str, "map-16A"): map name or .map file. ~rate_hz (25), ~width_px (256), ~height_px (192),
  ~hfov_rad (1.166746), ~noise_std (7.65, 8-bit units), ~marker_id (0): uav4pe_environments.camera.CameraConfig.
  ~seed (int, 0): textures and pixel noise. ~frame_id (str, "camera_optical"): frame of the images.
  ~body_frame (str, "base_link"). ~mount_timeout_s (30.0). ~min_height_m (0.05): a landed UAV's body is rendered
  from this height. ~pose_source (str, "pose"): "pose" or "vehicle_status", see above.
Bad parameters stop the node with a one-line error naming the parameter.
"""
import dataclasses
import sys

import numpy as np
import rospy
import tf2_ros
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import CameraInfo, Image
from std_msgs.msg import Header
from uav4pe_msgs.msg import VehicleStatus

from uav4pe_environments import frames, ros_frames
from uav4pe_environments.camera import CameraConfig, DownwardCamera
from uav4pe_environments.camera_model import mount_yaw
from uav4pe_environments.maps import MapError, load_map
from uav4pe_environments.schedule import Periodic

_CONFIG_PARAMS = {"width_px": int, "height_px": int, "hfov_rad": float, "rate_hz": float, "noise_std": float,
                  "marker_id": int}


def camera_config_from_params(get_param) -> CameraConfig:
    """CameraConfig from private parameters (get_param(name, default)); ValueError naming the parameter. The
    mount is not a parameter: it comes from tf2 (``with_mount``)."""
    defaults = CameraConfig()
    kwargs = {}
    for name, kind in _CONFIG_PARAMS.items():
        value = get_param("~" + name, getattr(defaults, name))
        wrong_type = isinstance(value, bool) or not isinstance(value, (int, float))
        if wrong_type or (kind is int and not isinstance(value, int)):
            raise ValueError("~%s: expected %s, got %r" % (name, "an integer" if kind is int else "a number", value))
        kwargs[name] = kind(value)
    return CameraConfig(**kwargs)


def with_mount(config: CameraConfig, mount) -> CameraConfig:
    """The config with the camera mount of a base_link -> camera_optical TransformStamped; ValueError when the
    mount does not look straight down."""
    rotation, offset = ros_frames.rotation_translation(mount)
    return dataclasses.replace(config, camera_offset_body_m=tuple(float(v) for v in offset),
                               camera_yaw_body_rad=mount_yaw(rotation))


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
        self._frames = Periodic.from_rate(rate_hz, what="~rate_hz")
        self._next_frame = None  # index of the next frame time (None: render the first pose that comes)
        self._last = None  # (stamp, Image, CameraInfo) of the last frame
        self._image_pub = rospy.Publisher("~image_raw", Image, queue_size=2)
        self._info_pub = rospy.Publisher("~camera_info", CameraInfo, queue_size=2)
        self._pose_sub = None

    def start(self, pose_source: str):
        if pose_source == "vehicle_status":
            self._pose_sub = rospy.Subscriber("vehicle_status", VehicleStatus, self._on_status, queue_size=5,
                                              tcp_nodelay=True)
        else:
            self._pose_sub = rospy.Subscriber("pose", PoseStamped, self._on_pose, queue_size=5, tcp_nodelay=True)

    def _on_status(self, msg):
        pose = PoseStamped(header=msg.header)
        pose.pose.position = msg.position
        pose.pose.orientation = ros_frames.quaternion_msg(frames.yaw_to_quaternion(msg.yaw_rad))
        self._on_pose(pose)

    def _on_pose(self, msg):
        """Render when a frame is due; about a millisecond of work, no waiting."""
        if self._last is not None and msg.header.stamp == self._last[0]:
            for pub, out in zip((self._info_pub, self._image_pub), self._last[1:]):
                pub.publish(out)
            return
        latest = self._frames.latest_index(msg.header.stamp.to_sec())
        frame = -1 if latest is None else latest
        if self._next_frame is not None and self._next_frame - 2 <= frame < self._next_frame:
            return  # not due yet (a stamp far before the next frame time means time was reset: render)
        self._next_frame = frame + 1
        p = msg.pose.position
        roll, pitch, yaw = frames.quaternion_to_euler(*ros_frames.quaternion_tuple(msg.pose.orientation))
        pose = self._camera.pose(p.x, p.y, max(p.z, self._min_height_m), yaw, roll, pitch)
        try:
            frame = self._camera.render(pose)
        except ValueError as err:  # e.g. the camera tilted so far that it is not above the ground any more
            rospy.logwarn_throttle(5.0, "camera: no frame at this pose: %s" % err)
            return
        header = Header(stamp=msg.header.stamp, frame_id=self._frame_id)
        self._last = (msg.header.stamp, camera_info_message(self._camera, header), image_message(frame, header))
        for pub, out in zip((self._info_pub, self._image_pub), self._last[1:]):
            pub.publish(out)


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
        pose_source = rospy.get_param("~pose_source", "pose")
        if pose_source not in ("pose", "vehicle_status"):
            raise ValueError("~pose_source: expected 'pose' or 'vehicle_status', got %r" % (pose_source,))
        body_frame = str(rospy.get_param("~body_frame", ros_frames.BODY_FRAME))
        frame_id = str(rospy.get_param("~frame_id", ros_frames.CAMERA_FRAME))
        buffer = tf2_ros.Buffer()
        listener = tf2_ros.TransformListener(buffer)  # noqa: F841  (keeps filling the buffer)
        timeout = float(rospy.get_param("~mount_timeout_s", 30.0))
        mount = ros_frames.wait_for_transform(buffer, body_frame, frame_id, rospy.Time(0), timeout, rospy.is_shutdown)
        if mount is None:
            raise ValueError("no camera mount %s -> %s in tf2 within %.0f s (is the camera_mount node running?)"
                             % (body_frame, frame_id, timeout))
        config = with_mount(config, mount)
    except (ValueError, MapError) as err:
        rospy.logfatal("camera: %s" % err)
        sys.exit(2)
    camera = DownwardCamera.from_grid_map(grid_map, config, np.random.default_rng(seed))
    CameraNode(camera, config.rate_hz, frame_id, min_height).start(pose_source)
    rospy.loginfo("camera: %dx%d at %.1f Hz over %s, pose from %s" % (
        config.width_px, config.height_px, config.rate_hz, grid_map.name, rospy.resolve_name(pose_source)))
    rospy.spin()


if __name__ == "__main__":
    main()
