"""uav4pe-preflight on bad input: a garbage manifest is named in one line; --mocap-topic without a ROS master gives
up after --master-timeout with a message instead of waiting for ever."""
import os
import subprocess
import sys
import time

import pytest

from conftest import free_port

PREFLIGHT = [sys.executable, "-m", "uav4pe_hardware.preflight"]


@pytest.mark.parametrize("content, message", [
    (b"\x00\x01\xff\xfe\x80binary", "not a manifest (not UTF-8 text)"),
    (b"name: [unterminated\n", "invalid YAML"),
    (b"- just\n- a list\n", "must be a mapping"),
])
def test_garbage_manifest_is_named(tmp_path, content, message):
    manifest = tmp_path / "uav.yaml"
    manifest.write_bytes(content)
    result = subprocess.run(PREFLIGHT + ["--manifest", str(manifest), "--no-mocap"], capture_output=True, text=True,
                            timeout=60)
    lines = result.stderr.strip().splitlines()
    assert result.returncode == 2 and len(lines) == 1 and "Traceback" not in result.stderr
    assert str(manifest) in lines[0] and message in lines[0]


def test_mocap_topic_without_a_master_gives_up_after_the_timeout():
    port = free_port()  # nothing listens there
    env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:%d" % port)
    start = time.monotonic()
    result = subprocess.run(PREFLIGHT + ["--mocap-topic", "/vrpn_client_node/uav/pose", "--master-timeout", "1.5",
                                         "--fcu-url", "udpin://127.0.0.1:%d" % free_port()],
                            capture_output=True, text=True, timeout=60, env=env)
    elapsed = time.monotonic() - start
    lines = result.stderr.strip().splitlines()
    assert result.returncode == 2 and len(lines) == 1, result.stderr
    assert "no ROS master at http://127.0.0.1:%d after 1.5 s" % port in lines[0]
    assert elapsed >= 1.5  # it waited the stated time (a master starting late is still found)
