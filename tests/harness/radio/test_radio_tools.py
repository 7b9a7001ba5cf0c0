"""`hil radio decode` and the Wireshark dissector (harness/radio/wireshark/hil_radio.lua) on a run's
radio.bin and on a pcapng capture built from it with corrupted, cut, repeated, lost and invented packets:
the two agree field by field on every packet, corrupt ones included, and damaged files decode as far as
they go (docs/radio-debugging.md)."""
import json
import os
import random
import shutil
import subprocess
import sys
import tempfile
import unittest
import xml.etree.ElementTree as ElementTree
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
import radio_capture  # noqa: E402

from hil import radio  # noqa: E402

HIL = os.environ.get("HIL", "build/bin/hil")
SOURCE = Path(os.environ.get("HIL_SOURCE_DIR", "."))
PROFILES = SOURCE / "virtual-device/profiles"
DISSECTOR = SOURCE / "harness/radio/wireshark/hil_radio.lua"
BYTE_NS = 10 * 1_000_000_000 // 38400  # one byte on the paper profile's air


def run(*args, **kw):
    return subprocess.run([str(a) for a in args], capture_output=True, text=True, timeout=300, **kw)


def decode_json(path, *extra):
    r = run(HIL, "radio", "decode", path, "--json", *extra)
    objects = [json.loads(line) for line in r.stdout.splitlines()]
    return r, [o for o in objects if "counters" not in o], objects[-1] if objects else None


