"""The vision node: surface type and ArUco markers in the images of any downward camera, for the navigation.

Subscribes
  image (sensor_msgs/Image, or sensor_msgs/CompressedImage with ~transport compressed): the camera; remap it to
      the emulator's /camera/image_raw or a real driver's topic (e.g. /oak_d_RGB/image_raw/compressed).
  camera_info (sensor_msgs/CameraInfo): the camera model (K, plumb-bob D, size), when ~use_camera_info is true.
  TF (tf2): the camera's pose at each image's stamp, ~map_frame -> the camera frame (~camera_frame, or the image's
      frame_id when that is empty): map -> base_link from the vehicle's owner (emulator or MAVLink bridge) and the
      static base_link -> camera_optical of the camera mount, interpolated by tf2_ros.Buffer.lookup_transform.
      A frame whose pose tf2 cannot give within ~tf_wait_s (wall seconds) has its markers reported unlocated.
Publishes
  ~surface (uav4pe_msgs/SurfaceObservation): for every processed frame.
  ~markers (uav4pe_msgs/MarkerDetectionArray): for every processed frame, possibly empty.
  ~image (sensor_msgs/Image, rgb8) and ~image/compressed (sensor_msgs/CompressedImage, jpeg): the annotated frame
      for rviz and rqt_image_view, at most ~annotated_rate_hz and only while someone subscribes.
Parameters
  The keys of uav4pe_vision.config (transport, max_frame_age_s, tf_wait_s, camera_frame, map_frame,
  annotated_rate_hz, jpeg_quality, use_camera_info, width_px, height_px, hfov_rad, ground_z_m, cell_size_m,
  start_cell, surface/..., markers/...), usually loaded from config/vision.yaml. Unknown keys or bad values stop
  the node with a one-line error.

Frames are processed by one worker thread: the image callback only leaves the message in a one-place slot, so a
slow frame makes the node skip frames instead of queueing them, and a frame older than ~max_frame_age_s (ROS time)
when its turn comes is dropped. Malformed images (wrong encoding, size fields that disagree with the data,
truncated or undecodable data) are dropped with a throttled warning naming the topic; the node keeps running.
"""
import sys
import threading

import time

import numpy as np
import rospy
import tf2_ros
from sensor_msgs.msg import CameraInfo, CompressedImage, Image
from uav4pe_msgs.msg import MarkerDetection as MarkerDetectionMsg
from uav4pe_msgs.msg import MarkerDetectionArray, SurfaceObservation

from uav4pe_environments import ros_frames
from uav4pe_environments.camera_model import OpticalPose, PinholeCamera
from uav4pe_vision.config import VisionConfigError, load_settings
from uav4pe_vision.image_codec import ImageFormatError, encode_jpeg, image_from_compressed, image_from_raw
from uav4pe_vision.pipeline import VisionPipeline, VisionResult, annotate
from uav4pe_vision.stream import LatestSlot

WARN_PERIOD_S = 5.0


def camera_from_info(msg: CameraInfo) -> PinholeCamera:
    """The pinhole model of a CameraInfo; ValueError naming the field when it is unusable."""
    if msg.width <= 0 or msg.height <= 0:
        raise ValueError("camera_info: width/height are %dx%d" % (msg.width, msg.height))
    k = list(msg.K)
    if len(k) != 9 or not k[0] > 0.0 or not k[4] > 0.0:
        raise ValueError("camera_info: K must hold positive focal lengths, got %r" % (k,))
    distortion = tuple(float(d) for d in msg.D)
    if any(distortion) and msg.distortion_model not in ("plumb_bob", "rational_polynomial"):
        raise ValueError("camera_info: distortion model '%s' is not supported (plumb_bob, rational_polynomial)"
                         % msg.distortion_model)
    if any(distortion) and len(distortion) not in (4, 5, 8):
        raise ValueError("camera_info: D has %d coefficients (4, 5 or 8 expected)" % len(distortion))
    return PinholeCamera(int(msg.width), int(msg.height), float(k[0]), float(k[4]), float(k[2]), float(k[5]),
                         distortion if any(distortion) else (0.0,) * 5)


def optical_pose(transform) -> OpticalPose:
    """The camera pose of a map -> camera_optical TransformStamped."""
    rotation, centre = ros_frames.rotation_translation(transform)
    return OpticalPose(rotation, centre)


