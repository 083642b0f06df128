"""The camera node and the vision node on a private ROS master: poses and the tf tree in, surface and marker
messages out, and malformed images rejected without stopping the node."""
import os
import signal
import sys
import threading
import time

import numpy as np
import pytest

from uav4pe_environments.geometry import cell_to_world


def wait_until(condition, timeout_s, what):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        value = condition()
        if value:
            return value
        time.sleep(0.02)
    pytest.fail("timed out after %.0f s waiting for %s" % (timeout_s, what))


class Latest:
    """The last message of a topic, recorded by a subscriber."""

    def __init__(self, rospy, topic, msg_type):
        self.messages = []
        self._lock = threading.Lock()
        self.sub = rospy.Subscriber(topic, msg_type, self._on, queue_size=50)

    def _on(self, msg):
        with self._lock:
            self.messages.append(msg)

    def find(self, predicate):
        with self._lock:
            return next((m for m in reversed(self.messages) if predicate(m)), None)


class PosePublisher:
    """Stands in for the vehicle's owner: publishes the UAV pose at 20 Hz from a thread until stopped, as a
    PoseStamped (which the emulated camera renders from) and as the map -> base_link transform, with the same
    stamp; and the static camera mount base_link -> camera_optical. The position can be changed."""

    def __init__(self, rospy, topic):
        import tf2_ros
        from geometry_msgs.msg import PoseStamped
        from uav4pe_environments import frames, ros_frames
        from uav4pe_environments.camera_model import mount_rotation
        self._rospy, self._frames = rospy, ros_frames
        self._pub = rospy.Publisher(topic, PoseStamped, queue_size=5)
        self._tf = tf2_ros.TransformBroadcaster()
        self._static = tf2_ros.StaticTransformBroadcaster()
        self._static.sendTransform(ros_frames.transform_stamped(
            rospy.Time(0), "base_link", "camera_optical", (0.0, 0.0, 0.0), frames.matrix_to_quaternion(mount_rotation())))
        self.position = None
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self):
        while not self._stop.wait(0.05):
            if self.position is None:
                continue
            stamp = self._rospy.Time.now()
            self._tf.sendTransform(self._frames.transform_stamped(stamp, "map", "base_link", self.position,
                                                                  (1.0, 0.0, 0.0, 0.0)))
            self._pub.publish(self._frames.pose_stamped(stamp, self.position, (1.0, 0.0, 0.0, 0.0)))

    def stop(self):
        self._stop.set()
        self._thread.join(timeout=2.0)


def stop_and_read(proc):
    os.killpg(proc.pid, signal.SIGINT)
    out, _ = proc.communicate(timeout=15)
    return out.decode(errors="replace")


def test_camera_and_vision_nodes_find_the_target_and_the_surface(rospy_node, spawn):
    from uav4pe_msgs.msg import MarkerDetectionArray, SurfaceObservation
    from sensor_msgs.msg import CompressedImage, Image

    camera = spawn(sys.executable, "-m", "uav4pe_environments.camera_node", "__name:=camera", "pose:=/vt/pose",
                   "_map:=map-16A")
    poses = PosePublisher(rospy_node, "/vt/pose")   # with the camera mount, which the camera node waits for
    vision = spawn(sys.executable, "-m", "uav4pe_vision.vision_node", "__name:=uav4pe_vision",
                   "image:=/camera/image_raw", "camera_info:=/camera/camera_info")
    markers = Latest(rospy_node, "/uav4pe_vision/markers", MarkerDetectionArray)
    surface = Latest(rospy_node, "/uav4pe_vision/surface", SurfaceObservation)
    annotated = Latest(rospy_node, "/uav4pe_vision/image/compressed", CompressedImage)
    images = Latest(rospy_node, "/camera/image_raw", Image)
    try:
        poses.position = cell_to_world(3, 3) + (1.2,)  # over the target of map-16A
        found = wait_until(lambda: markers.find(lambda m: any(d.is_target and d.located for d in m.markers)), 60,
                           "a located target on /uav4pe_vision/markers")
        target = next(d for d in found.markers if d.is_target)
        assert (target.cell_row, target.cell_col) == (3, 3) and target.marker_id == 0
        assert abs(target.position.x - 1.25) < 0.125 and abs(target.position.y - 1.25) < 0.125
        assert found.header.frame_id == "map" and found.image_width == 256 and 0.0 <= found.pose_age_s <= 0.2
        assert found.image_frame_id == "camera_optical"   # located through tf2: map -> base_link -> camera_optical
        frame = wait_until(lambda: images.find(lambda m: True), 20, "a camera image on /camera/image_raw")
        assert (frame.encoding, frame.width, frame.height, frame.step) == ("rgb8", 256, 192, 768)
        assert frame.header.frame_id == "camera_optical"
        assert wait_until(lambda: annotated.find(lambda m: m.format == "jpeg" and len(m.data) > 1000), 20,
                          "an annotated jpeg")

        poses.position = cell_to_world(8, 8) + (1.2,)  # over the green area
        wait_until(lambda: surface.find(lambda m: m.surface_type == SurfaceObservation.SAFE), 30, "SAFE surface")
        poses.position = cell_to_world(8, 2) + (0.7,)  # over the red area
        wait_until(lambda: surface.find(lambda m: m.surface_type == SurfaceObservation.DANGEROUS), 30,
                   "DANGEROUS surface")
        obs = surface.find(lambda m: m.surface_type == SurfaceObservation.DANGEROUS)
        assert obs.roi_dangerous_fraction > 0.9 and obs.roi_fraction == pytest.approx(0.3)
        assert camera.poll() is None and vision.poll() is None
    finally:
        poses.stop()


