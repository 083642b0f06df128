"""The two ends of a MAVLink link on a free UDP port, handed over through the ROS parameter server.

emulation.launch, when given no link URL, runs ``rosrun uav4pe_hardware free_mavlink_link`` once (a ``<param
type="yaml" command=...>``): it picks a free UDP port P on loopback and prints both ends, which become the parameter
``mavlink_link`` of the mission's namespace::

    {companion: "udpin://127.0.0.1:P", autopilot: "udp://127.0.0.1:0@127.0.0.1:P"}

The MAVLink bridge binds P and answers whoever sends (as the companion side of PX4 SITL's offboard link does on
14540); the emulator binds an ephemeral port and sends to P. Each is given ``param:mavlink_link/companion`` or
``param:mavlink_link/autopilot`` as its URL, which ``resolve`` replaces with the parameter's value. Two missions on
one machine thus never share a port, and neither collides with another user's PX4 SITL on 14540/14580.
"""
import socket
import sys
from typing import Any, Callable, Dict

PREFIX = "param:"


def free_udp_port(host: str = "127.0.0.1") -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        sock.bind((host, 0))
        return sock.getsockname()[1]


def free_link(host: str = "127.0.0.1") -> Dict[str, str]:
    port = free_udp_port(host)
    return {"companion": "udpin://%s:%d" % (host, port), "autopilot": "udp://%s:0@%s:%d" % (host, host, port)}


def resolve(url: str, get_param: Callable[[str], Any]) -> str:
    """``url`` itself, or for ``param:NAME`` the URL in the parameter NAME; ValueError naming it when missing."""
    if not url.startswith(PREFIX):
        return url
    name = url[len(PREFIX):]
    try:
        value = get_param(name)
    except KeyError:
        raise ValueError("link URL %r: no parameter %s (emulation.launch sets it with free_mavlink_link)"
                         % (url, name)) from None
    if not isinstance(value, str) or not value:
        raise ValueError("link URL %r: parameter %s is %r, not a URL" % (url, name, value))
    return value


def main() -> int:
    """The free_mavlink_link command: print the two ends of a link on a free port, as YAML."""
    link = free_link()
    sys.stdout.write("{companion: '%s', autopilot: '%s'}\n" % (link["companion"], link["autopilot"]))
    return 0
