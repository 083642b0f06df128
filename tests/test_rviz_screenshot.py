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


def _custom_map(path, rows, cols, start, dangerous, target):
    """A map file: boundary frame, unexplored inside, a 3x3 safe block around ``start``, a dangerous block."""
    grid = [["X"] * cols] + [["X"] + ["U"] * (cols - 2) + ["X"] for _ in range(rows - 2)] + [["X"] * cols]
    for r in range(start[0] - 1, start[0] + 2):
        for c in range(start[1] - 1, start[1] + 2):
            grid[r][c] = "G"
    (r0, c0), (r1, c1) = dangerous
    for r in range(r0, r1):
        for c in range(c0, c1):
            grid[r][c] = "R"
    grid[target[0]][target[1]] = "T"
    path.write_text("name: %s\ncell_size_m: 0.25\nstart_cell: %d %d\ngrid:\n%s\n"
                    % (path.stem, start[0], start[1], "\n".join("".join(row) for row in grid)))
    return path


def _masks(image):
    b, g, r = (image[..., i].astype(int) for i in range(3))
    return {
        "green": (g > 120) & (g > r + 60) & (g > b + 60),
        "red": (r > 120) & (r > g + 60) & (r > b + 60),
        "blue": (b > 150) & (b > r + 60) & (b > g + 30),
        "orange": (r > 200) & (g > 90) & (g < 150) & (b < 60),   # the UAV (255, 128, 0), not the path (255, 170, 0)
        "yellow": (r > 200) & (g > 180) & (b < 60),
    }


@pytest.mark.skipif(shutil.which("rviz") is None or shutil.which("Xvfb") is None, reason="rviz/Xvfb not installed")
@pytest.mark.parametrize("rows, cols, start, dangerous, target", [
    (12, 20, (3, 14), ((3, 2), (5, 5)), (3, 17)),      # wider than high, start far from (8, 8)
    (32, 32, (20, 9), ((5, 20), (9, 26)), (27, 28)),   # twice the published size
])
def test_rviz_fits_a_custom_map_at_its_own_start_cell(rospy_node, spawn, tmp_path, rows, cols, start, dangerous,
                                                      target):
    from uav4pe_environments.rviz_screenshot import take_screenshot
    map_path = _custom_map(tmp_path / ("custom%dx%d.map" % (rows, cols)), rows, cols, start, dangerous, target)
    spawn(sys.executable, os.path.join(HERE, "viz_publisher.py"), str(map_path))
    image = take_screenshot(tmp_path / "rviz.png", timeout_s=90, map_name=str(map_path))
    masks = _masks(image)
    # the render area: the background colour (48, 48, 48) of the view
    b, g, r = (image[..., i].astype(int) for i in range(3))
    background = (abs(r - 48) <= 3) & (abs(g - 48) <= 3) & (abs(b - 48) <= 3)
    by = np.nonzero(background.mean(axis=1) > 0.3)[0]   # rows and columns that are mostly view background
    bx = np.nonzero(background.mean(axis=0) > 0.3)[0]
    top, bottom, left, right_edge = by.min(), by.max(), bx.min(), bx.max()
    inside = np.zeros_like(background)
    inside[top:bottom + 1, left:right_edge + 1] = True
    # the map's unexplored cells (grey) lie wholly inside the render area, not cut at its edges
    grey = (abs(r - g) < 12) & (abs(g - b) < 12) & (r > 125) & (r < 160) & inside
    cell_px = 0.95 * 0.25 * 60
    grey &= (grey.sum(axis=0) > 3 * cell_px)[np.newaxis, :]   # the map's columns, not the legend's grey swatch
    gy, gx = np.nonzero(grey)
    assert len(gy) > 0.5 * (rows - 2) * (cols - 2) * 0.6 * cell_px ** 2
    assert gy.min() > top + 5 and gy.max() < bottom - 5 and gx.min() > left + 5 and gx.max() < right_edge - 5
    # the UAV (published over the map's start cell) is drawn inside the safe block around the start cell
    on_map = inside.copy()
    on_map[:, gx.max() + 1:] = False   # not the legend's swatches right of the map
    oy, ox = np.nonzero(masks["orange"] & on_map)
    sy, sx = np.nonzero(masks["green"] & on_map)
    assert len(oy) > 20
    assert sx.min() < np.median(ox) < sx.max() and sy.min() < np.median(oy) < sy.max()
    # the legend's swatches right of the map: green, red and yellow among them
    for colour in ("green", "red", "yellow"):
        assert np.count_nonzero(masks[colour][:, gx.max() + 5:]) > 50, colour


@pytest.mark.skipif(shutil.which("rviz") is None or shutil.which("Xvfb") is None, reason="rviz/Xvfb not installed")
def test_an_x_server_lost_under_rviz_is_retried_on_a_new_display(rospy_node, spawn, tmp_path, monkeypatch, capfd):
    """The first Xvfb is stopped as soon as it answers (the X server gone from under rviz, whatever the cause): rviz
    cannot connect, the attempt is repeated on a new display and the picture is still taken."""
    import signal

    from uav4pe_environments import rviz_screenshot
    from uav4pe_environments.processes import stop_group
    started = []
    real_start = rviz_screenshot._start_xvfb

    def start_then_lose_the_first(width, height):
        proc, display = real_start(width, height)
        started.append(display)
        if len(started) == 1:
            stop_group(proc, signal.SIGTERM)
        return proc, display

    monkeypatch.setattr(rviz_screenshot, "_start_xvfb", start_then_lose_the_first)
    spawn(sys.executable, os.path.join(HERE, "viz_publisher.py"), "map-16A")
    image = rviz_screenshot.take_screenshot(tmp_path / "rviz.png", timeout_s=90)
    assert len(started) == 2 and (tmp_path / "rviz.png").is_file()
    assert "trying again on a new display" in capfd.readouterr().err
    b, g, r = (image[..., i].astype(int) for i in range(3))
    assert np.count_nonzero((g > 120) & (g > r + 60) & (g > b + 60)) > 12 * 1000   # the map is drawn


def test_a_display_that_never_answers_is_not_retried_forever(monkeypatch, tmp_path):
    from uav4pe_environments import rviz_screenshot
    calls = []

    def lost(width, height):
        calls.append(1)
        raise rviz_screenshot.DisplayLost("Xvfb on :99 exited with status 1")

    monkeypatch.setattr(rviz_screenshot, "_start_xvfb", lost)
    monkeypatch.setattr(rviz_screenshot.shutil, "which", lambda tool: "/usr/bin/" + tool)
    with pytest.raises(RuntimeError, match="gave up after 3 attempts"):
        rviz_screenshot.take_screenshot(tmp_path / "rviz.png", timeout_s=30)
    assert len(calls) == 3 and not (tmp_path / "rviz.png").exists()
