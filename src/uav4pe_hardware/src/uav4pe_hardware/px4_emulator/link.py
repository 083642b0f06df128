"""The emulator's MAVLink links and I/O loop.

Like PX4 SITL's offboard link it binds 127.0.0.1:14580 and sends to 127.0.0.1:14540; the first peer that talks to
it becomes its partner for good (PX4's rule: a second ground station or a stray datagram does not take the
telemetry away). An optional second link (`gcs_url`, e.g. PX4 SITL's GCS link udp://127.0.0.1:18570@127.0.0.1:14550)
serves a ground station at the same time; every message goes out on both links. Any transport URL of
`uav4pe_hardware.mavlink_transport` works (serial devices and ptys for the real-mode path, TCP).

The loop survives anything one message can do: an exception while handling a message, advancing the vehicle or
packing a message is caught, counted per kind, and logged once per kind; the loop goes on answering.
"""
import select
import threading
from typing import List, Optional

from uav4pe_hardware.mavlink_transport import MavlinkCodec, open_transport


class EmulatorLink:
    """The transports and codecs of one emulator, and its I/O loop."""

    def __init__(self, config, transport=None):
        self.config = config
        self.transport = transport
        self.codec: Optional[MavlinkCodec] = None
        self.gcs_codec: Optional[MavlinkCodec] = None

    def open(self) -> None:
        if self.transport is None:
            self.transport = open_transport(self.config.url, follow_sender=False, keep_first_sender=True)
        if self.codec is None or self.codec.transport is not self.transport:
            self.codec = MavlinkCodec(self.transport, self.config.system_id, self.config.component_id)
        if self.config.gcs_url and self.gcs_codec is None:
            self.gcs_codec = MavlinkCodec(open_transport(self.config.gcs_url, follow_sender=False,
                                                         keep_first_sender=True),
                                          self.config.system_id, self.config.component_id)

    def codecs(self) -> List[MavlinkCodec]:
        return [c for c in (self.codec, self.gcs_codec) if c is not None]

    @property
    def local_address(self):
        self.open()
        return getattr(self.transport, "local_address", None)

    def close(self) -> None:
        if self.transport is not None:
            self.transport.close()
            self.transport = None
        if self.gcs_codec is not None:
            self.gcs_codec.transport.close()
            self.gcs_codec = None

    def flush(self, emulator) -> None:
        out = emulator.take_outbox()
        if emulator.mute_tx:
            return
        for codec in self.codecs():
            for message in out:
                try:
                    codec.send(message)
                except Exception as exc:  # a message that cannot be packed must not stop the loop
                    emulator.report_fault("sending %s" % message.get_type(), exc)

    def serve(self, emulator, stop: threading.Event) -> None:
        """Receive and handle, advance the vehicle and its streams, send; until `stop` is set."""
        self.open()
        clock = emulator.clock
        period = 1.0 / self.config.physics_rate_hz
        while not stop.is_set():
            now = clock()
            try:
                emulator.advance(now)
            except Exception as exc:
                emulator.report_fault("advancing the vehicle", exc)
            self.flush(emulator)
            wake = min(emulator.last_advance_s + period, emulator.next_stream_s())
            try:
                codecs = self.codecs()
                readable, _, _ = select.select([c.transport.fileno() for c in codecs], [], [],
                                               max(0.0, wake - clock()))
                for codec in codecs:
                    if codec.transport.fileno() in readable:
                        messages = codec.receive()
                        now = clock()
                        for message in messages:
                            try:
                                emulator.handle(message, now)
                            except Exception as exc:
                                emulator.report_fault("handling %s" % message.get_type(), exc)
                if readable:
                    self.flush(emulator)
            except (ConnectionError, OSError, ValueError) as exc:
                if stop.is_set():
                    break
                emulator.log("px4 emulator I/O error: %s" % exc)
                stop.wait(0.05)
