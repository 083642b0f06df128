"""Byte transports for MAVLink (UDP, TCP, serial) chosen by a connection URL, plus the MAVLink 2 codec wrapper.

Used by the autopilot link (`mavlink_link`) and by the PX4 emulator (`uav4pe_hardware.px4_emulator.link`).

Connection URLs (the forms MAVROS, MAVSDK and pymavlink users know):

=====================================  ========================================================================
``udpin://HOST:PORT``                  bind HOST:PORT and answer whoever sends (MAVSDK ``udp://:14540``)
``udpout://HOST:PORT``                 send to HOST:PORT from an ephemeral local port
``udp://[BHOST]:BPORT@RHOST:RPORT``    MAVROS form: bind BHOST:BPORT, send to RHOST:RPORT; an empty remote
                                       (``udp://:14540@``) means "answer whoever sends"
``tcp://HOST:PORT``                    TCP client
``tcpin://HOST:PORT``                  TCP server, one client at a time
``serial:///dev/ttyAMA0:921600``       serial device and baud rate (also ``/dev/ttyAMA0:921600``)
=====================================  ========================================================================

An empty bind host means 127.0.0.1: nothing listens beyond loopback unless the URL names another address.
"""
import os
import select
import socket
import termios
import threading
import time
import tty
from dataclasses import dataclass
from typing import List, Optional, Tuple

from pymavlink.dialects.v20 import common as mavlink2

Address = Tuple[str, int]

LOOPBACK = "127.0.0.1"

_BAUD_RATES = {rate: getattr(termios, "B%d" % rate) for rate in (
    9600, 19200, 38400, 57600, 115200, 230400, 460800, 500000, 576000, 921600, 1000000, 1500000, 2000000,
    3000000) if hasattr(termios, "B%d" % rate)}


class ConnectionUrlError(ValueError):
    """A connection URL that cannot be parsed; the message names the URL and the accepted forms."""


@dataclass(frozen=True)
class Endpoint:
    """A parsed connection URL."""
    kind: str                       # 'udp', 'tcp', 'tcpin' or 'serial'
    url: str
    bind: Optional[Address] = None  # udp: local address to bind (None: ephemeral); tcpin: address to listen on
    remote: Optional[Address] = None  # udp: where to send first (None: the last sender); tcp: server address
    device: str = ""
    baud: int = 0


def _host_port(text: str, url: str, default_host: str = LOOPBACK) -> Address:
    host, sep, port = text.rpartition(":")
    if not sep:
        raise ConnectionUrlError("connection URL %r: expected HOST:PORT, got %r" % (url, text))
    host = host.strip("[]") or default_host
    if host == "localhost":
        host = LOOPBACK
    try:
        port_number = int(port)
    except ValueError:
        raise ConnectionUrlError("connection URL %r: port %r is not a number" % (url, port)) from None
    if not 0 <= port_number <= 65535:
        raise ConnectionUrlError("connection URL %r: port %d out of range 0..65535" % (url, port_number))
    return host, port_number


