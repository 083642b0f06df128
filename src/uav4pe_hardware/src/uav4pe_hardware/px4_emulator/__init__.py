"""A PX4-behaving vehicle on MAVLink 2, for emulation mode and for testing autopilot clients without PX4 SITL.

It talks like PX4 SITL's offboard/API link (PX4 v1.14 is the reference): binds UDP 127.0.0.1:14580 and sends to
127.0.0.1:14540, keeps its first partner, system 1 component 1, MAV_AUTOPILOT_PX4, PX4 `custom_mode` encoding, and
answers MAVSDK, MAVProxy, QGroundControl and pymavlink scripts the way PX4 does. The parts, one module each:

* `commander` - commands and COMMAND_ACK, arming and its checks, mode changes, failsafes, land detection;
* `modes` - what each flight mode does (offboard setpoints, take-off, hold and reposition, land, return,
  mission execution);
* `missions` - the mission protocol (upload, download, clear, current item) and the mission's progress;
* `parameters` - the PX4 parameters and the parameter protocol (INT32 values byte-wise);
* `telemetry` - the onboard link's streams at PX4's SITL rates, STATUSTEXT, message requests;
* `ftp` - MAVLink FTP answered with NAKs (no files);
* `link` - transports, the partner rule and the I/O loop that survives any one message;
* `vehicle` - the uavasr dynamics and PX4 SITL's battery simulator; `geodesy` - PX4's map projection;
* `emulator` - `Px4Emulator`, which holds the state and dispatches; `config` - `EmulatorConfig`;
* `cli` - the command line `uav4pe-px4-emulator --help`.

What is emulated and what is not: `src/uav4pe_hardware/README.md`.
"""
from .cli import build_arg_parser, config_from_args, main
from .config import DEFAULT_URL, EmulatorConfig, EmulatorState
from .emulator import Px4Emulator
from .parameters import PX4_PARAMETERS
from .telemetry import DEFAULT_RATES_HZ
from .vehicle import DynamicsAdapter, make_dynamics

__all__ = ["DEFAULT_RATES_HZ", "DEFAULT_URL", "DynamicsAdapter", "EmulatorConfig", "EmulatorState", "PX4_PARAMETERS",
           "Px4Emulator", "build_arg_parser", "config_from_args", "main", "make_dynamics"]
