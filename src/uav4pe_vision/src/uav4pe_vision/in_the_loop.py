"""The emulated camera and the vision pipeline on a simulated clock, for the headless mission simulator.

`VisionInTheLoop.process(now_s, ...)` is called once per navigation tick with the UAV's true pose; when a frame is
due (every 1/rate_hz seconds of simulated time) it renders the view, runs the pipeline and returns the result,
otherwise it returns None. The simulator has the UAV's pose only at navigation ticks, so a rate above the tick
rate yields one frame per tick. Wall-clock time spent is accumulated in `wall_time_s` for the slowdown report.
"""
import math
import time
from typing import Optional

import numpy as np

from uav4pe_environments.camera import CameraConfig, DownwardCamera
from uav4pe_environments.schedule import Periodic
from uav4pe_vision.pipeline import VisionConfig, VisionPipeline, VisionResult

MIN_CAMERA_HEIGHT_M = 0.05  # a landed UAV's camera still sees the ground from its mounting height
#: camera frames per second of simulated time in the simulation harnesses (headless and ROS simulation.launch's
#: camera_rate): every other navigation tick. At 1 m/s the UAV moves 0.4 m between frames while the view at the
#: exploring altitude is about 1.6 m wide, so the 0.2 m marker is in several whole frames; it halves the camera's
#: cost against one frame per tick.
DEFAULT_RATE_HZ = 2.5


class VisionInTheLoop:
    def __init__(self, grid_map, rate_hz: float = DEFAULT_RATE_HZ, camera_config: CameraConfig = CameraConfig(),
                 vision_config: Optional[VisionConfig] = None, seed: int = 0):
        if not (rate_hz > 0.0 and math.isfinite(rate_hz)):
            raise ValueError("vision in the loop: rate_hz must be a positive number, got %r" % (rate_hz,))
        self.camera = DownwardCamera.from_grid_map(grid_map, camera_config, np.random.default_rng(seed))
        if vision_config is None:
            vision_config = VisionConfig(cell_size_m=grid_map.cell_size_m, start_cell=tuple(grid_map.start_cell))
        self.pipeline = VisionPipeline(self.camera.camera, vision_config)
        self.rate_hz = float(rate_hz)
        self.schedule = Periodic.from_rate(self.rate_hz, what="vision in the loop: rate_hz")
        self.period_s = self.schedule.period_s
        self._next_frame = 0  # index of the next frame time
        self.frames = 0
        self.wall_time_s = 0.0

    def process(self, now_s: float, x_m: float, y_m: float, z_m: float, yaw_rad: float = 0.0) -> Optional[VisionResult]:
        """The vision result of the frame due at `now_s`, or None when no frame is due yet."""
        frame = self.schedule.latest_index(now_s)
        if frame is None or frame < self._next_frame:
            return None
        self._next_frame = frame + 1
        start = time.perf_counter()
        pose = self.camera.pose(x_m, y_m, max(z_m, MIN_CAMERA_HEIGHT_M), yaw_rad)
        result = self.pipeline.process(self.camera.render(pose), pose)
        self.wall_time_s += time.perf_counter() - start
        self.frames += 1
        return result