def parse_url(url: str) -> Endpoint:
    """Parse a connection URL (see the module docstring) or raise ConnectionUrlError."""
    text = url.strip()
    scheme, sep, rest = text.partition("://")
    if not sep:
        if text.startswith("/dev/") or text.startswith("/"):
            scheme, rest = "serial", text
        elif ":" in text and text.split(":", 1)[0] in ("udpin", "udpout", "udp", "tcp", "tcpin", "serial"):
            scheme, rest = text.split(":", 1)
        else:
            raise ConnectionUrlError(
                "connection URL %r: expected udpin://HOST:PORT, udpout://HOST:PORT, udp://BIND@REMOTE, "
                "tcp://HOST:PORT, tcpin://HOST:PORT or serial:///dev/DEVICE:BAUD" % url)
    scheme = scheme.lower()
    if scheme == "udpin":
        return Endpoint("udp", url, bind=_host_port(rest, url))
    if scheme == "udpout":
        return Endpoint("udp", url, remote=_host_port(rest, url))
    if scheme == "udp":
        bind_text, at, remote_text = rest.partition("@")
        bind = _host_port(bind_text, url)
        remote = _host_port(remote_text, url) if at and remote_text else None
        return Endpoint("udp", url, bind=bind, remote=remote)
    if scheme == "tcp":
        return Endpoint("tcp", url, remote=_host_port(rest, url))
    if scheme == "tcpin":
        return Endpoint("tcpin", url, bind=_host_port(rest, url))
    if scheme == "serial":
        device, sep, baud = rest.rpartition(":")
        if not sep or not device:
            raise ConnectionUrlError("connection URL %r: expected serial:///dev/DEVICE:BAUD" % url)
        try:
            baud_rate = int(baud)
        except ValueError:
            raise ConnectionUrlError("connection URL %r: baud rate %r is not a number" % (url, baud)) from None
        if baud_rate not in _BAUD_RATES:
            raise ConnectionUrlError("connection URL %r: unsupported baud rate %d (supported: %s)"
                                     % (url, baud_rate, ", ".join(str(b) for b in sorted(_BAUD_RATES))))
        return Endpoint("serial", url, device=device, baud=baud_rate)
    raise ConnectionUrlError("connection URL %r: unknown scheme %r (udpin, udpout, udp, tcp, tcpin, serial)"
                             % (url, scheme))


class Transport:
    """A non-blocking byte pipe. `recv` returns b'' when nothing is waiting; `send` drops data it cannot send
    (a datagram link loses packets rather than blocking the caller)."""

    description = ""

    def fileno(self) -> int:
        raise NotImplementedError

    def recv(self) -> bytes:
        raise NotImplementedError

    def send(self, data: bytes) -> None:
        raise NotImplementedError

    def close(self) -> None:
        raise NotImplementedError

    def wait_readable(self, timeout_s: float) -> bool:
        """Block until data may be read or `timeout_s` passes."""
        try:
            readable, _, _ = select.select([self.fileno()], [], [], max(0.0, timeout_s))
        except (OSError, ValueError):  # closed underneath us by close() from another thread
            return False
        return bool(readable)


class UdpTransport(Transport):
    """UDP socket; replies go to the configured remote until a datagram arrives, then to its sender (MAVSDK's
    habit). With `keep_first_sender` (PX4's rule, mavlink_receiver.cpp) the first sender becomes the partner for
    good: at once when the configured remote is on loopback or missing, otherwise from 3 s after opening; a second
    ground station or a stray datagram never takes the link away."""

    PARTNER_GRACE_S = 3.0

    def __init__(self, bind: Optional[Address], remote: Optional[Address], follow_sender: bool = True,
                 keep_first_sender: bool = False):
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._sock.setblocking(False)
        self._sock.bind(bind if bind is not None else (LOOPBACK if remote is None or remote[0].startswith("127.")
                                                        else "0.0.0.0", 0))
        self.remote = remote
        self._follow_sender = follow_sender or remote is None
        self._keep_first_sender = keep_first_sender
        self._partner_locked = False
        self._partner_after_s = (0.0 if remote is None or remote[0].startswith("127.")
                                 else time.monotonic() + self.PARTNER_GRACE_S)
        self.local_address: Address = self._sock.getsockname()
        self.description = "udp %s:%d -> %s" % (self.local_address[0], self.local_address[1],
                                               "%s:%d" % remote if remote else "(first sender)")

    def fileno(self) -> int:
        return self._sock.fileno()

    def recv(self) -> bytes:
        chunks = []
        while True:
            try:
                data, sender = self._sock.recvfrom(65535)
            except (BlockingIOError, InterruptedError):
                break
            except OSError:  # ICMP port unreachable surfaces here on Linux; the peer may come back later
                break
            if self._keep_first_sender:
                if not self._partner_locked and time.monotonic() >= self._partner_after_s:
                    self.remote = sender
                    self._partner_locked = True
            elif self._follow_sender:
                self.remote = sender
            chunks.append(data)
        return b"".join(chunks)

    def send(self, data: bytes) -> None:
        if self.remote is None:
            return
        try:
            self._sock.sendto(data, self.remote)
        except (BlockingIOError, InterruptedError, ConnectionRefusedError):
            pass
        except OSError:
            pass

    def close(self) -> None:
        self._sock.close()


