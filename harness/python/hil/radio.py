"""The firmware's radio packet format, version 1, decoded from its specification alone
(docs/radio-protocol.md): sync hunt with resynchronisation, header and CRC-16 checks, sequence gaps,
duplicates, device-time unwrapping, and the sample, status and acknowledgement payloads.

It shares no code with the C++ decoder (harness/radio/); the tests check that both read a run's
radio.bin the same way.
"""
from dataclasses import dataclass, field
import struct
import zlib

import numpy as np

SYNC = b"\xEB\x90"
VERSION = 1
SAMPLES, STATUS, ACK = 1, 2, 3
CHANNELS = 7
MAX_SCANS = 24
STATUS_PAYLOAD_BYTES = 47
ACK_BASE_BYTES, ACK_MAX_BYTES = 4, 70
STATE_TRANSMITTING, STATE_BOOT = 0x01, 0x02  # status packet state bits; STATE_BOOT: the boot marker
RESET_CAUSE_NAMES = ["power_on", "watchdog", "software", "brown_out"]  # the status packet's reset_cause
FAULT_FLAG_NAMES = ["nvm_invalid", "watchdog_reset", "zeroing_saturated", "plausibility", "stuck", "at_rail",
                    "out_of_range", "too_noisy"]


def crc16_ccitt_false(data: bytes) -> int:
    """CRC-16/CCITT-FALSE: polynomial 0x1021, initial 0xFFFF, not reflected, no final XOR."""
    crc = 0xFFFF
    for byte in data:
        crc ^= byte << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) & 0xFFFF if crc & 0x8000 else (crc << 1) & 0xFFFF
    return crc


def sample_payload_bytes(scans: int) -> int:
    """N of a sample packet with `scans` scans: 3 + ceil(7·k·12/8)."""
    return 3 + (CHANNELS * scans * 12 + 7) // 8


_SCANS_BY_LENGTH = {sample_payload_bytes(k): k for k in range(1, MAX_SCANS + 1)}


def header_is_plausible(version_type: int, length: int) -> bool:
    if version_type >> 4 != VERSION:
        return False
    kind = version_type & 0x0F
    if kind == SAMPLES:
        return length in _SCANS_BY_LENGTH
    if kind == STATUS:
        return length == STATUS_PAYLOAD_BYTES
    if kind == ACK:
        return length == ACK_BASE_BYTES or ACK_BASE_BYTES + 3 <= length <= ACK_MAX_BYTES
    return False


def unpack12(data: bytes, count: int) -> list:
    """`count` 12-bit codes packed two in three bytes, an odd last one in two."""
    codes = []
    i = 0
    while len(codes) + 2 <= count:
        b0, b1, b2 = data[i], data[i + 1], data[i + 2]
        codes.append(b0 | ((b1 & 0x0F) << 8))
        codes.append((b1 >> 4) | (b2 << 4))
        i += 3
    if len(codes) < count:
        codes.append(data[i] | ((data[i + 1] & 0x0F) << 8))
    return codes


@dataclass
class Packet:
    kind: int          # SAMPLES, STATUS or ACK
    sequence: int
    device_time_us: int  # unwrapped to 64 bits
    payload: bytes
    offset: int        # of the sync word in the stream
    verdict: str = "first"   # first, next, gap, reboot (delivered); duplicate, old (only with report_all)
    missing_before: int = 0  # sequence numbers missing before this packet (gap, reboot)
    skipped_before: int = 0  # bytes skipped since the previous accepted packet


@dataclass
class Counters:
    bytes_in: int = 0
    packets_ok: int = 0        # accepted and delivered (not duplicates or old)
    crc_rejected: int = 0
    header_rejected: int = 0
    sequence_gaps: int = 0
    duplicates: int = 0        # accepted, but repeating or behind the last delivered packet
    bytes_skipped: int = 0     # not part of an accepted packet: bytes_in = accepted bytes + bytes_skipped
    reboots: int = 0           # boots recognised (boot marker, or a status packet's reset count / uptime)


