"""Network exposure: the environment (env.sh, through uav4pe_environments' catkin environment hook) puts ROS on
loopback unless the user chose an address, and during a launch of each mode with its default arguments no process
of the launch listens on anything but loopback (TCP servers and bound UDP sockets: the master, rosout, every node's
XML-RPC and TCPROS servers, the MAVLink link and the PX4 emulator)."""
import ipaddress
import os
import pathlib
import signal
import socket
import subprocess
import time

import psutil
import pytest

from conftest import free_port

ROOT = pathlib.Path(__file__).resolve().parents[1]
CLEAN = {k: v for k, v in os.environ.items() if k not in ("ROS_IP", "ROS_HOSTNAME", "ROS_ETC_DIR", "ROS_MASTER_URI")}


def _env_after_sourcing(extra):
    result = subprocess.run(["bash", "-c", "source ./env.sh >/dev/null && env"], cwd=ROOT, capture_output=True,
                            text=True, env=dict(CLEAN, **extra), timeout=60)
    assert result.returncode == 0, result.stderr
    return dict(line.split("=", 1) for line in result.stdout.splitlines() if "=" in line)


def test_env_sets_loopback_unless_the_user_chose_an_address():
    env = _env_after_sourcing({})
    assert env["ROS_IP"] == "127.0.0.1" and env["ROS_HOSTNAME"] == "127.0.0.1"
    assert pathlib.Path(env["ROS_ETC_DIR"], "roscore.xml").is_file()
    assert 'pkg="uav4pe_environments" type="rosout"' in pathlib.Path(env["ROS_ETC_DIR"], "roscore.xml").read_text()
    chosen = _env_after_sourcing({"ROS_IP": "10.1.2.3"})
    assert chosen["ROS_IP"] == "10.1.2.3" and "ROS_HOSTNAME" not in chosen
    named = _env_after_sourcing({"ROS_HOSTNAME": "uav.local"})
    assert named["ROS_HOSTNAME"] == "uav.local" and "ROS_IP" not in named
    # the system's environment hook sets ROS_ETC_DIR to /etc/ros; the workspace's hook comes after it
    assert _env_after_sourcing({"ROS_ETC_DIR": "/etc/ros"})["ROS_ETC_DIR"] == env["ROS_ETC_DIR"]


def free_udp_port():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def listening(root):
    """(process name, address, port, kind) of every listening TCP socket and bound UDP socket in the tree."""
    found = set()
    try:
        processes = [root] + root.children(recursive=True)
    except psutil.NoSuchProcess:
        return found
    for proc in processes:
        try:
            name = proc.name()
            for conn in proc.net_connections(kind="inet"):
                tcp_server = conn.type == socket.SOCK_STREAM and conn.status == psutil.CONN_LISTEN
                udp_bound = conn.type == socket.SOCK_DGRAM and conn.laddr
                if tcp_server or udp_bound:
                    found.add((name, conn.laddr.ip, conn.laddr.port, "tcp" if tcp_server else "udp"))
        except (psutil.NoSuchProcess, psutil.AccessDenied, psutil.ZombieProcess):
            continue
    return found


@pytest.mark.parametrize("launch_file, nodes", [
    ("simulation.launch", {"rosmaster", "rosout", "emulator", "navigation", "mission_planner", "camera", "vision"}),
    ("emulation.launch", {"rosmaster", "rosout", "px4_emulator", "mavlink_bridge", "navigation", "mission_planner",
                          "camera", "vision"}),
])
def test_a_launch_with_default_arguments_listens_on_loopback_only(tmp_path, launch_file, nodes):
    port = free_port()
    env = dict(CLEAN, ROS_MASTER_URI="http://127.0.0.1:%d" % port, ROS_HOME=str(tmp_path / "ros_home"))
    args = ["out:=%s" % tmp_path]
    if launch_file == "emulation.launch":  # PX4 SITL's fixed ports, moved so that two test runs can share the machine
        fcu, px4 = free_udp_port(), free_udp_port()
        args += ["fcu_url:=udp://127.0.0.1:%d@127.0.0.1:%d" % (fcu, px4),
                 "emulator_url:=udp://127.0.0.1:%d@127.0.0.1:%d" % (px4, fcu)]
    proc = subprocess.Popen([str(ROOT / "uav4pe"), "roslaunch", "-p", str(port), "uav4pe_navigation", launch_file]
                            + args, cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    try:
        root = psutil.Process(proc.pid)

        def names_with_sockets():
            return {_script_name(p) for p in [root] + root.children(recursive=True) if _has_server(p)}

        deadline = time.monotonic() + 90
        while time.monotonic() < deadline and not nodes <= names_with_sockets():
            assert proc.poll() is None, "the launch ended early"
            time.sleep(0.2)
        assert nodes <= names_with_sockets(), "not every node came up: %s" % sorted(names_with_sockets())
        seen = set()
        for _ in range(10):  # a few looks, as nodes open their TCPROS and MAVLink sockets
            seen |= listening(root)
            time.sleep(0.2)
        exposed = sorted(s for s in seen if not ipaddress.ip_address(s[1]).is_loopback)
        assert exposed == [], "listening outside loopback: %s" % exposed
        assert any(s[0] == "rosout" for s in seen) and any(s[3] == "tcp" for s in seen)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGINT)
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()


def _script_name(proc):
    """The node's executable name (python nodes run as python3 SCRIPT)."""
    try:
        cmdline = proc.cmdline()
    except psutil.Error:
        return ""
    for part in cmdline[:2]:
        name = os.path.basename(part)
        if name not in ("python3", "python", "python3.11"):
            return name
    return os.path.basename(cmdline[1]) if len(cmdline) > 1 else ""


def _has_server(proc):
    """A TCP server or a bound UDP socket (the PX4 emulator is no ROS node: it only has its MAVLink port)."""
    try:
        return any(c.status == psutil.CONN_LISTEN or (c.type == socket.SOCK_DGRAM and c.laddr)
                   for c in proc.net_connections(kind="inet"))
    except psutil.Error:
        return False
