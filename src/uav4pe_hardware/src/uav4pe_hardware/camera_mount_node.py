"""The camera mount node: the static base_link -> camera_optical transform, from the hardware manifest.

Publishes
  /tf_static (tf2_msgs/TFMessage, latched): ~body_frame -> ~camera_frame, the camera mount of the manifest
      (uav4pe_hardware.manifest.CameraMount: the optical centre in body axes and the turn of the image top from
      the forward direction; the optical axes as uav4pe_environments.camera_model's downward camera).
Parameters
  ~manifest (str, "": the package's config/reference_uav.yaml), ~body_frame (str, "base_link"),
  ~camera_frame (str, "camera_optical"). A manifest that does not load stops the node with its error.
"""
import sys

import rospy
import tf2_ros

from uav4pe_environments import frames, ros_frames
from uav4pe_environments.camera_model import mount_rotation
from uav4pe_hardware.manifest import CameraMount, ManifestError, load_manifest


def mount_transform(mount: CameraMount, body_frame: str, camera_frame: str, stamp):
    """The TransformStamped body_frame -> camera_frame of a camera mount."""
    rotation = frames.matrix_to_quaternion(mount_rotation(mount.yaw_body_rad))
    return ros_frames.transform_stamped(stamp, body_frame, camera_frame, mount.offset_body_m, rotation)


def main(argv=None):
    rospy.init_node("camera_mount", argv=argv if argv is not None else sys.argv)
    try:
        manifest = load_manifest(str(rospy.get_param("~manifest", "")) or None)
    except ManifestError as err:
        rospy.logfatal("camera mount: %s" % err)
        sys.stderr.write("camera mount: %s\n" % err)
        return 1
    body = str(rospy.get_param("~body_frame", ros_frames.BODY_FRAME))
    camera = str(rospy.get_param("~camera_frame", ros_frames.CAMERA_FRAME))
    broadcaster = tf2_ros.StaticTransformBroadcaster()
    broadcaster.sendTransform(mount_transform(manifest.camera_mount, body, camera, rospy.Time(0)))
    mount = manifest.camera_mount
    rospy.loginfo("camera mount: %s -> %s, offset %s m, yaw %.3f rad" % (body, camera, list(mount.offset_body_m),
                                                                         mount.yaw_body_rad))
    rospy.spin()
    return 0
