"""The camera and vision pipeline on a simulated clock (the headless simulator's vision option)."""
import pytest

from uav4pe_environments.maps import load_map
from uav4pe_environments.geometry import cell_to_world
from uav4pe_vision.in_the_loop import VisionInTheLoop
from uav4pe_vision.surface import SurfaceType


@pytest.fixture(scope="module")
def grid_map():
    return load_map("map-16A")


def test_frames_come_at_the_rate_of_simulated_time(grid_map):
    loop = VisionInTheLoop(grid_map, rate_hz=5.0)
    x, y = cell_to_world(3, 3)
    results = [loop.process(0.1 * k, x, y, 1.2) for k in range(10)]  # a 10 Hz caller over 1 s
    assert [r is not None for r in results] == [True, False] * 5
    assert loop.frames == 5 and loop.wall_time_s > 0.0
    assert all(r.target is not None and (r.target.cell_row, r.target.cell_col) == (3, 3) for r in results if r)


def test_surface_and_landed_camera(grid_map):
    loop = VisionInTheLoop(grid_map, rate_hz=5.0, seed=1)
    assert loop.process(0.0, *cell_to_world(8, 8), 1.2).surface.surface_type == SurfaceType.SAFE
    landed = loop.process(0.2, *cell_to_world(8, 2), 0.0)  # on the ground: rendered from the camera's height
    assert landed.surface.surface_type == SurfaceType.DANGEROUS


def test_bad_rate_is_rejected(grid_map):
    with pytest.raises(ValueError, match="rate_hz"):
        VisionInTheLoop(grid_map, rate_hz=0.0)
