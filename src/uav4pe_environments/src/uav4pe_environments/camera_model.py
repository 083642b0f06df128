"""The pinhole model of the UAV's downward camera and the geometry between image pixels and the flat ground.

One model serves both directions, so the emulator's rendered view and the detector's back-projection cannot drift
apart: `ground_to_image_homography` is what the renderer (uav4pe_environments.camera) warps the ground texture with,
and `pixels_to_ground` is what the vision core (uav4pe_vision) uses to place a detected marker on the map. It lives
here, beside the emulated sensor, and not in uav4pe_vision, so that the dependency between the two packages runs one
way (vision -> environments); it is plain numpy and serves real cameras as well.

Frames:
- world: ENU map frame (x east, y north, z up), metres; the ground is the plane z = `ground_z_m`;
- body: FLU (x forward, y left, z up), the UAV pose is the body pose in the world (REP 103);
- camera: OpenCV optical frame (x right in the image, y down in the image, z along the optical axis).

The camera looks straight down with the top of the image towards the body's forward direction, as on the original
`iris_oak_d_RGB` model (camera pitched by 90 degrees under the frame). In body axes: camera x = -body y,
camera y = -body x, camera z = -body z. At yaw 0 (forward = east) the image is therefore the map as printed: map
row 0 (+x) at the top and column 0 (+y) on the left.
"""
import math
from dataclasses import dataclass, field
from typing import Sequence, Tuple

import numpy as np

# Rotation from the camera optical frame to the body frame (columns: camera x, y, z in body axes).
R_BODY_CAMERA = np.array([[0.0, -1.0, 0.0],
                          [-1.0, 0.0, 0.0],
                          [0.0, 0.0, -1.0]])


def mount_rotation(camera_yaw_body_rad: float = 0.0) -> np.ndarray:
    """R_body_camera of a downward camera turned by ``camera_yaw_body_rad`` about the body's vertical axis (the
    base_link -> camera_optical rotation of the tf tree)."""
    if camera_yaw_body_rad == 0.0:
        return R_BODY_CAMERA.copy()
    c, s = math.cos(camera_yaw_body_rad), math.sin(camera_yaw_body_rad)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ R_BODY_CAMERA


def mount_yaw(rotation_body_camera) -> float:
    """The camera yaw of a base_link -> camera_optical rotation; ValueError unless it looks straight down (within
    about 0.5 degree) as the downward camera model assumes."""
    turn = np.asarray(rotation_body_camera, float) @ R_BODY_CAMERA.T  # = Rz(yaw) for a downward camera
    yaw = math.atan2(turn[1, 0], turn[0, 0])
    if not np.allclose(turn, mount_rotation(yaw) @ R_BODY_CAMERA.T, atol=1e-2):
        raise ValueError("the camera mount does not look straight down (rotation %s)"
                         % np.round(rotation_body_camera, 3).tolist())
    return yaw


@dataclass(frozen=True)
class OpticalPose:
    """The camera's pose in the world as tf2 gives it (map -> camera_optical): R_world_camera and the optical
    centre. Usable wherever a CameraPose is (both provide ``camera_in_world``)."""

    rotation_world_camera: np.ndarray
    centre_m: np.ndarray

    def camera_in_world(self) -> Tuple[np.ndarray, np.ndarray]:
        return np.asarray(self.rotation_world_camera, float), np.asarray(self.centre_m, float)


@dataclass(frozen=True)
class PinholeCamera:
    """Intrinsics of a pinhole camera in pixels, OpenCV convention (pixel centres at integer coordinates).

    `distortion` holds plumb-bob coefficients (k1, k2, p1, p2, k3) as in sensor_msgs/CameraInfo; the emulator's
    camera has none, a real camera driver's CameraInfo may.
    """

    width_px: int
    height_px: int
    fx_px: float
    fy_px: float
    cx_px: float
    cy_px: float
    distortion: Tuple[float, ...] = (0.0, 0.0, 0.0, 0.0, 0.0)

    def __post_init__(self):
        if self.width_px <= 0 or self.height_px <= 0:
            raise ValueError("PinholeCamera: image size must be positive, got %dx%d" % (self.width_px, self.height_px))
        if not (self.fx_px > 0.0 and self.fy_px > 0.0):
            raise ValueError("PinholeCamera: focal lengths must be positive, got fx=%r fy=%r"
                             % (self.fx_px, self.fy_px))

    @classmethod
    def from_horizontal_fov(cls, width_px: int, height_px: int, hfov_rad: float) -> "PinholeCamera":
        """Square pixels, principal point at the image centre, focal length from the horizontal field of view."""
        if not 0.0 < hfov_rad < math.pi:
            raise ValueError("PinholeCamera: horizontal field of view must be in (0, pi) rad, got %r" % hfov_rad)
        focal = (width_px / 2.0) / math.tan(hfov_rad / 2.0)
        return cls(int(width_px), int(height_px), focal, focal, (width_px - 1) / 2.0, (height_px - 1) / 2.0)

    @property
    def matrix(self) -> np.ndarray:
        """The 3x3 intrinsic matrix K."""
        return np.array([[self.fx_px, 0.0, self.cx_px], [0.0, self.fy_px, self.cy_px], [0.0, 0.0, 1.0]])

    @property
    def has_distortion(self) -> bool:
        return any(c != 0.0 for c in self.distortion)

    @property
    def hfov_rad(self) -> float:
        return 2.0 * math.atan((self.width_px / 2.0) / self.fx_px)

    def footprint_m(self, height_above_ground_m: float) -> Tuple[float, float]:
        """Width and height of the ground area seen straight down from this height (no distortion)."""
        return (height_above_ground_m * self.width_px / self.fx_px,
                height_above_ground_m * self.height_px / self.fy_px)