class TcpClientTransport(Transport):
    def __init__(self, remote: Address, timeout_s: float = 5.0):
        self._sock = socket.create_connection(remote, timeout=timeout_s)
        self._sock.setblocking(False)
        self._sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self.description = "tcp %s:%d" % remote

    def fileno(self) -> int:
        return self._sock.fileno()

    def recv(self) -> bytes:
        try:
            data = self._sock.recv(65535)
        except (BlockingIOError, InterruptedError):
            return b""
        if not data:
            raise ConnectionError("%s: connection closed by the peer" % self.description)
        return data

    def send(self, data: bytes) -> None:
        try:
            self._sock.sendall(data)
        except (BlockingIOError, InterruptedError):
            pass

    def close(self) -> None:
        self._sock.close()


class TcpServerTransport(Transport):
    """Listens on one address and talks to the most recent client."""

    def __init__(self, bind: Address):
        self._server = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        self._server.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self._server.bind(bind)
        self._server.listen(1)
        self._server.setblocking(False)
        self._client: Optional[socket.socket] = None
        self.local_address: Address = self._server.getsockname()
        self.description = "tcpin %s:%d" % self.local_address

    def fileno(self) -> int:
        return self._client.fileno() if self._client is not None else self._server.fileno()

    def recv(self) -> bytes:
        if self._client is None:
            try:
                client, _ = self._server.accept()
            except (BlockingIOError, InterruptedError):
                return b""
            client.setblocking(False)
            client.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            self._client = client
        try:
            data = self._client.recv(65535)
        except (BlockingIOError, InterruptedError):
            return b""
        if not data:
            self._client.close()
            self._client = None
        return data

    def send(self, data: bytes) -> None:
        if self._client is None:
            return
        try:
            self._client.sendall(data)
        except (BlockingIOError, InterruptedError):
            pass
        except OSError:
            self._client.close()
            self._client = None

    def close(self) -> None:
        if self._client is not None:
            self._client.close()
        self._server.close()


class SerialTransport(Transport):
    """A raw serial device (or a pseudo-terminal) at a given baud rate, with termios only (no pyserial)."""

    def __init__(self, device: str, baud: int):
        try:
            self._fd = os.open(device, os.O_RDWR | os.O_NOCTTY | os.O_NONBLOCK)
        except OSError as exc:
            raise ConnectionError("serial device %s: %s" % (device, exc.strerror)) from None
        configure_raw_serial(self._fd, baud)
        self.description = "serial %s at %d baud" % (device, baud)

    @classmethod
    def from_fd(cls, fd: int, baud: int = 921600, description: str = "serial fd") -> "SerialTransport":
        """Wrap an already open descriptor (one end of a pty pair, for tests)."""
        transport = cls.__new__(cls)
        transport._fd = fd
        os.set_blocking(fd, False)
        configure_raw_serial(fd, baud)
        transport.description = description
        return transport

    def fileno(self) -> int:
        return self._fd

    def recv(self) -> bytes:
        try:
            return os.read(self._fd, 65535)
        except (BlockingIOError, InterruptedError):
            return b""
        except OSError:  # EIO when the other end of a pty closes
            return b""

    def send(self, data: bytes) -> None:
        try:
            os.write(self._fd, data)
        except (BlockingIOError, InterruptedError):
            pass
        except OSError:
            pass

    def close(self) -> None:
        try:
            os.close(self._fd)
        except OSError:
            pass


