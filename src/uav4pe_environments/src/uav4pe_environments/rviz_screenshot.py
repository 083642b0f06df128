"""Take a screenshot of rviz with the UAV4PE view, headless, under Xvfb.

    python -m uav4pe_environments.rviz_screenshot OUT.png [--map MAP | --config FILE.rviz] [--timeout-s 40]

With ``--map`` the view is the shipped one fitted to that map (``rviz_view``), as ``rviz:=true`` shows it.

Needs a running ROS master (ROS_MASTER_URI) with the navigation topics being published. Starts its own Xvfb on a
free display (checked with a client: xdpyinfo), starts rviz, and grabs the screen (ImageMagick `import`) until two
consecutive frames agree and show the map (several colours), or the timeout passes; an X server lost under rviz is
retried on a new display. Exits 0 and writes OUT.png on success, 1 with a message otherwise.
"""
import argparse
import os
import pathlib
import shutil
import signal
import subprocess
import sys
import tempfile
import time

import numpy as np

from uav4pe_environments import resources
from uav4pe_environments.processes import stop_group


def default_config():
    """The shipped mission view (rviz/uav4pe.rviz in the package's catkin share folder)."""
    return resources.find("uav4pe_environments", "rviz", "uav4pe.rviz")


class DisplayLost(RuntimeError):
    """The X server went away or never answered: the attempt is worth repeating on a new display."""


def _display_answers(display):
    """Whether an X server answers on ``display`` (xdpyinfo, from x11-utils, exits 0 then)."""
    env = dict(os.environ, DISPLAY=display)
    try:
        return subprocess.run(["xdpyinfo"], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                              timeout=10).returncode == 0
    except subprocess.TimeoutExpired:
        return False