def test_malformed_images_are_dropped_with_a_warning_naming_the_topic(rospy_node, spawn):
    from sensor_msgs.msg import Image
    from uav4pe_msgs.msg import MarkerDetectionArray, SurfaceObservation

    vision = spawn(sys.executable, "-m", "uav4pe_vision.vision_node", "__name:=vision_bad_input",
                   "image:=/vt/bad_image", "_use_camera_info:=false", "_tf_wait_s:=0.05",
                   "_camera_frame:=vt_no_such_camera")
    surface = Latest(rospy_node, "/vision_bad_input/surface", SurfaceObservation)
    markers = Latest(rospy_node, "/vision_bad_input/markers", MarkerDetectionArray)
    pub = rospy_node.Publisher("/vt/bad_image", Image, queue_size=10)
    wait_until(lambda: pub.get_num_connections() > 0, 30, "the vision node to subscribe /vt/bad_image")

    def image(encoding, width, height, step, data, secs):
        msg = Image(encoding=encoding, width=width, height=height, step=step, data=data)
        msg.header.stamp = rospy_node.Time.now() if secs is None else rospy_node.Time(secs)
        return msg

    good = np.zeros((192, 256, 3), np.uint8)
    good[:] = (40, 160, 50)  # all green: SAFE
    bad = [image("yuv422", 256, 192, 512, bytes(512 * 192), None),
           image("rgb8", 256, 192, 768, bytes(1000), None),  # truncated
           image("rgb8", 256, 192, 100, bytes(768 * 192), None),  # step too small
           image("rgb8", 100, 100, 300, bytes(300 * 100), None)]  # not the camera model's size
    output = []
    threading.Thread(target=lambda: output.extend(line.decode(errors="replace") for line in vision.stdout),
                     daemon=True).start()
    warning = "dropped a frame on /vt/bad_image: unsupported encoding 'yuv422'"

    def dropped_the_first_bad_frame():  # the node keeps only the newest frame: send it until it was looked at
        pub.publish(bad[0])
        return any(warning in line for line in output)
    wait_until(dropped_the_first_bad_frame, 30, "the warning about the first bad frame")
    for msg in bad[1:]:
        pub.publish(msg)
    assert vision.poll() is None

    def sent_good_and_seen_safe():
        pub.publish(image("rgb8", 256, 192, 768, good.tobytes(), None))
        return surface.find(lambda m: True)
    obs = wait_until(sent_good_and_seen_safe, 30, "a surface observation of a good frame")
    assert obs.surface_type == SurfaceObservation.SAFE  # the bad frames gave none
    assert vision.poll() is None
    # no camera pose in tf2 for this frame: the frame is still processed, its markers cannot be located
    assert wait_until(lambda: markers.find(lambda m: True), 10, "markers").pose_age_s == -1.0
    wait_until(lambda: any("no camera pose map -> vt_no_such_camera" in line for line in output), 10,
               "the warning that tf2 has no camera pose")


def test_bad_parameters_stop_the_vision_node_with_a_one_line_error(rospy_node, spawn):
    vision = spawn(sys.executable, "-m", "uav4pe_vision.vision_node", "__name:=vision_bad_param",
                   "_transport:=mjpeg")
    out, _ = vision.communicate(timeout=30)
    assert vision.returncode == 2
    assert "transport: expected 'raw' or 'compressed', got 'mjpeg'" in out.decode()
