"""rosout as a rospy node, so that every socket of a UAV4PE ROS graph listens on loopback only.

The C++ rosout of Debian's ros_comm 1.15 binds its TCPROS server to 0.0.0.0 whatever ROS_IP and ROS_HOSTNAME say
(rospy binds to them), which leaves one port of every launch open to the network. This node does rosout's job
with rospy: it subscribes to ``/rosout`` (rosgraph_msgs/Log), republishes every message on ``/rosout_agg`` and
appends one line per message to ``rosout.log`` in the ROS log folder of the run (rotated at 100 MB, as rosout
does). The package's environment hook (``env-hooks/20.uav4pe_network.sh.em``, sourced by ``setup.bash`` and so by
``env.sh``) points ``ROS_ETC_DIR`` at its ``ros_etc/roscore.xml``, which starts this node in place of the C++
rosout whenever roslaunch, roscore or rostest start a master.

Topics: subscribes ``/rosout``; publishes ``/rosout_agg``. No parameters.
"""
import os
import sys
import threading

MAX_LOG_BYTES = 100 * 1024 * 1024
BACKUPS = 10


class RosoutLog:
    """The rosout.log file: one line per message, rotated to rosout.log.1 .. .10 past MAX_LOG_BYTES."""

    def __init__(self, path: str, max_bytes: int = MAX_LOG_BYTES, backups: int = BACKUPS):
        self.path = path
        self.max_bytes = max_bytes
        self.backups = backups
        self._lock = threading.Lock()
        self._file = open(path, "a", encoding="utf-8")

    def write(self, line: str) -> None:
        with self._lock:
            self._file.write(line + "\n")
            self._file.flush()
            if self._file.tell() > self.max_bytes:
                self._rotate()

    def _rotate(self) -> None:
        self._file.close()
        for index in range(self.backups - 1, 0, -1):
            older = "%s.%d" % (self.path, index)
            if os.path.exists(older):
                os.replace(older, "%s.%d" % (self.path, index + 1))
        os.replace(self.path, self.path + ".1")
        self._file = open(self.path, "a", encoding="utf-8")

    def close(self) -> None:
        with self._lock:
            self._file.close()


def format_line(msg, levels) -> str:
    """rosout's line: stamp, level, node, [file:line(function)], [topics], message (newlines kept as \\n)."""
    return "%d.%09d %s %s [%s:%d(%s)] [topics: %s] %s" % (
        msg.header.stamp.secs, msg.header.stamp.nsecs, levels.get(msg.level, str(msg.level)), msg.name, msg.file,
        msg.line, msg.function, ", ".join(msg.topics), msg.msg.replace("\n", "\\n"))


def log_folder(argv) -> str:
    """The run's log folder: where roslaunch put this node's own log (``__log:=``), else ROS's log folder."""
    import rosgraph.names
    import rospkg
    log = rosgraph.names.load_mappings(argv).get("__log")
    folder = os.path.dirname(log) if log else rospkg.get_log_dir()
    os.makedirs(folder, exist_ok=True)
    return folder


def main(argv=None) -> int:
    import rospy
    from rosgraph_msgs.msg import Log

    argv = sys.argv if argv is None else argv
    levels = {Log.DEBUG: "DEBUG", Log.INFO: "INFO", Log.WARN: "WARN", Log.ERROR: "ERROR", Log.FATAL: "FATAL"}
    rospy.init_node("rosout", argv=argv, disable_rosout=True, disable_signals=False)
    log = RosoutLog(os.path.join(log_folder(argv), "rosout.log"))
    aggregate = rospy.Publisher("/rosout_agg", Log, queue_size=1000)

    def on_log(msg):
        aggregate.publish(msg)
        log.write(format_line(msg, levels))

    rospy.Subscriber("/rosout", Log, on_log, queue_size=1000)
    try:
        rospy.spin()
    finally:
        log.close()
    return 0