def configure_raw_serial(fd: int, baud: int) -> None:
    """8N1, raw, no flow control, the given baud rate."""
    tty.setraw(fd)
    attrs = termios.tcgetattr(fd)
    speed = _BAUD_RATES.get(baud)
    if speed is None:
        raise ConnectionUrlError("unsupported baud rate %d" % baud)
    attrs[4] = attrs[5] = speed
    attrs[2] &= ~(termios.CRTSCTS | termios.PARENB | termios.CSTOPB)
    attrs[2] |= termios.CLOCAL | termios.CREAD
    termios.tcsetattr(fd, termios.TCSANOW, attrs)


def open_transport(url_or_endpoint, follow_sender: bool = True, keep_first_sender: bool = False) -> Transport:
    """Open the transport a URL names; errors say which URL failed and why. The partner options apply to UDP."""
    endpoint = url_or_endpoint if isinstance(url_or_endpoint, Endpoint) else parse_url(url_or_endpoint)
    try:
        if endpoint.kind == "udp":
            return UdpTransport(endpoint.bind, endpoint.remote, follow_sender=follow_sender,
                                keep_first_sender=keep_first_sender)
        if endpoint.kind == "tcp":
            return TcpClientTransport(endpoint.remote)
        if endpoint.kind == "tcpin":
            return TcpServerTransport(endpoint.bind)
        return SerialTransport(endpoint.device, endpoint.baud)
    except OSError as exc:
        raise ConnectionError("cannot open %s: %s" % (endpoint.url, exc)) from None


class MavlinkCodec:
    """MAVLink 2 (common dialect) encoder and tolerant decoder over one transport; thread-safe sending.

    Bytes that do not form a valid frame (bad CRC, garbage, truncated frames) are counted in `bad_frames` and
    skipped: the parser runs in pymavlink's robust mode, which never raises on input."""

    def __init__(self, transport: Transport, system_id: int, component_id: int):
        self.transport = transport
        self.mav = mavlink2.MAVLink(None, srcSystem=system_id, srcComponent=component_id)
        self.mav.robust_parsing = True
        self._send_lock = threading.Lock()
        self.bad_frames = 0
        self.frames_in = 0
        self.frames_out = 0

    def send(self, message) -> None:
        with self._send_lock:
            data = message.pack(self.mav)
            self.mav.seq = (self.mav.seq + 1) % 256
            self.frames_out += 1
        self.transport.send(data)

    def send_raw(self, data: bytes) -> None:
        self.transport.send(data)

    def decode(self, data: bytes) -> List:
        """All valid messages in `data` (frames may span calls).

        After a frame with a bad checksum (or an id outside the common dialect) the parser restarts one byte
        after that frame's start marker, so a stray 0xFD in garbage cannot swallow the good frames behind it."""
        good = []
        mav = self.mav
        chunk = data
        while True:
            try:
                message = mav.parse_char(chunk)
            except Exception:  # defensive: pymavlink may raise on payloads it cannot unpack; drop the buffer
                self.bad_frames += 1
                mav.buf = bytearray()
                mav.buf_index = 0
                mav.expected_length = mavlink2.HEADER_LEN_V1 + 2
                break
            chunk = b""
            if message is None:
                break
            kind = message.get_type()
            if kind == "BAD_DATA" or kind.startswith("UNKNOWN_"):
                # unknown message ids have no checksum seed, so pymavlink cannot reject them: a stray 0xFD in
                # garbage would decode as one and swallow the start of the next good frame; resync instead
                self.bad_frames += 1
                rejected = bytes(message.get_msgbuf())
                if len(rejected) > 1:
                    mav.buf = bytearray(rejected[1:]) + mav.buf[mav.buf_index:]
                    mav.buf_index = 0
                    mav.expected_length = mavlink2.HEADER_LEN_V1 + 2
                continue
            good.append(message)
        self.frames_in += len(good)
        return good

    def receive(self) -> List:
        return self.decode(self.transport.recv())
