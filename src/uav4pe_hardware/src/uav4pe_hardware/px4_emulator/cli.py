"""The command-line tool `uav4pe-px4-emulator` (also `python -m uav4pe_hardware.px4_emulator` and the roslaunch
script `px4_emulator`)."""
import argparse
import os
import signal
import sys
import threading

from .config import DEFAULT_URL, EmulatorConfig
from .emulator import Px4Emulator


def build_arg_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="uav4pe-px4-emulator",
        description="A PX4-behaving vehicle on MAVLink 2 (offboard link of PX4 SITL: binds 14580, sends to 14540).")
    parser.add_argument("--url", default=DEFAULT_URL,
                        help="transport URL (default %(default)s; udp://BIND@REMOTE, udpin://, tcpin://, "
                             "serial:///dev/DEVICE:BAUD)")
    parser.add_argument("--gcs-url", default="",
                        help="optional second link for a ground station, e.g. udp://127.0.0.1:18570@127.0.0.1:14550 "
                             "(QGroundControl listens on 14550)")
    parser.add_argument("--speed", type=float, default=1.0, help="physics speed factor (default 1)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--battery-model", choices=("px4_sitl", "persistent"), default="px4_sitl")
    parser.add_argument("--initial-battery", type=float, default=1.0, help="0..1 (default 1)")
    parser.add_argument("--position-noise", type=float, default=0.0, help="position noise std, m")
    parser.add_argument("--wind-gust", type=float, default=0.0, help="gust velocity std, m/s")
    defaults = EmulatorConfig
    parser.add_argument("--home-lat", type=float, default=defaults.home_lat_deg,
                        help="latitude of the local origin, degrees (default %(default)s)")
    parser.add_argument("--home-lon", type=float, default=defaults.home_lon_deg,
                        help="longitude of the local origin, degrees (default %(default)s)")
    parser.add_argument("--home-alt", type=float, default=defaults.home_alt_m,
                        help="altitude of the local origin above mean sea level, m (default %(default)s)")
    parser.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                        help="set a PX4 parameter, e.g. --param COM_OF_LOSS_T=0.5 (repeatable)")
    parser.add_argument("--ready-file", default="",
                        help="write the bound address here (HOST:PORT) once listening (for scripts and tests)")
    parser.add_argument("--verbose", action="store_true", help="print mode changes and STATUSTEXTs")
    return parser


def config_from_args(args) -> EmulatorConfig:
    params = {}
    for item in args.param:
        name, sep, value = item.partition("=")
        if not sep:
            raise ValueError("--param %r: expected NAME=VALUE" % item)
        try:
            params[name.strip()] = float(value)
        except ValueError:
            raise ValueError("--param %r: value is not a number" % item) from None
    return EmulatorConfig(url=args.url, gcs_url=args.gcs_url, speed=args.speed, seed=args.seed,
                          battery_model=args.battery_model, initial_battery=args.initial_battery,
                          position_noise_std_m=args.position_noise, wind_gust_std_mps=args.wind_gust,
                          home_lat_deg=args.home_lat, home_lon_deg=args.home_lon, home_alt_m=args.home_alt,
                          params=params)


def main(argv=None) -> int:
    parser = build_arg_parser()
    argv = sys.argv[1:] if argv is None else list(argv)
    args = parser.parse_args([a for a in argv if not (a.startswith("__") and ":=" in a)])  # roslaunch's own
    try:
        config = config_from_args(args)
        log = (lambda message: print("[px4-emulator] " + message, flush=True)) if args.verbose else None
        emulator = Px4Emulator(config, log=log)
        address = emulator.local_address
    except (ValueError, ConnectionError, OSError) as exc:
        print("uav4pe-px4-emulator: error: %s" % exc, file=sys.stderr)
        return 2
    where = "%s:%d" % address if address else config.url
    print("uav4pe-px4-emulator: listening on %s (%s), speed %.2f" % (where, config.url, config.speed), flush=True)
    if args.ready_file:
        tmp = args.ready_file + ".tmp"
        with open(tmp, "w") as handle:
            handle.write(where + "\n")
        os.replace(tmp, args.ready_file)
    stop = threading.Event()
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    emulator.start()
    try:
        while not stop.wait(0.5):
            pass
    finally:
        emulator.stop()
    return 0