def fixture_blocks(stream):
    """The run's bytes as the agreed capture: one block per sent packet, and on uplink-received the same
    with a flipped bit, a lost packet, a cut packet, a repeated packet and invented noise."""
    decoded = radio.decode(stream)
    spans, at = [], 0
    for p in decoded.packets:
        if p.offset > at:
            spans.append((at, p.offset))
        spans.append((p.offset, p.offset + 12 + len(p.payload)))
        at = p.offset + 12 + len(p.payload)
    if at < len(stream):
        spans.append((at, len(stream)))
    rng = random.Random(13)
    blocks = []
    for k, (a, b) in enumerate(spans):
        sent = stream[a:b]
        t_ns = a * BYTE_NS
        received, comment = sent, ""
        if k == 5:
            bit = 8 * 20 + 3
            received = bytearray(sent)
            received[bit // 8] ^= 1 << (bit % 8)
            received, comment = bytes(received), f"bit {bit} flipped"
        elif k == 9:
            received, comment = None, "lost whole in fade 1"
        elif k == 12:
            received, comment = sent[:30], f"bytes 30-{len(sent) - 1} lost in fade 2"
        elif k == 21:  # a status packet's last byte of payload corrupted
            received = bytearray(sent)
            received[-3] ^= 0x40
            received, comment = bytes(received), f"bit {8 * (len(sent) - 3) + 6} flipped"
        blocks.append((0, t_ns, sent, comment))
        if received is not None:
            blocks.append((1, t_ns + 1000, received, comment))
        if k == 15:
            blocks.append((1, t_ns + 2000, sent, "repeated"))
        if k == 17:
            noise = bytes([0xEB, 0x90, 0x11, 0x0E]) + bytes(rng.randrange(256) for _ in range(9))
            blocks.append((1, t_ns + 3000, noise, "false bytes (noise while idle)"))
    commands = [radio_capture.command(0x9, 1), radio_capture.command(0xA, 2, (10000).to_bytes(2, "little")),
                radio_capture.command(0xB, 3, bytes([0, 0, 8])), radio_capture.command(0xD, 4, b"\xA5")]
    for i, c in enumerate(commands):
        blocks.append((2, 500_000_000 + i * 100_000_000, c, ""))
        received = bytearray(c)
        if i == 2:
            received[7] ^= 0x01
        blocks.append((3, 500_002_000 + i * 100_000_000, bytes(received), "bit 56 flipped" if i == 2 else ""))
    return blocks, commands


def dissect(capture):
    """The dissector's packets per frame: a list of dicts of field name -> [shown values], in order."""
    r = run("tshark", "-X", f"lua_script:{DISSECTOR}", "-r", capture, "-T", "pdml")
    if r.returncode != 0:
        raise AssertionError(r.stderr)
    frames = {}
    for packet in ElementTree.fromstring(r.stdout).iter("packet"):
        number = interface = None
        for proto in packet.findall("proto"):
            for field in proto.iter("field"):
                if field.get("name") == "frame.number":
                    number = int(field.get("show"))
                if field.get("name") == "frame.interface_id":
                    interface = int(field.get("show"))
        found = []
        for proto in packet.findall("proto"):
            if proto.get("name") != "hil_radio":
                continue
            fields = {}
            for field in proto.iter("field"):
                if field.get("name"):
                    fields.setdefault(field.get("name"), []).append(field.get("show"))
            found.append(fields)
        frames[number] = (interface, found)
    return frames


def one(fields, name):
    return fields[name][0]


def number(text):
    return int(text, 0)


class Agreement:
    """The dissector against `hil radio decode --json`, field by field, on one capture."""

    def assert_dissector_agrees_with_decode(self, capture, frame_count):
        frames = dissect(capture)
        self.assertEqual(len(frames), frame_count)
        r, packets, _ = decode_json(capture)
        self.assertGreater(len(packets), 0)
        by_frame_offset = {}
        for frame, (interface, found) in frames.items():
            for fields in found:
                if interface == 1 and one(fields, "hil_radio.direction") == "uplink":
                    by_frame_offset[(frame, number(one(fields, "hil_radio.offset")))] = fields
        matched = 0
        for p in packets:
            fields = by_frame_offset.get((p["frame"], p["offset"]))
            self.assertIsNotNone(fields, p)
            matched += 1
            with self.subTest(frame=p["frame"], offset=p["offset"]):
                self.assertEqual(number(one(fields, "hil_radio.sequence")), p["sequence"])
                self.assertEqual(one(fields, "hil_radio.type_name"), p["type"])
                self.assertEqual(number(one(fields, "hil_radio.length")), p["length"])
                self.assertEqual(number(one(fields, "hil_radio.device_time_us")), p["device_time_us"] % 2**32)
                if "hil_radio.truncated_bytes" in fields:
                    # The frame ends inside the packet; the stream decoder read on into the next frame.
                    self.assertEqual(p["crc"], "bad")
                    continue
                self.assertEqual(number(one(fields, "hil_radio.crc")), p["crc_received"])
                self.assertEqual(number(one(fields, "hil_radio.crc_computed")), p["crc_computed"])
                self.assertEqual(one(fields, "hil_radio.crc_status"), p["crc"])
                self.assertEqual(one(fields, "hil_radio.verdict"), p["verdict"])
                self.assertEqual(number(one(fields, "hil_radio.missing_before")), p["missing_before"])
                self.assertEqual(number(one(fields, "hil_radio.skipped_before")), p["skipped_before"])
                self.check_fields(fields, p)
        self.assertEqual(matched, len(packets))
        # Every complete uplink packet the dissector found is one the decoder listed.
        complete = [k for k, f in by_frame_offset.items() if "hil_radio.truncated_bytes" not in f]
        listed = {(p["frame"], p["offset"]) for p in packets}
        self.assertEqual(set(complete) - listed, set())

    def check_fields(self, fields, p):
        f = p["fields"]
        if p["type"] == "samples" and f:
            self.assertEqual(number(one(fields, "hil_radio.scan_count")), f["scan_count"])
            self.assertEqual(number(one(fields, "hil_radio.scan_period_us")), f["scan_period_us"])
            for c, name in enumerate(["acc_x", "acc_y", "acc_z", "gyro_x", "gyro_y", "gyro_z", "temp"]):
                self.assertEqual([number(v) for v in fields[f"hil_radio.code.{name}"]], [s[c] for s in f["codes"]])
        elif p["type"] == "status" and f:
            for key in ("packets_sent", "tx_overflows", "adc_overruns", "fault_flags", "last_temperature_code",
                        "uptime_ms", "battery_mv", "commands_received", "commands_rejected", "resets",
                        "scan_period_us", "sample_packets_in_interval", "sample_crc32"):
                self.assertEqual(number(one(fields, f"hil_radio.status.{key}")), f[key], key)
            self.assertEqual(f"{number(one(fields, 'hil_radio.status.firmware_version_major'))}."
                             f"{number(one(fields, 'hil_radio.status.firmware_version_minor'))}", f["firmware_version"])
            self.assertEqual([number(one(fields, f"hil_radio.status.dac_{a}")) for a in "xyz"], f["dac_codes"])
            self.assertEqual(one(fields, "hil_radio.status.boot_marker") in ("1", "True"), f["boot_marker"])
            self.assertEqual(one(fields, "hil_radio.status.transmitting") in ("1", "True"), f["transmitting"])
        elif p["type"] == "ack" and f:
            self.assertEqual(number(one(fields, "hil_radio.ack.command_sequence")), f["command_sequence"])
            self.assertEqual(number(one(fields, "hil_radio.ack.command_type")), f["command_type"])
        if not f:
            self.assertIn("hil_radio.payload_status", fields, "a payload the decoder refused is flagged")


class Tools(Agreement, unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.dir = Path(cls.tmp.name)
        r = run(HIL, "run", SOURCE / "tests/harness/run/firmware/commands.yaml", "--profiles", PROFILES,
                "--transport", "inproc", "--out", cls.dir / "run", "--quiet")
        if r.returncode != 0:
            raise AssertionError(r.stderr)
        cls.bin = cls.dir / "run" / "radio.bin"
        cls.summary = json.loads((cls.dir / "run" / "summary.json").read_text())
        cls.stream = cls.bin.read_bytes()
        cls.blocks, cls.commands = fixture_blocks(cls.stream)
        cls.pcapng = cls.dir / "radio.pcapng"
        cls.pcapng.write_bytes(radio_capture.capture(cls.blocks))

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_decode_of_radio_bin_gives_the_runs_counters(self):
        r, packets, end = decode_json(self.bin)
        self.assertEqual(r.returncode, 0, r.stderr)
        got = self.summary["radio"]
        self.assertEqual(end["counters"]["packets_ok"], got["packets_sent"])
        self.assertEqual(end["counters"]["bytes_in"], got["bytes_sent"])
        self.assertEqual(end["counters"]["crc_rejected"], 0)
        self.assertEqual(len(packets), got["packets_sent"])
        self.assertEqual({p["type"] for p in packets}, {"samples", "status", "ack"})
        self.assertTrue(packets[0]["fields"]["boot_marker"], "the first packet of a boot is its marker")
        statuses = [p for p in packets if p["type"] == "status"]
        self.assertEqual(statuses[-1]["fields"]["commands_received"], self.summary["firmware_status"]["commands_received"])
        text = run(HIL, "radio", "decode", self.bin)
        self.assertEqual(text.returncode, 0)
        self.assertEqual(len(text.stdout.splitlines()), len(packets) + 1)
        self.assertIn("counters: bytes_in=", text.stdout.splitlines()[-1])

    def test_decode_csv_is_the_runs_samples_csv(self):
        out = self.dir / "decoded.csv"
        r = run(HIL, "radio", "decode", self.bin, "--csv", out, "--profiles", PROFILES)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(out.read_bytes(), (self.dir / "run" / "samples.csv").read_bytes())

    def test_decode_of_the_capture_names_frames_times_and_verdicts(self):
        r, packets, end = decode_json(self.pcapng)
        self.assertEqual(r.returncode, 0, r.stderr)
        verdicts = [p["verdict"] for p in packets]
        self.assertIn("crc_rejected", verdicts)
        self.assertIn("gap", verdicts)
        self.assertIn("duplicate", verdicts)
        self.assertGreaterEqual(end["counters"]["crc_rejected"], 3, "the flipped bits, the cut packet, the false sync")
        for p in packets:
            self.assertGreaterEqual(p["frame"], 1)
            block = self.blocks[p["frame"] - 1]
            self.assertEqual(block[0], 1, "frames count every block; this one is uplink-received")
            self.assertEqual(p["capture_time_ns"], block[1])
        sent = decode_json(self.pcapng, "--interface", "uplink-sent")[2]
        self.assertEqual(sent["counters"]["packets_ok"], self.summary["radio"]["packets_sent"])
        bad = run(HIL, "radio", "decode", self.pcapng, "--interface", "sideways")
        self.assertEqual(bad.returncode, 2)
        self.assertIn("sideways", bad.stderr)

    def test_the_python_decoder_gives_the_same_verdicts(self):
        stream = b"".join(data for interface, _, data, _ in self.blocks if interface == 1)
        python = radio.decode(stream, report_all=True)
        _, packets, end = decode_json(self.pcapng)
        delivered = [p for p in packets if p["verdict"] != "crc_rejected"]
        self.assertEqual([(p.offset, p.sequence, p.verdict, p.missing_before, p.skipped_before) for p in python.packets],
                         [(p["offset"], p["sequence"], p["verdict"], p["missing_before"], p["skipped_before"])
                          for p in delivered])
        for key in ("bytes_in", "packets_ok", "crc_rejected", "header_rejected", "sequence_gaps", "duplicates",
                    "bytes_skipped", "reboots"):
            self.assertEqual(getattr(python.counters, key), end["counters"][key], key)

    def test_damaged_files_decode_as_far_as_they_go(self):
        whole = self.pcapng.read_bytes()
        rng = random.Random(5)
        cases = {"cut.pcapng": whole[: len(whole) * 2 // 3], "padded.pcapng": whole + b"\0" * 29,
                 "cut.bin": self.stream[: len(self.stream) // 2 + 7], "padded.bin": self.stream + b"\xFF" * 100,
                 "garbage.bin": bytes(rng.randrange(256) for _ in range(5000))}
        over = bytearray(whole)
        for _ in range(40):
            over[rng.randrange(300, len(over))] = rng.randrange(256)
        cases["overwritten.pcapng"] = bytes(over)
        over = bytearray(self.stream)
        for _ in range(40):
            over[rng.randrange(len(over))] = rng.randrange(256)
        cases["overwritten.bin"] = bytes(over)
        for name, data in cases.items():
            path = self.dir / name
            path.write_bytes(data)
            r, packets, end = decode_json(path)
            with self.subTest(name):
                self.assertIn(r.returncode, (0, 1), r.stderr)
                self.assertIsNotNone(end)
                self.assertIn("counters", end)
                if name.endswith(".pcapng") and name != "overwritten.pcapng":
                    self.assertEqual(r.returncode, 1, "a damaged capture is reported")
                    self.assertIn("damage", end)
                if name == "cut.pcapng":
                    self.assertGreater(len(packets), 50)
        not_a_capture = self.dir / "nothing.pcapng"
        not_a_capture.write_bytes(whole[:10])
        self.assertEqual(run(HIL, "radio", "decode", not_a_capture).returncode, 1,
                         "a capture cut inside its section header is damaged, with nothing to decode")
        self.assertEqual(run(HIL, "radio", "decode", self.dir / "missing.bin").returncode, 2)

    def test_dissector_and_decode_agree_on_every_packet(self):
        self.assert_dissector_agrees_with_decode(self.pcapng, len(self.blocks))

    def test_dissector_units_are_the_receivers(self):
        frames = dissect(self.dir / "run" / "radio.bin.pcapng" if False else self.pcapng)
        rows = (self.dir / "run" / "samples.csv").read_text().splitlines()
        header = rows[0].split(",")
        first_sample = None
        for frame in sorted(frames):
            interface, found = frames[frame]
            if interface == 0 and found and one(found[0], "hil_radio.type_name") == "samples":
                first_sample = found[0]
                break
        self.assertIsNotNone(first_sample)
        sequence = number(one(first_sample, "hil_radio.sequence"))
        row = next(r.split(",") for r in rows[1:] if int(r.split(",")[1]) == sequence)
        for name, unit in (("acc_x", "m_s2"), ("gyro_z", "deg_s"), ("temp", "c")):
            shown = float(first_sample[f"hil_radio.{name}_{unit}"][0])
            self.assertAlmostEqual(shown, float(row[header.index(f"{name}_{unit}")]), delta=1e-6, msg=name)

    def test_dissector_decodes_the_commands_on_the_downlink(self):
        frames = dissect(self.pcapng)
        sent = [f for n, (i, found) in sorted(frames.items()) if i == 2 for f in found]
        received = [f for n, (i, found) in sorted(frames.items()) if i == 3 for f in found]
        self.assertEqual([number(one(f, "hil_radio.command.type")) for f in sent], [0x9, 0xA, 0xB, 0xD])
        self.assertEqual([number(one(f, "hil_radio.command.sequence")) for f in sent], [1, 2, 3, 4])
        self.assertEqual(number(one(sent[1], "hil_radio.command.scan_period_us")), 10000)
        self.assertEqual(number(one(sent[3], "hil_radio.command.key")), 0xA5)
        self.assertEqual([one(f, "hil_radio.crc_status") for f in sent], ["ok"] * 4)
        self.assertEqual([one(f, "hil_radio.crc_status") for f in received], ["ok", "ok", "bad", "ok"])


class RunCapture(Agreement, unittest.TestCase):
    """The same agreement on a run's own radio.pcapng, written through a channel with every impairment
    on (bit errors, bursts, fades, false bytes, delays), so corrupt packets come from the channel."""

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.dir = Path(cls.tmp.name)
        r = run(HIL, "run", SOURCE / "tests/harness/radio/data/impaired_link.yaml", "--profiles", PROFILES,
                "--transport", "inproc", "--out", cls.dir / "impaired", "--quiet")
        if r.returncode != 0:
            raise AssertionError(r.stderr)
        cls.run_capture = cls.dir / "impaired" / "radio.pcapng"
        cls.run_summary = json.loads((cls.dir / "impaired" / "summary.json").read_text())

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_dissector_and_decode_agree_on_the_runs_own_capture(self):
        r = run("tshark", "-r", self.run_capture, "-T", "fields", "-e", "frame.number")
        self.assertEqual(r.returncode, 0, r.stderr)
        frame_count = len(r.stdout.split())
        self.assertGreater(self.run_summary["radio_channel"]["uplink"]["truth"]["packets_corrupt"], 0)
        self.assert_dissector_agrees_with_decode(self.run_capture, frame_count)
        _, packets, _ = decode_json(self.run_capture)
        self.assertTrue(any(p["crc"] == "bad" for p in packets), "the channel's corrupt packets are among them")


if __name__ == "__main__":
    if shutil.which("tshark") is None:
        print("tshark is required (scripts/bootstrap.sh installs it)", file=sys.stderr)
        sys.exit(1)
    unittest.main()
