"""The committed rviz configuration shows the map: a headless screenshot under Xvfb has the map's colours."""
import os
import shutil
import sys

import numpy as np
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))


@pytest.mark.skipif(shutil.which("rviz") is None or shutil.which("Xvfb") is None, reason="rviz/Xvfb not installed")
def test_rviz_shows_map_colours(rospy_node, spawn, tmp_path):
    from uav4pe_environments.rviz_screenshot import take_screenshot
    spawn(sys.executable, os.path.join(HERE, "viz_publisher.py"), "map-16A")
    image = take_screenshot(tmp_path / "rviz.png", timeout_s=60)
    assert (tmp_path / "rviz.png").is_file()
    b, g, r = (image[..., i].astype(int) for i in range(3))
    green = np.count_nonzero((g > 120) & (g > r + 60) & (g > b + 60))    # safe cells
    red = np.count_nonzero((r > 120) & (r > g + 60) & (r > b + 60))      # dangerous cells
    blue = np.count_nonzero((b > 150) & (b > r + 60) & (b > g + 30))     # explored cells
    grey = np.count_nonzero((abs(r - g) < 12) & (abs(g - b) < 12) & (r > 120) & (r < 200))  # unexplored cells
    # map-16A has 16 safe and 16 dangerous cells, 28 cells are marked explored here, about 120 stay unexplored;
    # at 180 px/m a cell shows about 1,500 pixels of its colour
    assert green > 12 * 1000, green
    assert red > 12 * 1000, red
    assert blue > 20 * 1000, blue
    assert grey > 80 * 1000, grey