def surface_message(result: VisionResult, header, roi_fraction: float) -> SurfaceObservation:
    s = result.surface
    return SurfaceObservation(header=header, surface_type=int(s.surface_type), roi_safe_fraction=s.roi_safe_fraction,
                              roi_dangerous_fraction=s.roi_dangerous_fraction,
                              view_safe_fraction=s.view_safe_fraction,
                              view_dangerous_fraction=s.view_dangerous_fraction, roi_fraction=roi_fraction)


def markers_message(result: VisionResult, image_header, width: int, height: int, pose_wait_s: float,
                    target_id: int, ground_z_m: float, map_frame: str = ros_frames.MAP_FRAME) -> MarkerDetectionArray:
    out = MarkerDetectionArray(image_frame_id=image_header.frame_id, image_width=width, image_height=height,
                               pose_age_s=pose_wait_s)
    out.header.stamp = image_header.stamp
    out.header.frame_id = map_frame
    fixes = {f.marker_id: f for f in result.fixes}
    for detection in result.detections:
        item = MarkerDetectionMsg(marker_id=detection.marker_id, is_target=detection.marker_id == target_id,
                                  corners_px=[float(v) for v in detection.corners_px.reshape(-1)])
        fix = fixes.get(detection.marker_id)
        if fix is not None:
            item.located = True
            item.position.x, item.position.y, item.position.z = fix.x_m, fix.y_m, ground_z_m
            item.cell_row, item.cell_col, item.ground_side_m = fix.cell_row, fix.cell_col, fix.ground_side_m
        out.markers.append(item)
    return out