@dataclass
class Decoded:
    packets: list = field(default_factory=list)
    counters: Counters = field(default_factory=Counters)


def _starts_a_boot(kind: int, payload: bytes, last_status) -> bool:
    """A status packet with the boot marker, or whose reset count or uptime shows a boot since the last
    accepted status packet (docs/radio-protocol.md, "Reboots")."""
    if kind != STATUS:
        return False
    if payload[35] & STATE_BOOT:
        return True
    uptime_ms, = struct.unpack_from("<I", payload, 18)
    resets, = struct.unpack_from("<H", payload, 32)
    return last_status is not None and (resets != last_status[0] or uptime_ms < last_status[1])


def decode(stream: bytes, report_all: bool = False) -> Decoded:
    """Every accepted packet of a whole stream, with the receiver's counters (docs/radio-protocol.md,
    "Receiver rules"). report_all: duplicates and old packets are listed too (with their verdict)."""
    out = Decoded()
    c = out.counters
    c.bytes_in = len(stream)
    i = 0
    accepted_end = 0  # bytes before this are accounted for (accepted or skipped)
    last_sequence = None
    last_raw_time = None
    last_status = None  # (resets, uptime_ms) of the last accepted status packet
    time_us = 0
    n = len(stream)
    while True:
        j = stream.find(SYNC, i)
        if j < 0 or j + 4 > n:
            break
        version_type, length = stream[j + 2], stream[j + 3]
        if not header_is_plausible(version_type, length):
            c.header_rejected += 1
            i = j + 1
            continue
        end = j + 12 + length
        if end > n:
            i = j + 1  # an incomplete candidate at the end: search inside it
            continue
        crc = stream[end - 2] | (stream[end - 1] << 8)
        if crc16_ccitt_false(stream[j + 2:end - 2]) != crc:
            c.crc_rejected += 1
            i = j + 1
            continue
        sequence, raw_time = struct.unpack_from("<HI", stream, j + 4)
        kind, payload = version_type & 0x0F, bytes(stream[j + 10:end - 2])
        skipped = j - accepted_end
        c.bytes_skipped += skipped
        accepted_end = end
        i = end
        boot = _starts_a_boot(kind, payload, last_status)
        verdict, missing, anchor = "first", 0, last_raw_time is None
        if last_sequence is not None:
            d = (sequence - last_sequence) % 65536
            forward = 1 <= d <= 32768
            if d == 0 or (not forward and not boot):
                c.duplicates += 1
                if report_all:
                    out.packets.append(Packet(kind, sequence, time_us, payload, j,
                                              "duplicate" if d == 0 else "old", 0, skipped))
                continue
            if forward:
                missing = d - 1
                c.sequence_gaps += missing
            else:
                anchor = True  # a power-up restarted the numbering and the clock
            verdict = "reboot" if boot else "next" if d == 1 else "gap"
            c.reboots += boot
        if anchor:
            time_us = raw_time
        else:
            delta = (raw_time - last_raw_time) & 0xFFFFFFFF
            time_us += delta - (1 << 32) if delta >= (1 << 31) else delta
        if kind == STATUS:
            last_status = (struct.unpack_from("<H", payload, 32)[0], struct.unpack_from("<I", payload, 18)[0])
        last_sequence, last_raw_time = sequence, raw_time
        c.packets_ok += 1
        out.packets.append(Packet(kind, sequence, time_us, payload, j, verdict, missing, skipped))
    c.bytes_skipped += n - accepted_end
    return out


