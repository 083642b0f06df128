"""The emulator's downward camera: an RGB image of the map as the UAV's camera would see it from its pose.

The ground is drawn once, at construction, into a texture with one pixel block per map cell (a few resolution levels
of it), and each frame is a single perspective warp of the right level through the ground-to-image homography of
the pinhole model (uav4pe_environments.camera_model). That keeps a 256x192 frame well under a millisecond of warp.

What the ground looks like (it stands for the original Gazebo scene, section 8 of the reference):
- dangerous cells: a red carpet; safe cells: a green carpet (both with a woven-looking brightness texture);
- every other cell (unexplored, explored, target, start): a neutral grey-beige floor with a speckle texture and
  faint seams between the cells, so the ground moves visibly under the camera;
- boundary cells: a darker floor; beyond the map: an even darker surround;
- the target cell: an ArUco marker (5x5 dictionary, id 0, 0.2 m black square) on a white board, as the original
  `aruco_5x5` Gazebo model (0.2046 m board). The marker's top edge points to +x (map row 0) and its left edge to +y.

Defaults follow the original Gazebo `oak_d_RGB` sensor (the simulated OAK-D Lite preview): 256x192 pixels, horizontal
field of view 1.166746 rad (focal length 193.9 px), 25 Hz, additive Gaussian noise of standard deviation 0.03 of
the full scale. The noise comes from the injected numpy Generator, so the same seed gives the same frames.
"""
import math
from dataclasses import dataclass
from typing import Optional, Sequence, Tuple

import numpy as np

from uav4pe_environments.camera_model import CameraPose, PinholeCamera, ground_to_image_homography

# Cell codes (the original's; the same constants as uav4pe_msgs/Map).
TARGET, UNEXPLORED, SAFE, EXPLORED, BOUNDARY, DANGEROUS = 2, 1, 0, -1, -2, -3

# Base colours (RGB). Red and green are the carpets; the floor is deliberately unsaturated so that the HSV surface
# classifier of uav4pe_vision reads it as "unknown".
FLOOR_RGB = (150, 144, 132)
BOUNDARY_RGB = (88, 86, 84)
OUTSIDE_RGB = (48, 48, 50)
RED_CARPET_RGB = (178, 32, 38)
GREEN_CARPET_RGB = (52, 150, 62)
MARKER_BOARD_RGB = (235, 235, 232)
MARKER_BLACK_RGB = (22, 22, 24)


@dataclass(frozen=True)
class CameraConfig:
    """Settings of the emulated downward camera.

    width_px, height_px: image size; hfov_rad: horizontal field of view (focal length follows, square pixels);
    rate_hz: frame rate the camera node publishes at; noise_std: standard deviation of the additive Gaussian pixel
    noise in 8-bit units (0 disables it); texture_px_per_m: resolution of the finest ground texture level;
    marker_length_m: side of the marker's black square; marker_board_m: side of the white board it is printed on;
    marker_id / aruco_dictionary: the ArUco marker drawn on the target cell (OpenCV predefined dictionary name);
    camera_offset_body_m: camera position in the body frame (FLU), metres; camera_yaw_body_rad: camera rotation
    about the body's vertical axis (0: image top forward, see uav4pe_environments.camera_model.CameraPose).
    """

    width_px: int = 256
    height_px: int = 192
    hfov_rad: float = 1.166746
    rate_hz: float = 25.0
    noise_std: float = 0.03 * 255.0
    texture_px_per_m: float = 400.0
    marker_length_m: float = 0.2
    marker_board_m: float = 0.24
    marker_id: int = 0
    aruco_dictionary: str = "DICT_5X5_250"
    camera_offset_body_m: Tuple[float, float, float] = (0.0, 0.0, 0.0)
    camera_yaw_body_rad: float = 0.0

    def __post_init__(self):
        checks = [
            (self.width_px >= 16 and self.height_px >= 16, "width_px and height_px must be at least 16"),
            (0.0 < self.hfov_rad < math.pi, "hfov_rad must be in (0, pi)"),
            (self.rate_hz > 0.0, "rate_hz must be positive"),
            (self.noise_std >= 0.0, "noise_std must be >= 0"),
            (self.texture_px_per_m >= 40.0, "texture_px_per_m must be >= 40"),
            (0.0 < self.marker_length_m <= self.marker_board_m, "need 0 < marker_length_m <= marker_board_m"),
            (self.marker_id >= 0, "marker_id must be >= 0"),
        ]
        for ok, message in checks:
            if not ok:
                raise ValueError("CameraConfig: %s (got %r)" % (message, self))

    def pinhole(self) -> PinholeCamera:
        return PinholeCamera.from_horizontal_fov(self.width_px, self.height_px, self.hfov_rad)


