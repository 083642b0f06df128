"""The tolerant MAVLink 2 decoder: valid frames survive any garbage around them (property test), split reads are
reassembled, and nothing raises."""
from hypothesis import given
from hypothesis import strategies as st
from pymavlink.dialects.v20 import common as mavlink2

from uav4pe_hardware.mavlink_transport import MavlinkCodec


class NullTransport:
    def send(self, data):
        pass


def _frames(n):
    mav = mavlink2.MAVLink(None, srcSystem=1, srcComponent=1)
    frames = []
    for i in range(n):
        mav.seq = i % 256
        frames.append(bytes(mavlink2.MAVLink_local_position_ned_message(i, float(i), 2.0, -3.0, 0, 0, 0).pack(mav)))
    return frames


@given(st.lists(st.binary(max_size=120), min_size=1, max_size=8), st.integers(1, 64))
def test_every_valid_frame_is_recovered_from_garbage(garbage, chunk):
    frames = _frames(len(garbage))
    stream = b"".join(g + f for g, f in zip(garbage, frames))
    stream += bytes(300)  # trailing bytes let a false frame start near the end fail its checksum
    codec = MavlinkCodec(NullTransport(), 255, 190)
    decoded = []
    for start in range(0, len(stream), chunk):  # arbitrary read boundaries
        decoded += codec.decode(stream[start:start + chunk])
    got = [m.time_boot_ms for m in decoded if m.get_type() == "LOCAL_POSITION_NED"]
    assert got == list(range(len(frames)))


def test_truncated_and_bit_flipped_frames_are_counted_not_raised():
    frames = _frames(3)
    flipped = bytearray(frames[1])
    flipped[12] ^= 0x40
    codec = MavlinkCodec(NullTransport(), 255, 190)
    decoded = codec.decode(frames[0][:7] + frames[0] + bytes(flipped) + frames[2] + bytes(300))
    assert [m.time_boot_ms for m in decoded] == [0, 2]
    assert codec.bad_frames >= 2
