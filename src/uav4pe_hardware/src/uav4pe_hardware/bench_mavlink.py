"""Benchmark of the autopilot link against the PX4 emulator over UDP loopback (ephemeral ports).

Prints (and with --out writes as JSON):

* command round trip: COMMAND_LONG (MAV_CMD_SET_MESSAGE_INTERVAL, harmless) to its COMMAND_ACK, N commands;
* the offboard loop while hovering in OFFBOARD for --seconds: setpoints sent by the link and received by the
  emulator (rate, loss), LOCAL_POSITION_NED reports received by the link (rate against the nominal 30 Hz, loss
  from the MAVLink sequence numbers), and the setpoint-to-position response time (a 0.5 m step in the setpoint
  until the reported position has moved 5 cm).

The emulator runs in this process on its own thread by default (so the setpoint counts can be read), or as a
separate `uav4pe-px4-emulator` process with --process (closer to a real autopilot; the setpoint count is then
not available).

    python -m uav4pe_hardware.bench_mavlink [--commands 200] [--seconds 10] [--process] [--out FILE.json]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

from pymavlink.dialects.v20 import common as mavlink2

from uav4pe_hardware.mavlink_link import LinkConfig, MavlinkLink


def _percentile(values, q):
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(round(q * (len(ordered) - 1))))]


def _start_emulator(link_port: int, use_process: bool):
    url = "udp://127.0.0.1:0@127.0.0.1:%d" % link_port
    if not use_process:
        from uav4pe_hardware.px4_emulator import EmulatorConfig, Px4Emulator
        return Px4Emulator(EmulatorConfig(url=url)).start(), None
    ready = os.path.join(tempfile.mkdtemp(prefix="bench_mavlink_"), "ready")
    proc = subprocess.Popen([sys.executable, "-m", "uav4pe_hardware.px4_emulator", "--url", url,
                             "--ready-file", ready], stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
    return None, proc


def run(commands: int, seconds: float, use_process: bool, response_steps: int = 5) -> dict:
    link = MavlinkLink(LinkConfig(url="udpin://127.0.0.1:0"))
    emulator, proc = _start_emulator(link.local_address[1], use_process)
    result = {"emulator": "process" if use_process else "thread", "setpoint_rate_hz": link.config.setpoint_rate_hz}
    try:
        link.connect(timeout_s=10.0)
        # 1. command round trip
        latencies_ms = []
        for i in range(commands):
            start = time.perf_counter()
            link.command_long(mavlink2.MAV_CMD_SET_MESSAGE_INTERVAL,
                              (mavlink2.MAVLINK_MSG_ID_HOME_POSITION, 2e6), retries=0, timeout_s=1.0)
            latencies_ms.append((time.perf_counter() - start) * 1000.0)
            if i % 50 == 49:
                print("  %d/%d commands" % (i + 1, commands), file=sys.stderr, flush=True)
        result["command_rtt_ms"] = {"n": commands, "median": statistics.median(latencies_ms),
                                    "p95": _percentile(latencies_ms, 0.95), "max": max(latencies_ms),
                                    "min": min(latencies_ms)}
        # 2. the offboard loop: take off, hover, measure
        link.set_position_setpoint_enu((0.0, 0.0, 1.0), 0.0)
        link.request_offboard()
        link.arm()
        if not link.wait_for(lambda t: t.position_enu_m and t.position_enu_m[2] > 0.9, 15.0):
            raise RuntimeError("the vehicle did not reach 0.9 m in 15 s")
        print("  hovering; measuring for %.0f s" % seconds, file=sys.stderr, flush=True)
        sent0, pos0, gaps0 = link.stats.setpoints_out, link.stats.positions_in, link.stats.sequence_gaps
        frames0 = link.stats.messages_in
        recv0 = emulator.setpoints_received if emulator else None
        t0 = time.perf_counter()
        time.sleep(seconds)
        elapsed = time.perf_counter() - t0
        sent = link.stats.setpoints_out - sent0
        received = (emulator.setpoints_received - recv0) if emulator else None
        positions = link.stats.positions_in - pos0
        gaps = link.stats.sequence_gaps - gaps0
        frames_in = link.stats.messages_in - frames0
        result["setpoints"] = {"sent": sent, "sent_rate_hz": sent / elapsed, "received": received,
                               "loss_pct": (100.0 * (sent - received) / sent) if received is not None else None}
        result["positions"] = {"received": positions, "rate_hz": positions / elapsed, "nominal_hz": 30.0,
                               "rate_vs_nominal_pct": 100.0 * positions / elapsed / 30.0,
                               "frames_in": frames_in, "sequence_gaps": gaps,
                               "loss_pct": 100.0 * gaps / max(1, gaps + frames_in)}
        # 3. setpoint-to-position response
        responses_ms = []
        for k in range(response_steps):
            target_x = 0.5 if k % 2 == 0 else 0.0
            start_x = link.telemetry().position_enu_m[0]
            start = time.perf_counter()
            link.set_position_setpoint_enu((target_x, 0.0, 1.0), 0.0)
            if link.wait_for(lambda t: abs(t.position_enu_m[0] - start_x) > 0.05, 5.0, period_s=0.001):
                responses_ms.append((time.perf_counter() - start) * 1000.0)
            if k + 1 < response_steps:
                link.wait_for(lambda t: abs(t.position_enu_m[0] - target_x) < 0.02, 10.0)
        result["setpoint_response_ms"] = {"n": len(responses_ms),
                                          "median": statistics.median(responses_ms) if responses_ms else None}
        link.land()
        link.wait_for(lambda t: not t.armed, 15.0)
    finally:
        link.close()
        if emulator is not None:
            emulator.stop()
        if proc is not None:
            proc.terminate()
            proc.wait(timeout=5)
    return result


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m uav4pe_hardware.bench_mavlink", description=__doc__.split(
        "\n\n")[0])
    parser.add_argument("--commands", type=int, default=200)
    parser.add_argument("--seconds", type=float, default=10.0)
    parser.add_argument("--process", action="store_true", help="run the emulator as a separate process")
    parser.add_argument("--out", default="", help="also write the numbers to this JSON file")
    args = parser.parse_args(argv)
    if args.commands < 1 or not args.seconds > 0:
        parser.error("--commands must be >= 1 and --seconds > 0")
    result = run(args.commands, args.seconds, args.process)
    rtt = result["command_rtt_ms"]
    sp = result["setpoints"]
    pos = result["positions"]
    print("emulator: %s" % result["emulator"])
    print("command round trip (COMMAND_LONG -> COMMAND_ACK), %d commands: median %.2f ms, p95 %.2f ms, "
          "min %.2f ms, max %.2f ms" % (rtt["n"], rtt["median"], rtt["p95"], rtt["min"], rtt["max"]))
    if sp["received"] is not None:
        print("setpoints: sent %d at %.1f Hz (nominal %.0f), received by the autopilot %d, loss %.2f %%"
              % (sp["sent"], sp["sent_rate_hz"], result["setpoint_rate_hz"], sp["received"], sp["loss_pct"]))
    else:
        print("setpoints: sent %d at %.1f Hz (nominal %.0f); received count not available with --process"
              % (sp["sent"], sp["sent_rate_hz"], result["setpoint_rate_hz"]))
    print("position reports: %d at %.1f Hz (nominal 30, %.1f %%), MAVLink sequence gaps %d of %d frames, "
          "loss %.2f %%" % (pos["received"], pos["rate_hz"], pos["rate_vs_nominal_pct"], pos["sequence_gaps"],
                            pos["frames_in"], pos["loss_pct"]))
    if result["setpoint_response_ms"]["median"] is not None:
        print("setpoint step to reported motion of 5 cm: median %.0f ms over %d steps (includes the dynamics)"
              % (result["setpoint_response_ms"]["median"], result["setpoint_response_ms"]["n"]))
    if args.out:
        tmp = args.out + ".tmp"
        with open(tmp, "w") as handle:
            json.dump(result, handle, indent=2)
        os.replace(tmp, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
