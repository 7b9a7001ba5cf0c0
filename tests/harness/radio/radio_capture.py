"""A small pcapng writer for test fixtures, written from the capture layout of docs/radio-channel.md
("The capture"): one little-endian section, the four interfaces in their order, enhanced packet blocks
with nanosecond timestamps and comments. The run's own writer is not used, so that the tests check the
layout, not one implementation against itself."""
import struct

from hil.radio import crc16_ccitt_false as crc16  # the command packets' CRC, as the link uses it

LINKTYPE_USER0 = 147
INTERFACES = ("uplink-sent", "uplink-received", "downlink-sent", "downlink-received")


def _options(options):
    out = b""
    for code, value in options:
        out += struct.pack("<HH", code, len(value)) + value + b"\0" * (-len(value) % 4)
    return out + struct.pack("<HH", 0, 0) if options else b""


def _block(block_type, body):
    total = len(body) + 12
    return struct.pack("<II", block_type, total) + body + struct.pack("<I", total)


def section_header():
    body = struct.pack("<IHHq", 0x1A2B3C4D, 1, 0, -1) + _options([(4, b"hil")])
    return _block(0x0A0D0D0A, body)


def interface(name, description=""):
    body = struct.pack("<HHI", LINKTYPE_USER0, 0, 0)
    body += _options([(2, name.encode()), (3, (description or name).encode()), (9, b"\x09")])
    return _block(0x00000001, body)


def packet(interface_id, t_ns, data, comment=""):
    body = struct.pack("<IIIII", interface_id, t_ns >> 32, t_ns & 0xFFFFFFFF, len(data), len(data))
    body += data + b"\0" * (-len(data) % 4)
    if comment:
        body += _options([(1, comment.encode())])
    return _block(0x00000006, body)


def capture(blocks):
    """blocks: (interface id, t_ns, bytes, comment) in file order."""
    out = section_header() + b"".join(interface(name) for name in INTERFACES)
    return out + b"".join(packet(*b) for b in blocks)


def command(kind, sequence, payload=b""):
    """A downlink command packet (docs/radio-protocol.md, "Command packet")."""
    body = struct.pack("<BBH", 0x10 | kind, len(payload), sequence) + payload
    return b"\x14\x6F" + body + struct.pack("<H", crc16(body))
