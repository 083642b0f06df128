"""Stopping a child process group the way ROS tools expect: a polite signal first (SIGINT lets roslaunch shut its
nodes down; SIGTERM for X servers and viewers), SIGKILL if the group has not ended in time. Used by the rviz
screenshot, the campaign launch runner and the test fixtures, which all start their children in a new session."""
from __future__ import annotations

import os
import signal
import subprocess


def stop_group(proc: subprocess.Popen, first_signal: int = signal.SIGINT, timeout_s: float = 10.0) -> None:
    """Signal the process group of ``proc`` (started with ``start_new_session=True``) and reap it; a group that is
    still there after ``timeout_s`` is killed. A process that has already ended is only reaped."""
    if proc.poll() is None:
        try:
            os.killpg(proc.pid, first_signal)
        except ProcessLookupError:   # ended between poll() and killpg()
            pass
    try:
        proc.wait(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        proc.wait()
