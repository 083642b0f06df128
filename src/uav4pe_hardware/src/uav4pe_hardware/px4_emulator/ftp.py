"""MAVLink FTP answered the way PX4's `mavlink_ftp.cpp` answers on a vehicle with nothing to serve.

The emulator has no file system behind its FTP server, so every request is answered at once, and a client such as
MAVProxy (which tries `@PARAM/param.pck` first) falls back to PARAM_REQUEST_LIST without waiting for its timeout:

* ResetSessions and None: ACK; TerminateSession, ReadFile, BurstReadFile, WriteFile: NAK InvalidSession (no
  session is ever open);
* OpenFileRO, ListDirectory, RemoveFile, RemoveDirectory, Rename, TruncateFile, CalcFileCRC32: NAK FileNotFound;
* CreateFile, OpenFileWO, CreateDirectory: NAK FailErrno with errno EROFS (read-only);
* any other opcode: NAK UnknownCommand; a size field over 239: NAK InvalidDataSize.

Replies carry the request's sequence number + 1 and its opcode in req_opcode, and go to the requesting system and
component; a repeated request (the sequence number and opcode of the last one answered) gets the same reply
again. Requests addressed to another system or component (0 means any) are ignored.
"""
import errno
import struct
from typing import Optional

from pymavlink.dialects.v20 import common as mavlink2

HEADER = struct.Struct("<HBBBBBBI")      # seq, session, opcode, size, req_opcode, burst_complete, padding, offset
MAX_DATA = 239
ACK, NAK = 128, 129
(OP_NONE, OP_TERMINATE, OP_RESET, OP_LIST, OP_OPEN_RO, OP_READ, OP_CREATE, OP_WRITE, OP_REMOVE_FILE, OP_MKDIR,
 OP_RMDIR, OP_OPEN_WO, OP_TRUNCATE, OP_RENAME, OP_CRC32, OP_BURST_READ) = range(16)
ERR_FAIL_ERRNO, ERR_INVALID_DATA_SIZE, ERR_INVALID_SESSION, ERR_UNKNOWN_COMMAND, ERR_FILE_NOT_FOUND = 2, 3, 4, 7, 10

_ANSWERS = {
    OP_NONE: None, OP_RESET: None,
    OP_TERMINATE: (ERR_INVALID_SESSION,), OP_READ: (ERR_INVALID_SESSION,), OP_BURST_READ: (ERR_INVALID_SESSION,),
    OP_WRITE: (ERR_INVALID_SESSION,),
    OP_OPEN_RO: (ERR_FILE_NOT_FOUND,), OP_LIST: (ERR_FILE_NOT_FOUND,), OP_REMOVE_FILE: (ERR_FILE_NOT_FOUND,),
    OP_RMDIR: (ERR_FILE_NOT_FOUND,), OP_RENAME: (ERR_FILE_NOT_FOUND,), OP_TRUNCATE: (ERR_FILE_NOT_FOUND,),
    OP_CRC32: (ERR_FILE_NOT_FOUND,),
    OP_CREATE: (ERR_FAIL_ERRNO, errno.EROFS), OP_OPEN_WO: (ERR_FAIL_ERRNO, errno.EROFS),
    OP_MKDIR: (ERR_FAIL_ERRNO, errno.EROFS),
}


class FtpServer:
    """Answers FILE_TRANSFER_PROTOCOL requests; `out` has emit(message)."""

    def __init__(self, out, system_id: int, component_id: int):
        self.out = out
        self.system_id = system_id
        self.component_id = component_id
        self._last: Optional[tuple] = None     # (requester, request seq, opcode, reply message)

    def on_message(self, m, now: float) -> None:
        if m.target_system not in (0, self.system_id) or m.target_component not in (0, self.component_id):
            return
        payload = bytes(bytearray(m.payload))
        if len(payload) < HEADER.size:
            return
        seq, session, opcode, size, _, _, _, offset = HEADER.unpack_from(payload)
        requester = (m.get_srcSystem(), m.get_srcComponent())
        if self._last is not None and self._last[:3] == (requester, seq, opcode):
            self.out.emit(self._last[3])      # our answer was lost and the request came again
            return
        if size > MAX_DATA:
            answer = (ERR_INVALID_DATA_SIZE,)
        else:
            answer = _ANSWERS.get(opcode, (ERR_UNKNOWN_COMMAND,))
        data = bytes(answer) if answer else b""
        header = HEADER.pack((seq + 1) & 0xFFFF, session, NAK if answer else ACK, len(data), opcode, 0, 0, offset)
        body = (header + data).ljust(251, b"\x00")
        reply = mavlink2.MAVLink_file_transfer_protocol_message(0, requester[0], requester[1], list(body))
        self._last = (requester, seq, opcode, reply)
        self.out.emit(reply)
