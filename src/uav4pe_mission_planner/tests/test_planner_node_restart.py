"""The planner node on sim time: started (or restarted) mid-mission it joins at the next due time, stamped with
that time, instead of replaying the decisions it missed."""
import sys
import threading
import time

import pytest


def test_planner_started_mid_mission_decides_at_the_next_due_time(rospy_node, spawn):
    from rosgraph_msgs.msg import Clock
    from uav4pe_msgs.msg import Action

    rospy_node.set_param("/use_sim_time", True)
    clock_pub = rospy_node.Publisher("/clock", Clock, queue_size=10)
    actions = []
    sub = rospy_node.Subscriber("/restart_test/command", Action, actions.append, queue_size=100)
    sim_time = {"t": 103.4}
    stop = threading.Event()

    def publish_clock():
        while not stop.wait(0.02):
            clock_pub.publish(Clock(clock=rospy_node.Time.from_sec(sim_time["t"])))

    thread = threading.Thread(target=publish_clock, daemon=True)
    thread.start()
    try:
        planner = spawn(sys.executable, "-m", "uav4pe_mission_planner.planner_node", "__name:=restart_test",
                        "_conf:=conf0", "_state_wait_s:=0.1")
        # its start-up line comes once it has read the clock (103.4 s): from then on it plans from that time
        started = []
        threading.Thread(target=lambda: started.extend(line for line in planner.stdout
                                                       if b"one decision every" in line), daemon=True).start()
        deadline = time.monotonic() + 60
        while not (started and sub.get_num_connections()) and time.monotonic() < deadline:  # up, clock read
            time.sleep(0.05)
        assert started and sub.get_num_connections() > 0, "the planner node did not come up"
        # No decision may come before sim time 110 s (the next due time). Instead of watching an empty window for a
        # while, the first decision's stamp and number are checked below: one made earlier would come first.
        sim_time["t"] = 110.0
        deadline = time.monotonic() + 60
        while not actions and time.monotonic() < deadline:
            time.sleep(0.05)
        assert actions, "no decision at the due time"
        assert actions[0].header.stamp.to_sec() == pytest.approx(110.0)
        assert actions[0].action == Action.EXPLORE and actions[0].decision_number == 1
        sim_time["t"] = 120.0
        deadline = time.monotonic() + 30
        while len(actions) < 2 and time.monotonic() < deadline:
            time.sleep(0.05)
        assert [a.header.stamp.to_sec() for a in actions] == pytest.approx([110.0, 120.0])
    finally:
        stop.set()
        thread.join(timeout=2)
        for handle in (clock_pub, sub):   # the session's node goes on: leave no /clock publisher registered
            handle.unregister()
        rospy_node.set_param("/use_sim_time", False)


def test_planner_started_late_into_a_mission_without_decisions_starts_from_decision_0(rospy_node, spawn):
    # An emulation bridge's clock runs from its own start: a planner whose warm-up ends at 17.3 s of that clock
    # still owes the navigation decision 0 when the navigation's states count no command yet.
    from rosgraph_msgs.msg import Clock
    from uav4pe_msgs.msg import Action, MissionState

    rospy_node.set_param("/use_sim_time", True)
    clock_pub = rospy_node.Publisher("/clock", Clock, queue_size=10)
    state_pub = rospy_node.Publisher("/fresh_test/state", MissionState, queue_size=10)
    actions = []
    sub = rospy_node.Subscriber("/fresh_test/command", Action, actions.append, queue_size=100)
    stop = threading.Event()

    def publish():
        while not stop.wait(0.02):
            clock_pub.publish(Clock(clock=rospy_node.Time.from_sec(17.3)))
            state = MissionState(flight_state=0, command_count=0, mission_time_s=0.0, tick_period_s=0.2)
            state_pub.publish(state)

    thread = threading.Thread(target=publish, daemon=True)
    thread.start()
    try:
        spawn(sys.executable, "-m", "uav4pe_mission_planner.planner_node", "__name:=fresh_test", "_conf:=conf0",
              "~state:=/fresh_test/state", "_state_wait_s:=5.0")
        deadline = time.monotonic() + 60
        while not actions and time.monotonic() < deadline:
            time.sleep(0.05)
        assert actions, "no decision"
        assert actions[0].header.stamp.to_sec() == 0.0 and actions[0].decision_number == 1
    finally:
        stop.set()
        thread.join(timeout=2)
        for handle in (clock_pub, state_pub, sub):
            handle.unregister()
        rospy_node.set_param("/use_sim_time", False)