def parse_samples(payload: bytes):
    """(scan period µs, codes as an array of shape (k, 7)) of a sample payload; ValueError if malformed."""
    if len(payload) < 3:
        raise ValueError(f"sample payload of {len(payload)} bytes: too short for its header")
    scans, period_us = payload[0], struct.unpack_from("<H", payload, 1)[0]
    if not 1 <= scans <= MAX_SCANS or sample_payload_bytes(scans) != len(payload):
        raise ValueError(f"sample payload of {len(payload)} bytes cannot hold {scans} scans")
    if (scans * CHANNELS) % 2 == 1 and payload[-1] & 0xF0:
        raise ValueError("the odd last code's padding nibble is not 0: a malformed payload")
    codes = unpack12(payload[3:], scans * CHANNELS)
    return period_us, np.array(codes, dtype=np.uint16).reshape(scans, CHANNELS)


def parse_status(payload: bytes) -> dict:
    """The fields of a status payload (type 2, N = 47) by their names in docs/radio-protocol.md."""
    if len(payload) != STATUS_PAYLOAD_BYTES:
        raise ValueError(f"status payload of {len(payload)} bytes, expected {STATUS_PAYLOAD_BYTES}")
    (packets_sent, tx_overflows, adc_overruns, fault_flags, temperature_code, major, minor, uptime_ms, battery_mv,
     commands_received, commands_rejected, resets, reset_cause, state, scan_period_us) = struct.unpack_from(
        "<IIIHHBBIHIIHBBH", payload, 0)
    trims = list(payload[38:41])
    interval_packets, interval_crc32 = struct.unpack_from("<HI", payload, 41)
    return {"packets_sent": packets_sent, "tx_overflows": tx_overflows, "adc_overruns": adc_overruns,
            "fault_flags": fault_flags, "last_temperature_code": temperature_code,
            "firmware_version": f"{major}.{minor}", "uptime_ms": uptime_ms, "battery_mv": battery_mv,
            "commands_received": commands_received, "commands_rejected": commands_rejected, "resets": resets,
            "reset_cause": reset_cause,
            "reset_cause_name": RESET_CAUSE_NAMES[reset_cause] if reset_cause < len(RESET_CAUSE_NAMES) else
            f"cause_{reset_cause}", "transmitting": bool(state & STATE_TRANSMITTING),
            "boot_marker": bool(state & STATE_BOOT), "scan_period_us": scan_period_us,
            "dac_codes": trims, "sample_packets_in_interval": interval_packets, "sample_crc32": interval_crc32}


def parse_ack(payload: bytes) -> dict:
    """An acknowledgement (type 3): the command's sequence and type, its status, and NVM data if any;
    ValueError if malformed."""
    if len(payload) < ACK_BASE_BYTES or (len(payload) > ACK_BASE_BYTES and len(payload) < ACK_BASE_BYTES + 3):
        raise ValueError(f"acknowledgement payload of {len(payload)} bytes: N is 4 or 7 … 70")
    command_sequence, command_type, status = struct.unpack_from("<HBB", payload, 0)
    ack = {"command_sequence": command_sequence, "command_type": command_type, "status": status}
    if len(payload) > ACK_BASE_BYTES:
        ack["nvm_offset"] = struct.unpack_from("<H", payload, 4)[0]
        ack["nvm_data"] = bytes(payload[6:])
    return ack


def sample_table(decoded: Decoded):
    """Every decoded scan: (device time s, sequence, codes (n, 7)) as NumPy arrays, scan i of a packet at
    its time + i × period."""
    t, seq, codes = [], [], []
    for p in decoded.packets:
        if p.kind != SAMPLES:
            continue
        period_us, block = parse_samples(p.payload)
        for i in range(block.shape[0]):
            t.append((p.device_time_us + i * period_us) * 1e-6)
            seq.append(p.sequence)
        codes.append(block)
    codes = np.vstack(codes) if codes else np.zeros((0, CHANNELS), dtype=np.uint16)
    return np.array(t), np.array(seq, dtype=np.int64), codes


def end_to_end_crc32(payloads) -> int:
    """The status packet's interval check: CRC-32 (zlib) of sample payloads in order."""
    crc = 0
    for p in payloads:
        crc = zlib.crc32(p, crc)
    return crc
