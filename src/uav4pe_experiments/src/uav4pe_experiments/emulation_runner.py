"""One emulation-mode mission as a campaign run: a private ROS master on a free port, `emulation.launch` with the
bundled PX4 emulator on a free loopback UDP port, and the navigation's result record back.

Campaign mode runner (`uav4pe_experiments.campaign.ModeSpec` signature): `run_emulation(spec, config, grid_map,
workdir) -> (result dict, event-log path)`. The physics and mission-clock speed comes from the environment
variable UAV4PE_EMULATION_SPEED (default 1, PX4's own pace; the emulator's offboard and link timing stays on the
wall clock at any speed). ROS parameters are 32-bit integers, so seeds are reduced modulo 2**31 (the result's
`seed` field says which one ran).
"""
import os
import socket
from typing import Any, Dict, Optional, Tuple

from uav4pe_experiments.launch_runner import SEED_MODULUS, LaunchRunError, free_port, run_launch

__all__ = ["SEED_MODULUS", "EmulationRunError", "run_emulation"]

EmulationRunError = LaunchRunError


def run_emulation(spec, config, grid_map, workdir, speed: Optional[float] = None,
                  timeout_factor: float = 3.0) -> Tuple[Dict[str, Any], "os.PathLike"]:
    """Fly `spec` (conf text, map, seed, max run time) in emulation mode; returns (result record, event log)."""
    speed = float(os.environ.get("UAV4PE_EMULATION_SPEED", "1")) if speed is None else float(speed)
    if not speed > 0:
        raise EmulationRunError("UAV4PE_EMULATION_SPEED must be > 0, got %r" % speed)
    port = free_port(socket.SOCK_DGRAM)
    extra = ["fcu_url:=udpin://127.0.0.1:%d" % port, "emulator_url:=udp://127.0.0.1:0@127.0.0.1:%d" % port,
             "speed:=%s" % speed]
    timeout_s = 60.0 + timeout_factor * float(spec.max_run_time_s) / speed
    return run_launch(spec, grid_map, workdir, "emulation.launch", extra, timeout_s=timeout_s, label="emulation")