def aruco_dictionary(name: str):
    """The OpenCV predefined ArUco dictionary called `name` (e.g. "DICT_5X5_250"); ValueError if unknown."""
    import cv2

    if not name.startswith("DICT_") or not hasattr(cv2.aruco, name):
        raise ValueError("unknown ArUco dictionary %r (expected an OpenCV name such as DICT_5X5_250)" % name)
    return cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, name))


def _cell_affine(cell_size_m: float, start_cell: Tuple[int, int]) -> np.ndarray:
    """3x3 affine: (col, row, 1) in continuous cell units (cell centres at integers) -> (x, y, 1) in the world.

    Taken from uav4pe_environments.geometry at three cell centres, so the camera follows the navigation's convention.
    """
    from uav4pe_environments.geometry import cell_to_world

    def world(row, col):
        return np.array(cell_to_world(row, col, cell_size_m=cell_size_m, origin_cell=start_cell), dtype=float)

    origin = world(0, 0)
    per_col = world(0, 1) - origin
    per_row = world(1, 0) - origin
    return np.array([[per_col[0], per_row[0], origin[0]],
                     [per_col[1], per_row[1], origin[1]],
                     [0.0, 0.0, 1.0]])


class DownwardCamera:
    """Renders rgb8 frames (height, width, 3) of a cell grid seen by a downward camera at a given pose."""

    MARGIN_CELLS = 2  # surround drawn beyond the map so that views near the edge show "outside", not the border

    def __init__(self, cells: np.ndarray, cell_size_m: float = 0.25, start_cell: Tuple[int, int] = (8, 8),
                 config: CameraConfig = CameraConfig(), rng: Optional[np.random.Generator] = None):
        cells = np.asarray(cells)
        if cells.ndim != 2 or cells.size == 0:
            raise ValueError("DownwardCamera: cells must be a non-empty 2-D grid, got shape %r" % (cells.shape,))
        if not cell_size_m > 0.0:
            raise ValueError("DownwardCamera: cell_size_m must be positive, got %r" % cell_size_m)
        self.config = config
        self.camera = config.pinhole()
        self.cell_size_m = float(cell_size_m)
        self._rng = rng if rng is not None else np.random.default_rng(0)
        self._noise = (_NoiseBank(self.camera.height_px, self.camera.width_px, config.noise_std, self._rng)
                       if config.noise_std > 0.0 else None)
        cells_per_px = _cell_affine(cell_size_m, tuple(start_cell))
        base_ppc = max(4, int(round(config.texture_px_per_m * cell_size_m)))
        texture = _draw_ground(cells, base_ppc, self.MARGIN_CELLS, base_ppc / cell_size_m, config, self._rng)
        # Levels of halving resolution, so the warp never minifies a fine texture by much (no aliasing shimmer).
        self._levels = []
        ppc = base_ppc
        while True:
            if ppc == base_ppc:
                image = texture
            else:
                import cv2
                size = ((cells.shape[1] + 2 * self.MARGIN_CELLS) * ppc, (cells.shape[0] + 2 * self.MARGIN_CELLS) * ppc)
                image = cv2.resize(texture, size, interpolation=cv2.INTER_AREA)
            self._levels.append((ppc / cell_size_m, image, cells_per_px @ _texture_to_cells(ppc, self.MARGIN_CELLS)))
            if ppc < 16 or ppc % 2:
                break
            ppc //= 2

    @classmethod
    def from_grid_map(cls, grid_map, config: CameraConfig = CameraConfig(),
                      rng: Optional[np.random.Generator] = None) -> "DownwardCamera":
        """A camera over a uav4pe_environments.maps.GridMap."""
        return cls(grid_map.cells, grid_map.cell_size_m, tuple(grid_map.start_cell), config, rng)

    def pose(self, x_m: float, y_m: float, z_m: float, yaw_rad: float = 0.0, roll_rad: float = 0.0,
             pitch_rad: float = 0.0) -> CameraPose:
        """A CameraPose of the body at this position and attitude, with this camera's mounting offset."""
        return CameraPose(x_m, y_m, z_m, yaw_rad, roll_rad, pitch_rad, self.config.camera_offset_body_m,
                          self.config.camera_yaw_body_rad)

    def render(self, pose: CameraPose, noise: bool = True) -> np.ndarray:
        """The rgb8 frame seen from `pose` (ground at z = 0). ValueError if the camera is not above the ground."""
        import cv2

        image_from_world = ground_to_image_homography(self.camera, pose, 0.0)
        _, centre = pose.camera_in_world()
        ground_px_per_m = self.camera.fx_px / centre[2]
        level = self._levels[-1]
        for candidate in self._levels:  # coarsest level still at least as fine as the view
            if candidate[0] >= ground_px_per_m:
                level = candidate
        _, texture, world_from_texture = level
        texture_from_image = np.linalg.inv(image_from_world @ world_from_texture)
        frame = cv2.warpPerspective(texture, texture_from_image, (self.camera.width_px, self.camera.height_px),
                                    flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP, borderMode=cv2.BORDER_CONSTANT,
                                    borderValue=OUTSIDE_RGB)
        if noise and self._noise is not None:
            frame = self._noise.apply(frame)
        return frame

    def camera_info(self) -> dict:
        """The fields of a sensor_msgs/CameraInfo for this camera (plumb_bob, no distortion)."""
        k = self.camera.matrix
        p = np.hstack([k, np.zeros((3, 1))])
        return {"width": self.camera.width_px, "height": self.camera.height_px, "distortion_model": "plumb_bob",
                "D": [0.0] * 5, "K": k.flatten().tolist(), "R": np.eye(3).flatten().tolist(),
                "P": p.flatten().tolist()}