class VisionNode:
    def __init__(self, settings, vision_config):
        self._settings = settings
        self._config = vision_config
        self._lock = threading.Lock()
        self._pipeline = VisionPipeline(settings.camera(), vision_config)
        self._frames = LatestSlot()
        self._tf = tf2_ros.Buffer(cache_time=rospy.Duration(30.0))
        self._tf_listener = tf2_ros.TransformListener(self._tf)
        self._processed = 0
        self._unlocated = 0
        self._last_annotated_s = -float("inf")
        self._surface_pub = rospy.Publisher("~surface", SurfaceObservation, queue_size=5)
        self._markers_pub = rospy.Publisher("~markers", MarkerDetectionArray, queue_size=5)
        self._annotated_pub = rospy.Publisher("~image/compressed", CompressedImage, queue_size=1)
        self._annotated_raw_pub = rospy.Publisher("~image", Image, queue_size=1)
        self._image_topic = rospy.resolve_name("image")
        image_type = CompressedImage if settings.transport == "compressed" else Image
        self._image_sub = rospy.Subscriber("image", image_type, self._on_image, queue_size=1, buff_size=1 << 24,
                                           tcp_nodelay=True)
        self._info_sub = (rospy.Subscriber("camera_info", CameraInfo, self._on_camera_info, queue_size=1,
                                           tcp_nodelay=True)
                          if settings.use_camera_info else None)
        self._worker = threading.Thread(target=self._run, name="vision_worker", daemon=True)

    def start(self):
        self._worker.start()
        rospy.on_shutdown(self._shutdown)

    def _shutdown(self):
        self._frames.close()
        rospy.loginfo("vision: %s" % self.counts())

    def counts(self) -> str:
        return ("%d frames processed, %d replaced by newer ones before processing, %d dropped as stale, %d without "
                "a camera pose in tf2" % (self._processed, self._frames.replaced, self._frames.stale, self._unlocated))

    # -- callbacks: only hand over, never process ------------------------------------------------------------
    def _on_image(self, msg):
        stamp = msg.header.stamp.to_sec()
        self._frames.put(stamp if stamp > 0.0 else rospy.get_rostime().to_sec(), msg)

    def _on_camera_info(self, msg):
        try:
            camera = camera_from_info(msg)
        except ValueError as err:
            rospy.logwarn_throttle(WARN_PERIOD_S, "vision: ignoring %s: %s" % (rospy.resolve_name("camera_info"), err))
            return
        with self._lock:
            if camera != self._pipeline.camera:
                rospy.loginfo("vision: camera model from %s: %dx%d, fx %.1f px"
                              % (rospy.resolve_name("camera_info"), camera.width_px, camera.height_px, camera.fx_px))
                self._pipeline = VisionPipeline(camera, self._config)

    # -- worker -------------------------------------------------------------------------------------------------
    def _run(self):
        now = lambda: rospy.get_rostime().to_sec()  # noqa: E731
        while not rospy.is_shutdown():
            taken = self._frames.take(now, self._settings.max_frame_age_s, timeout_s=0.5)
            if taken is not None:
                self._process(taken[0], taken[1])
            rospy.loginfo_throttle(60.0, "vision: %s" % self.counts())

    def _decode(self, msg) -> np.ndarray:
        if isinstance(msg, CompressedImage):
            return image_from_compressed(bytes(msg.data))
        return image_from_raw(msg.encoding, msg.height, msg.width, msg.step, bytes(msg.data))

    def _process(self, stamp_s, msg):
        try:
            image = self._decode(msg)
        except ImageFormatError as err:
            rospy.logwarn_throttle(WARN_PERIOD_S, "vision: dropped a frame on %s: %s" % (self._image_topic, err))
            return
        with self._lock:
            pipeline = self._pipeline
        if image.shape[:2] != (pipeline.camera.height_px, pipeline.camera.width_px):
            rospy.logwarn_throttle(WARN_PERIOD_S, "vision: dropped a frame on %s: %dx%d but the camera model is %dx%d"
                                   % (self._image_topic, image.shape[1], image.shape[0], pipeline.camera.width_px,
                                      pipeline.camera.height_px))
            return
        header = msg.header
        if header.stamp.is_zero():
            header.stamp = rospy.Time.from_sec(stamp_s)
        pose, waited = self._camera_pose(header)
        result = pipeline.process(image, pose)
        self._processed += 1
        self._surface_pub.publish(surface_message(result, header, self._config.surface.roi_fraction))
        self._markers_pub.publish(markers_message(result, header, image.shape[1], image.shape[0], waited,
                                                  self._config.markers.target_id, self._config.ground_z_m,
                                                  self._settings.map_frame))
        self._publish_annotated(image, result, header)

    def _camera_pose(self, header):
        """(the camera's OpticalPose at the image stamp from tf2, wall seconds waited for it), or (None, -1)."""
        camera_frame = self._settings.camera_frame or header.frame_id or ros_frames.CAMERA_FRAME
        start = time.monotonic()
        try:
            transform = ros_frames.wait_for_transform(self._tf, self._settings.map_frame, camera_frame,
                                                      header.stamp, self._settings.tf_wait_s, rospy.is_shutdown)
        except tf2_ros.TransformException as err:
            transform, reason = None, str(err)
        else:
            reason = "not within %.2f s" % self._settings.tf_wait_s
        if transform is None:
            self._unlocated += 1
            rospy.logwarn_throttle(WARN_PERIOD_S, "vision: no camera pose %s -> %s at %.3f in tf2 (%s); markers not "
                                   "located" % (self._settings.map_frame, camera_frame, header.stamp.to_sec(), reason))
            return None, -1.0
        return optical_pose(transform), time.monotonic() - start

    def _publish_annotated(self, image, result, header):
        rate = self._settings.annotated_rate_hz
        jpeg, raw = self._annotated_pub.get_num_connections() > 0, self._annotated_raw_pub.get_num_connections() > 0
        if rate <= 0.0 or not (jpeg or raw):
            return
        now = rospy.get_rostime().to_sec()
        if now - self._last_annotated_s < 1.0 / rate and now >= self._last_annotated_s:
            return
        self._last_annotated_s = now
        view = annotate(image, result)
        if jpeg:
            out = CompressedImage(header=header, format="jpeg")
            out.data = encode_jpeg(view, self._settings.jpeg_quality)
            self._annotated_pub.publish(out)
        if raw:
            height, width = view.shape[:2]
            self._annotated_raw_pub.publish(Image(header=header, height=height, width=width, encoding="rgb8",
                                                  is_bigendian=0, step=width * 3, data=view.tobytes()))


def main(argv=None):
    rospy.init_node("vision", argv=argv)
    try:
        settings, vision_config = load_settings(rospy.get_param("~", {}), "%s parameters" % rospy.get_name())
    except VisionConfigError as err:
        rospy.logfatal("vision: %s" % err)
        sys.exit(2)
    VisionNode(settings, vision_config).start()
    rospy.loginfo("vision: watching %s (%s), camera pose from tf2 (%s -> %s)"
                  % (rospy.resolve_name("image"), settings.transport, settings.map_frame,
                     settings.camera_frame or "the images' frame_id"))
    rospy.spin()


if __name__ == "__main__":
    main()
