"""The parameter protocol as PX4 speaks it (INT32 byte-wise, refusals) and MAVLink FTP's immediate NAKs."""
import struct

import pytest
from pymavlink.dialects.v20 import common as mavlink2

from px4_rig import Rig
from uav4pe_hardware.px4_emulator import ftp
from uav4pe_hardware.px4_emulator.parameters import BytewiseParamValue, raw_param_value_bytes

C = mavlink2


def _as_float(int_value):
    return struct.unpack("<f", struct.pack("<i", int_value))[0]


def _set(rig, name, value, param_type):
    rig.send(rig.companion.decoded(C.MAVLink_param_set_message(1, 1, name.encode(), value, param_type)))
    replies = [m for m in rig.messages("PARAM_VALUE") if m.param_id == name]
    return replies[-1] if replies else None


def _int_of(message):
    return struct.unpack("<i", raw_param_value_bytes(message))[0]


def test_int32_parameters_travel_bytewise_both_ways():
    rig = Rig()
    rig.send(rig.companion.decoded(C.MAVLink_param_request_read_message(1, 1, b"COM_RC_IN_MODE", -1)))
    reply = rig.messages("PARAM_VALUE")[-1]
    assert (reply.param_id, reply.param_type) == ("COM_RC_IN_MODE", C.MAV_PARAM_TYPE_INT32)
    assert _int_of(reply) == 4 and reply.param_value != 4.0            # bytes of int 4, not the float 4.0
    reply = _set(rig, "COM_RC_IN_MODE", _as_float(3), C.MAV_PARAM_TYPE_INT32)
    assert _int_of(reply) == 3 and rig.emulator.params["COM_RC_IN_MODE"] == 3
    reply = _set(rig, "SYS_AUTOSTART", _as_float(4011), C.MAV_PARAM_TYPE_INT32)
    assert _int_of(reply) == 4011 and rig.emulator.params["SYS_AUTOSTART"] == 4011


def test_real32_parameters_and_the_whole_list_in_px4_order():
    rig = Rig()
    reply = _set(rig, "COM_OF_LOSS_T", 0.7, C.MAV_PARAM_TYPE_REAL32)
    assert reply.param_value == pytest.approx(0.7) and rig.emulator.params["COM_OF_LOSS_T"] == pytest.approx(0.7)
    rig.messages(clear=True)
    rig.send(rig.companion.decoded(C.MAVLink_param_request_list_message(1, 1)))
    values = rig.messages("PARAM_VALUE")
    names = [m.param_id for m in values]
    assert names == sorted(names) and len(names) == len(rig.emulator.params)
    assert [m.param_index for m in values] == list(range(len(names)))
    assert {m.param_count for m in values} == {len(names)}
    rig.messages(clear=True)
    rig.send(rig.companion.decoded(C.MAVLink_param_request_read_message(1, 1, b"", 3)))
    assert rig.messages("PARAM_VALUE")[0].param_id == names[3]


@pytest.mark.parametrize("name, value, param_type, kept", [
    ("BAT1_N_CELLS", _as_float(0), C.MAV_PARAM_TYPE_INT32, 3),          # below the range: would divide by 0
    ("COM_RC_IN_MODE", _as_float(99), C.MAV_PARAM_TYPE_INT32, 4),
    ("COM_OF_LOSS_T", float("nan"), C.MAV_PARAM_TYPE_REAL32, 1.0),
    ("COM_OF_LOSS_T", float("inf"), C.MAV_PARAM_TYPE_REAL32, 1.0),
    ("SIM_BAT_DRAIN", -5.0, C.MAV_PARAM_TYPE_REAL32, 60.0),
    ("SYS_AUTOSTART", float("nan"), C.MAV_PARAM_TYPE_INT32, 4001),       # NaN bits are the int 2143289344
])
def test_invalid_values_are_answered_with_the_old_value(name, value, param_type, kept):
    rig = Rig()
    reply = _set(rig, name, value, param_type)
    assert rig.emulator.params[name] == kept
    got = _int_of(reply) if param_type == C.MAV_PARAM_TYPE_INT32 else reply.param_value
    assert got == pytest.approx(kept)
    assert any(t.startswith("[pm] refused %s" % name) for t in rig.texts())
    rig.run(1.1, stream=False)
    assert rig.messages("HEARTBEAT")                                      # still alive


def test_unknown_names_and_type_mismatches_are_not_written():
    rig = Rig()
    assert _set(rig, "NO_SUCH_PARAM", 1.0, C.MAV_PARAM_TYPE_REAL32) is None
    assert "[pm] unknown param: NO_SUCH_PARAM" in rig.texts()
    assert _set(rig, "COM_RC_IN_MODE", 3.0, C.MAV_PARAM_TYPE_REAL32) is None   # an INT32 sent as REAL32
    assert "[pm] param types mismatch param: COM_RC_IN_MODE" in rig.texts()
    assert rig.emulator.params["COM_RC_IN_MODE"] == 4


def test_every_int32_bit_pattern_is_sent_exactly():
    mav = C.MAVLink(None)
    for value in (4, -1, 2139095041, -2147483648, 2147483647):          # 2139095041 is a signalling NaN as float
        message = BytewiseParamValue(b"X", struct.pack("<i", value), C.MAV_PARAM_TYPE_INT32, 1, 0)
        decoded = mav.decode(bytearray(message.pack(mav)))
        assert _int_of(decoded) == value


def _ftp_request(rig, opcode, seq, path=b"", size=None):
    header = ftp.HEADER.pack(seq, 0, opcode, len(path) if size is None else size, 0, 0, 0, 0)
    payload = list((header + path).ljust(251, b"\x00"))
    rig.send(rig.companion.decoded(C.MAVLink_file_transfer_protocol_message(0, 1, 1, payload)))
    reply = rig.messages("FILE_TRANSFER_PROTOCOL")[-1]
    fields = ftp.HEADER.unpack_from(bytes(bytearray(reply.payload)))
    return reply, fields, bytes(bytearray(reply.payload))[ftp.HEADER.size:ftp.HEADER.size + fields[3]]


def test_ftp_requests_get_an_immediate_nak_as_px4_without_files():
    rig = Rig()
    reply, fields, data = _ftp_request(rig, ftp.OP_OPEN_RO, 7, b"@PARAM/param.pck")   # MAVProxy's first try
    assert (reply.target_system, reply.target_component) == (1, 191)
    assert fields[0] == 8 and fields[2] == ftp.NAK and fields[4] == ftp.OP_OPEN_RO
    assert data == bytes([ftp.ERR_FILE_NOT_FOUND])
    again, _, _ = _ftp_request(rig, ftp.OP_OPEN_RO, 7, b"@PARAM/param.pck")          # lost reply: the same again
    assert again is reply
    _, fields, data = _ftp_request(rig, ftp.OP_READ, 8)
    assert fields[2] == ftp.NAK and data == bytes([ftp.ERR_INVALID_SESSION])
    _, fields, data = _ftp_request(rig, ftp.OP_CREATE, 9, b"/fs/x")
    assert data[0] == ftp.ERR_FAIL_ERRNO and len(data) == 2
    _, fields, data = _ftp_request(rig, ftp.OP_RESET, 10)
    assert fields[2] == ftp.ACK and data == b""
    _, fields, data = _ftp_request(rig, 77, 11)
    assert data == bytes([ftp.ERR_UNKNOWN_COMMAND])
    _, fields, data = _ftp_request(rig, ftp.OP_LIST, 12, size=250)
    assert data == bytes([ftp.ERR_INVALID_DATA_SIZE])
