"""Workspace-wide pytest fixtures: a private ROS master on a free port, a rospy node in the test process, and a
process spawner that never leaves a process behind.

Each test session starts its own master (never the fixed 11311), so two test runs can share the machine.

Hypothesis profiles (property tests take their number of examples from the profile, never from the test), named
by HYPOTHESIS_PROFILE: ``quick`` (the default, what the test command runs: 150 examples per property,
derandomized so that a run is repeatable) and ``deep`` (5000 examples per property, a fresh random search each
run; a failure prints the ``@reproduce_failure`` blob), e.g. ``HYPOTHESIS_PROFILE=deep ./test.sh -k properties``.
"""
import os
import signal
import socket
import subprocess
import time

import pytest
from hypothesis import HealthCheck, settings

from uav4pe_environments.processes import stop_group

HYPOTHESIS_PROFILES = {
    "quick": dict(max_examples=150, derandomize=True, database=None),
    "deep": dict(max_examples=5000, print_blob=True),
}
for _name, _values in HYPOTHESIS_PROFILES.items():
    # The properties fly whole missions: slow examples and filtered maps are expected, not a health problem.
    settings.register_profile(_name, deadline=None,
                              suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much], **_values)
_profile = os.environ.get("HYPOTHESIS_PROFILE", "quick")
if _profile not in HYPOTHESIS_PROFILES:
    raise pytest.UsageError("HYPOTHESIS_PROFILE=%s is not a profile (known: %s)"
                            % (_profile, ", ".join(HYPOTHESIS_PROFILES)))
settings.load_profile(_profile)


def free_port():
    """A TCP port on loopback that is free right now."""
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def _master_ready(uri):
    import rosgraph
    master = rosgraph.Master("/pytest_probe", master_uri=uri)
    try:
        master.getPid()
        master.lookupNode("/rosout")
        return True
    except Exception:  # the master is not up yet: any connection or lookup error means "not ready"
        return False


def wait_for(condition, timeout_s, period_s=0.05, what="condition"):
    """Poll `condition()` until it is truthy or `timeout_s` passes; return its value or fail the test."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        value = condition()
        if value:
            return value
        time.sleep(period_s)
    pytest.fail("timed out after %.1f s waiting for %s" % (timeout_s, what))


@pytest.fixture(scope="session")
def ros_master(tmp_path_factory):
    """Start roscore on a free port for this test session; yields its URI and sets ROS_MASTER_URI."""
    ros_home = str(tmp_path_factory.mktemp("ros_home"))
    saved = {k: os.environ.get(k) for k in ("ROS_MASTER_URI", "ROS_HOME", "ROS_IP")}
    for _attempt in range(5):
        port = free_port()
        uri = "http://127.0.0.1:%d" % port
        env = dict(os.environ, ROS_MASTER_URI=uri, ROS_IP="127.0.0.1", ROS_HOME=ros_home)
        env.pop("ROS_HOSTNAME", None)
        log = open(os.path.join(ros_home, "roscore-%d.log" % port), "w")
        proc = subprocess.Popen(["roscore", "-p", str(port)], env=env, stdout=log, stderr=subprocess.STDOUT,
                                start_new_session=True)
        deadline = time.monotonic() + 20
        while proc.poll() is None and time.monotonic() < deadline and not _master_ready(uri):
            time.sleep(0.05)
        if proc.poll() is not None or not _master_ready(uri):
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
            log.close()
            continue  # the port was taken between free_port() and roscore: try another one
        os.environ.update(ROS_MASTER_URI=uri, ROS_IP="127.0.0.1", ROS_HOME=ros_home)
        try:
            yield uri
        finally:
            stop_group(proc, signal.SIGINT)
            log.close()
            for key, value in saved.items():
                if value is None:
                    os.environ.pop(key, None)
                else:
                    os.environ[key] = value
        return
    pytest.fail("could not start a private ROS master after 5 attempts")


@pytest.fixture(scope="session")
def rospy_node(ros_master):
    """rospy initialised once in this test process (rospy allows one init per process)."""
    import rospy
    rospy.init_node("pytest_%d" % os.getpid(), anonymous=True, disable_signals=True)
    yield rospy
    rospy.signal_shutdown("pytest session finished")


@pytest.fixture
def spawn(ros_master):
    """Start processes against the private master; all are stopped (SIGINT, then SIGKILL) after the test."""
    procs = []

    def _spawn(*cmd, **kwargs):
        kwargs.setdefault("stdout", subprocess.PIPE)
        kwargs.setdefault("stderr", subprocess.STDOUT)
        proc = subprocess.Popen(list(cmd), env=dict(os.environ), start_new_session=True, **kwargs)
        procs.append(proc)
        return proc

    yield _spawn
    for proc in procs:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGINT)   # all at once, so that they shut down side by side
    for proc in procs:
        stop_group(proc, signal.SIGINT)