def _start_xvfb(width, height, ready_timeout_s=20.0):
    """Xvfb on a display number it picks itself (-displayfd), so parallel runs never collide; returned once a client
    can connect to it. Xvfb prints the number once its sockets are bound, yet a CI run once saw rviz fail to connect
    to the display Xvfb had named ("could not connect to display :0"; not reproduced here, e.g. a socket file
    shared with another X server's shutdown), so the display is checked with a client, and an Xvfb that exits or
    never answers raises DisplayLost."""
    read_fd, write_fd = os.pipe()
    proc = subprocess.Popen(["Xvfb", "-displayfd", str(write_fd), "-screen", "0", "%dx%dx24" % (width, height),
                             "-nolisten", "tcp"], pass_fds=(write_fd,), stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    os.close(write_fd)
    with os.fdopen(read_fd) as pipe:
        display = pipe.readline().strip()
    if not display:
        stop_group(proc, signal.SIGTERM)
        raise DisplayLost("Xvfb did not start (exit status %s)" % proc.returncode)
    display = ":" + display
    deadline = time.monotonic() + ready_timeout_s
    while not _display_answers(display):
        if proc.poll() is not None or time.monotonic() > deadline:
            stop_group(proc, signal.SIGTERM)
            raise DisplayLost("Xvfb on %s %s" % (display, "exited with status %s" % proc.returncode
                                                    if proc.returncode is not None else "never answered"))
        time.sleep(0.1)
    return proc, display


def _grab(display, path):
    env = dict(os.environ, DISPLAY=display)
    result = subprocess.run(["import", "-window", "root", str(path)], env=env, capture_output=True, timeout=20)
    if result.returncode != 0:
        return None
    import cv2
    return cv2.imread(str(path))


def _colourful(image):
    """Whether the frame shows a rendered scene: enough pixels that are strongly green and strongly red."""
    b, g, r = (image[..., i].astype(int) for i in range(3))
    green = np.count_nonzero((g > 120) & (g > r + 60) & (g > b + 60))
    red = np.count_nonzero((r > 120) & (r > g + 60) & (r > b + 60))
    return green > 500 and red > 50


def _log_tail(path, lines=12):
    try:
        return "".join(pathlib.Path(path).read_text(errors="replace").splitlines(True)[-lines:])
    except OSError:
        return ""


def _attempt(out_path, config, deadline, width, height, log_path):
    """One Xvfb and one rviz until the picture is taken (returns it) or the deadline; DisplayLost when the X server
    went away under rviz."""
    xvfb, display = _start_xvfb(width, height)
    rviz = None
    try:
        env = dict(os.environ, DISPLAY=display)
        with open(log_path, "w") as log:
            rviz = subprocess.Popen(["rviz", "-d", str(config)], env=env, stdout=log, stderr=subprocess.STDOUT,
                                    start_new_session=True)
        previous = None
        with tempfile.TemporaryDirectory() as tmp:
            frame_path = pathlib.Path(tmp) / "frame.png"
            while time.monotonic() < deadline:
                if rviz.poll() is not None:
                    tail = _log_tail(log_path)
                    if xvfb.poll() is not None or "could not connect to display" in tail:
                        raise DisplayLost("rviz lost the X server on %s (rviz exit status %s, Xvfb %s)"
                                          % (display, rviz.returncode, "gone" if xvfb.poll() is not None
                                             else "running"))
                    raise RuntimeError("rviz exited with code %s (log: %s):\n%s" % (rviz.returncode, log_path, tail))
                image = _grab(display, frame_path)
                if image is not None and _colourful(image):
                    if previous is not None and previous.shape == image.shape and \
                            np.mean(np.abs(previous.astype(int) - image.astype(int))) < 1.0:
                        tmp_out = pathlib.Path(str(out_path) + ".part.png")
                        shutil.copy(frame_path, tmp_out)
                        os.replace(tmp_out, out_path)
                        return image
                    previous = image
                time.sleep(0.5)
        raise RuntimeError("rviz did not show the map within the time given (log: %s):\n%s"
                           % (log_path, _log_tail(log_path)))
    finally:
        for proc in (rviz, xvfb):
            if proc is not None:
                stop_group(proc, signal.SIGTERM)


def take_screenshot(out_path, config=None, timeout_s=40.0, width=1280, height=1024, map_name=None, attempts=3):
    """Write OUT.png once rviz shows the map (see the module's docstring) and return the image. An X server lost
    under rviz (DisplayLost) is retried on a new display, up to ``attempts`` times within ``timeout_s``."""
    if map_name is not None and config is None:
        from uav4pe_environments.maps import load_map
        from uav4pe_environments.rviz_view import write_view
        config = write_view(load_map(map_name), pathlib.Path(tempfile.mkdtemp(prefix="uav4pe-rviz-")) / "view.rviz")
    config = pathlib.Path(config) if config else default_config()
    if not config.is_file():
        raise FileNotFoundError("rviz configuration not found: %s" % config)
    for tool in ("Xvfb", "xdpyinfo", "rviz", "import"):
        if shutil.which(tool) is None:
            raise RuntimeError("%s is not installed (run ./setup.sh)" % tool)
    deadline = time.monotonic() + timeout_s
    log_path = os.path.join(os.environ.get("ROS_HOME", tempfile.gettempdir()), "rviz_screenshot.log")
    attempt = 1
    while True:
        try:
            return _attempt(out_path, config, deadline, width, height, log_path)
        except DisplayLost as err:
            if attempt >= attempts or time.monotonic() >= deadline:
                raise RuntimeError("%s; gave up after %d attempts" % (err, attempt)) from err
            print("rviz_screenshot: %s; trying again on a new display" % err, file=sys.stderr, flush=True)
            attempt += 1


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("out", help="PNG file to write")
    parser.add_argument("--config", help="rviz configuration (default: the package's uav4pe.rviz)")
    parser.add_argument("--map", help="fit the shipped view to this map (name or .map file)")
    parser.add_argument("--timeout-s", type=float, default=40.0)
    args = parser.parse_args(argv)
    try:
        take_screenshot(args.out, args.config, args.timeout_s, map_name=args.map)
    except (RuntimeError, FileNotFoundError, subprocess.TimeoutExpired) as err:
        print("rviz_screenshot: %s" % err, file=sys.stderr)
        return 1
    print("rviz_screenshot: wrote %s" % args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