def add_gaussian_noise(image: np.ndarray, std: float, rng: np.random.Generator) -> np.ndarray:
    """`image` (uint8) plus fresh zero-mean Gaussian noise of standard deviation `std` (8-bit units), clipped."""
    noise = rng.standard_normal(image.shape, dtype=np.float32)
    noisy = image.astype(np.float32) + noise * np.float32(std)
    return np.clip(noisy, 0.0, 255.0, out=noisy).astype(np.uint8)


class _NoiseBank:
    """Per-frame Gaussian pixel noise at a fraction of the cost of drawing it fresh.

    One field of twice the frame size is drawn once; each frame adds a window of it at an offset drawn from the
    rng. Successive frames thus get shifted copies of one field, which a detector cannot exploit at these sizes
    (the shift is random over a whole frame) and which costs about 0.3 ms instead of about 3 ms per 256x192 frame.
    """

    def __init__(self, height_px: int, width_px: int, std: float, rng: np.random.Generator):
        field = rng.standard_normal((2 * height_px, 2 * width_px, 3)) * std
        self._field = np.clip(np.rint(field), -255, 255).astype(np.int16)
        self._rng = rng

    def apply(self, image: np.ndarray) -> np.ndarray:
        h, w = image.shape[:2]
        top = int(self._rng.integers(0, self._field.shape[0] - h + 1))
        left = int(self._rng.integers(0, self._field.shape[1] - w + 1))
        noisy = image.astype(np.int16)
        noisy += self._field[top:top + h, left:left + w]
        return np.clip(noisy, 0, 255, out=noisy).astype(np.uint8)


def _texture_to_cells(ppc: int, margin_cells: int) -> np.ndarray:
    """3x3 affine: texture pixel (u, v, 1) -> (col, row, 1) in cell units with cell centres at integers."""
    scale = 1.0 / ppc
    offset = -((ppc - 1) / 2.0) * scale - margin_cells
    return np.array([[scale, 0.0, offset], [0.0, scale, offset], [0.0, 0.0, 1.0]])


