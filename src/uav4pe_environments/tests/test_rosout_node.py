"""The loopback rosout: the workspace's ROS core runs it (ROS_ETC_DIR), it republishes /rosout on /rosout_agg and
keeps rosout.log, rotated past its size limit."""
import os
import pathlib

import rosgraph

from conftest import wait_for
from uav4pe_environments.rosout_node import RosoutLog, format_line


def test_the_test_master_runs_the_workspace_rosout(ros_master):
    etc = pathlib.Path(os.environ["ROS_ETC_DIR"])
    assert 'pkg="uav4pe_environments" type="rosout"' in (etc / "roscore.xml").read_text()
    uri = rosgraph.Master("/probe", master_uri=ros_master).lookupNode("/rosout")
    assert uri.startswith("http://127.0.0.1:")


def test_messages_on_rosout_reach_rosout_agg_and_the_log(rospy_node, tmp_path):
    from rosgraph_msgs.msg import Log
    seen = []
    sub = rospy_node.Subscriber("/rosout_agg", Log, lambda m: seen.append(m.msg))
    pub = rospy_node.Publisher("/rosout", Log, queue_size=10)
    try:
        def sent_and_seen():
            msg = Log(level=Log.WARN, name="/probe", msg="loopback rosout check %d" % os.getpid(), file="f.py",
                      line=3, function="g", topics=["/a"])
            pub.publish(msg)
            return any(text == msg.msg for text in seen)
        wait_for(sent_and_seen, 30, period_s=0.2, what="a /rosout message on /rosout_agg")
    finally:
        sub.unregister()
        pub.unregister()
    logs = list(pathlib.Path(os.environ["ROS_HOME"]).rglob("rosout.log"))
    assert any("WARN /probe [f.py:3(g)] [topics: /a] loopback rosout check %d" % os.getpid() in p.read_text()
               for p in logs), logs


def test_the_log_rotates(tmp_path):
    log = RosoutLog(str(tmp_path / "rosout.log"), max_bytes=100, backups=2)
    for i in range(12):
        log.write("line %02d %s" % (i, "x" * 20))
    log.close()
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["rosout.log", "rosout.log.1", "rosout.log.2"]
    kept = "".join((tmp_path / name).read_text() for name in names)
    assert "line 11" in kept and "line 00" not in kept  # the newest kept, the oldest rotated away
    assert all((tmp_path / name).stat().st_size <= 100 + 30 for name in names)


def test_line_format_keeps_one_line_per_message():
    from rosgraph_msgs.msg import Log
    msg = Log(level=Log.ERROR, name="/n", msg="two\nlines", file="x.py", line=7, function="f", topics=[])
    msg.header.stamp.secs, msg.header.stamp.nsecs = 12, 5
    assert format_line(msg, {Log.ERROR: "ERROR"}) == "12.000000005 ERROR /n [x.py:7(f)] [topics: ] two\\nlines"