@dataclass(frozen=True)
class CameraPose:
    """Pose of the UAV body in the world (ENU position in metres, Z-Y-X Euler angles in radians), plus the
    camera's mounting: its offset from the body origin in body axes (the original camera sits 0.0425 m below the
    frame) and its rotation about the body's vertical axis (0: image top towards the body's forward direction;
    +pi/2: image top towards the body's left)."""

    x_m: float
    y_m: float
    z_m: float
    yaw_rad: float = 0.0
    roll_rad: float = 0.0
    pitch_rad: float = 0.0
    camera_offset_body_m: Tuple[float, float, float] = field(default=(0.0, 0.0, 0.0))
    camera_yaw_body_rad: float = 0.0

    def rotation_world_body(self) -> np.ndarray:
        cr, sr = math.cos(self.roll_rad), math.sin(self.roll_rad)
        cp, sp = math.cos(self.pitch_rad), math.sin(self.pitch_rad)
        cy, sy = math.cos(self.yaw_rad), math.sin(self.yaw_rad)
        rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
        ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
        rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
        return rz @ ry @ rx

    def camera_in_world(self) -> Tuple[np.ndarray, np.ndarray]:
        """(R_world_camera, camera centre in the world)."""
        r_wb = self.rotation_world_body()
        centre = np.array([self.x_m, self.y_m, self.z_m]) + r_wb @ np.asarray(self.camera_offset_body_m, float)
        return r_wb @ mount_rotation(self.camera_yaw_body_rad), centre


def ground_to_image_homography(camera: PinholeCamera, pose: CameraPose, ground_z_m: float = 0.0) -> np.ndarray:
    """The 3x3 homography H with pixel ~ H @ (x_world, y_world, 1) for points of the plane z = ground_z_m.

    With R = R_camera_world and t = -R @ centre, a ground point projects as K (R[:, 0] x + R[:, 1] y +
    (R[:, 2] z0 + t)). Raises ValueError when the camera is not above the ground.
    """
    r_wc, centre = pose.camera_in_world()
    if centre[2] <= ground_z_m:
        raise ValueError("camera at z=%.3f m is not above the ground plane z=%.3f m" % (centre[2], ground_z_m))
    r_cw = r_wc.T
    t = -r_cw @ centre
    columns = np.column_stack([r_cw[:, 0], r_cw[:, 1], r_cw[:, 2] * ground_z_m + t])
    return camera.matrix @ columns


def undistort_pixels(camera: PinholeCamera, pixels: np.ndarray) -> np.ndarray:
    """Pixels (N, 2) of a distorted image to the pixels an ideal pinhole camera with the same K would give."""
    pixels = np.asarray(pixels, dtype=np.float64).reshape(-1, 2)
    if not camera.has_distortion:
        return pixels
    import cv2  # only needed for real cameras with distortion

    k = camera.matrix
    points = cv2.undistortPoints(pixels.reshape(-1, 1, 2), k, np.asarray(camera.distortion, float), P=k)
    return points.reshape(-1, 2)


def pixels_to_ground(camera: PinholeCamera, pose: CameraPose, pixels: Sequence, ground_z_m: float = 0.0) -> np.ndarray:
    """World (x, y) in metres (N, 2) where the viewing rays of `pixels` (N, 2) meet the plane z = ground_z_m.

    Rays that do not point down towards the plane give NaN.
    """
    pixels = undistort_pixels(camera, np.asarray(pixels, dtype=np.float64).reshape(-1, 2))
    r_wc, centre = pose.camera_in_world()
    homogeneous = np.column_stack([pixels, np.ones(len(pixels))])
    rays_world = (r_wc @ np.linalg.solve(camera.matrix, homogeneous.T)).T
    with np.errstate(divide="ignore", invalid="ignore"):
        scale = (ground_z_m - centre[2]) / rays_world[:, 2]
    scale = np.where(scale > 0.0, scale, np.nan)
    return centre[:2] + rays_world[:, :2] * scale[:, None]