def _smooth_noise(shape: Tuple[int, int], cell_px: int, rng: np.random.Generator) -> np.ndarray:
    """Zero-mean, unit-ish low-frequency noise: random values on a coarse grid, bicubically enlarged."""
    import cv2

    coarse = rng.standard_normal((max(2, shape[0] // cell_px + 2), max(2, shape[1] // cell_px + 2))).astype(np.float32)
    big = cv2.resize(coarse, (coarse.shape[1] * cell_px, coarse.shape[0] * cell_px), interpolation=cv2.INTER_CUBIC)
    return big[:shape[0], :shape[1]]


def _draw_ground(cells: np.ndarray, ppc: int, margin: int, px_per_m: float, config: CameraConfig,
                 rng: np.random.Generator) -> np.ndarray:
    """The ground texture (rgb8) at `ppc` pixels per cell, with `margin` cells of surround on every side."""
    rows, cols = cells.shape
    padded = np.full((rows + 2 * margin, cols + 2 * margin), np.iinfo(np.int16).min, dtype=np.int16)
    padded[margin:margin + rows, margin:margin + cols] = cells
    colours = {DANGEROUS: RED_CARPET_RGB, SAFE: GREEN_CARPET_RGB, BOUNDARY: BOUNDARY_RGB}
    palette = np.empty(padded.shape + (3,), dtype=np.float32)
    palette[:] = OUTSIDE_RGB
    inside = padded != np.iinfo(np.int16).min
    palette[inside] = FLOOR_RGB
    for code, rgb in colours.items():
        palette[padded == code] = rgb
    base = np.repeat(np.repeat(palette, ppc, axis=0), ppc, axis=1)
    h, w = base.shape[:2]

    # Brightness texture: a low-frequency mottling plus fine speckle, multiplicative so the hue stays put.
    mottle = _smooth_noise((h, w), max(2, ppc // 3), rng)
    speckle = rng.standard_normal((h, w)).astype(np.float32)
    carpet = np.isin(np.repeat(np.repeat(padded, ppc, axis=0), ppc, axis=1), (DANGEROUS, SAFE))
    gain = np.float32(1.0) + np.float32(0.06) * mottle + np.where(carpet, np.float32(0.07), np.float32(0.04)) * speckle
    # Faint seams between cells (a tiled floor / carpet tiles), 1/50 of a cell wide.
    seam = max(1, ppc // 50)
    offsets = np.arange(h) % ppc
    gain[offsets < seam, :] *= 0.82
    gain[:, np.arange(w) % ppc < seam] *= 0.82
    shaded = base * gain[:, :, None]
    texture = np.clip(shaded, 0.0, 255.0, out=shaded).astype(np.uint8)

    for r, c in zip(*np.nonzero(cells == TARGET)):
        _draw_marker(texture, (r + margin) * ppc, (c + margin) * ppc, ppc, px_per_m, config)
    return texture


def _draw_marker(texture: np.ndarray, top: int, left: int, ppc: int, px_per_m: float, config: CameraConfig) -> None:
    """Paint the white board and the ArUco marker centred in the cell whose top-left texture pixel is given."""
    import cv2

    board_px = min(ppc, int(round(config.marker_board_m * px_per_m)))
    marker_px = min(board_px, int(round(config.marker_length_m * px_per_m)))
    board_top = top + (ppc - board_px) // 2
    board_left = left + (ppc - board_px) // 2
    texture[board_top:board_top + board_px, board_left:board_left + board_px] = MARKER_BOARD_RGB
    marker = cv2.aruco.generateImageMarker(aruco_dictionary(config.aruco_dictionary), config.marker_id, marker_px, 1)
    rgb = np.where(marker[:, :, None] > 127, np.array(MARKER_BOARD_RGB, np.uint8), np.array(MARKER_BLACK_RGB, np.uint8))
    m_top = top + (ppc - marker_px) // 2
    m_left = left + (ppc - marker_px) // 2
    texture[m_top:m_top + marker_px, m_left:m_left + marker_px] = rgb
