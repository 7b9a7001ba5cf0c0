"""The Python radio decoder (written from docs/radio-protocol.md) against the page's worked examples and
against the C++ decoder's reading of a real run."""
import os
import subprocess
import tempfile
import unittest
from pathlib import Path

import numpy as np

import hil
from hil import radio

HIL = os.environ.get("HIL", "build/bin/hil")
SOURCE = Path(os.environ.get("HIL_SOURCE_DIR", "."))

SAMPLE_EXAMPLE = bytes.fromhex("EB 90 11 0E 34 12 EF CD AB 89 01 88 13 23 61 45 89 C7 AB EF 0D 0F FF 0F 56 0C")
STATUS_EXAMPLE = bytes.fromhex(
    "EB 90 12 2F EF BE 04 03 02 01 44 33 22 11 05 00 00 00 02 00 01 00 03 80 BC 0A 00 02"
    "EF CD AB 00 74 0E 07 00 00 00 02 00 00 00 01 00 01 01 88 13 80 7E 83 32 00 EF BE AD DE E4 F8")
ACK_EXAMPLE = bytes.fromhex("EB 90 13 04 07 00 00 10 00 00 34 12 0A 00 20 E8")


class WorkedExamples(unittest.TestCase):
    def test_crc_check_value(self):
        self.assertEqual(radio.crc16_ccitt_false(b"123456789"), 0x29B1)

    def test_sample_packet(self):
        d = radio.decode(SAMPLE_EXAMPLE)
        self.assertEqual(len(d.packets), 1)
        p = d.packets[0]
        self.assertEqual((p.kind, p.sequence, p.device_time_us), (radio.SAMPLES, 0x1234, 0x89ABCDEF))
        period, codes = radio.parse_samples(p.payload)
        self.assertEqual(period, 5000)
        self.assertEqual(codes.tolist(), [[0x123, 0x456, 0x789, 0xABC, 0xDEF, 0x0F0, 0xFFF]])

    def test_status_packet(self):
        p = radio.decode(STATUS_EXAMPLE).packets[0]
        s = radio.parse_status(p.payload)
        self.assertEqual((p.sequence, p.device_time_us), (0xBEEF, 0x01020304))
        self.assertEqual(s["packets_sent"], 0x11223344)
        self.assertEqual(s["fault_flags"], 0x8003)
        self.assertEqual(s["firmware_version"], "0.2")
        self.assertEqual(s["battery_mv"], 3700)
        self.assertEqual((s["resets"], s["reset_cause"], s["transmitting"]), (1, 1, True))
        self.assertEqual(s["reset_cause_name"], "watchdog")
        brown_out = bytearray(p.payload)
        brown_out[34] = 3
        self.assertEqual(radio.parse_status(bytes(brown_out))["reset_cause_name"], "brown_out")
        self.assertEqual(s["dac_codes"], [0x80, 0x7E, 0x83])
        self.assertEqual((s["sample_packets_in_interval"], s["sample_crc32"]), (50, 0xDEADBEEF))

    def test_acknowledgement(self):
        a = radio.parse_ack(radio.decode(ACK_EXAMPLE).packets[0].payload)
        self.assertEqual(a, {"command_sequence": 0x1234, "command_type": 0xA, "status": 0})

    def test_resynchronises_after_garbage_and_counts_every_byte(self):
        garbage = bytes([0xEB, 0x90, 0x11, 0x0E, 0xEB, 0x00, 0x55])
        d = radio.decode(garbage + SAMPLE_EXAMPLE + STATUS_EXAMPLE[:-1] + b"\xEB")
        self.assertEqual(len(d.packets), 1)
        c = d.counters
        self.assertEqual(c.bytes_in, c.bytes_skipped + len(SAMPLE_EXAMPLE))
        self.assertGreaterEqual(c.crc_rejected + c.header_rejected, 1)

    def test_gaps_duplicates_and_wrap(self):
        def sample(seq, t):
            body = bytearray(SAMPLE_EXAMPLE[2:-2])
            body[2:4] = seq.to_bytes(2, "little")
            body[4:8] = t.to_bytes(4, "little")
            crc = radio.crc16_ccitt_false(bytes(body))
            return b"\xEB\x90" + bytes(body) + crc.to_bytes(2, "little")
        stream = sample(65534, 0xFFFFFF00) + sample(65535, 0xFFFFFFF0) + sample(65535, 0xFFFFFFF0) + sample(2, 0x100)
        d = radio.decode(stream)
        self.assertEqual([p.sequence for p in d.packets], [65534, 65535, 2])
        self.assertEqual((d.counters.duplicates, d.counters.sequence_gaps), (1, 2))
        self.assertEqual(d.packets[-1].device_time_us, (1 << 32) + 0x100)


class AgainstTheCppDecoder(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        out = Path(cls.tmp.name) / "run"
        subprocess.run([HIL, "run", str(SOURCE / "scenarios/rotation_60deg_1hz.yaml"), "--out", str(out), "--quiet"],
                       check=True, timeout=120)
        cls.run_ = hil.load_run(out)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_counters_agree(self):
        ours = self.run_.radio_capture.counters
        theirs = self.run_.summary["radio"]
        self.assertEqual(ours.packets_ok, theirs["packets_received"])
        self.assertEqual(ours.crc_rejected, theirs["crc_rejected"])
        self.assertEqual(ours.header_rejected, theirs["header_rejected"])
        self.assertEqual(ours.sequence_gaps, theirs["sequence_gaps"])
        self.assertEqual(ours.bytes_skipped, theirs["bytes_skipped"])
        kinds = [p.kind for p in self.run_.radio_capture.packets]
        self.assertEqual(kinds.count(radio.SAMPLES), theirs["sample_packets"])
        self.assertEqual(kinds.count(radio.STATUS), theirs["status_packets"])

    def test_every_scan_agrees_with_samples_csv(self):
        t, seq, codes = self.run_.radio_samples()
        samples = self.run_.tables["samples"]
        names = ["acc_x", "acc_y", "acc_z", "gyro_x", "gyro_y", "gyro_z", "temp"]
        self.assertEqual(len(t), len(samples))
        np.testing.assert_array_equal(np.round(t * 1e6), np.round(samples["t_s"] * 1e6))
        for k, name in enumerate(names):
            np.testing.assert_array_equal(codes[:, k], samples[name + "_code"].astype(np.uint16), err_msg=name)

    def test_the_last_status_agrees_with_the_summary(self):
        status = [p for p in self.run_.radio_capture.packets if p.kind == radio.STATUS][-1]
        ours = radio.parse_status(status.payload)
        theirs = self.run_.summary["firmware_status"]
        for key in ("packets_sent", "tx_overflows", "adc_overruns", "fault_flags", "resets", "scan_period_us",
                    "sample_crc32", "sample_packets_in_interval", "uptime_ms", "dac_codes", "firmware_version"):
            self.assertEqual(ours[key], theirs[key], key)

    def test_the_end_to_end_check_holds(self):
        payloads, checked = [], 0
        for p in self.run_.radio_capture.packets:
            if p.kind == radio.SAMPLES:
                payloads.append(p.payload)
            elif p.kind == radio.STATUS:
                s = radio.parse_status(p.payload)
                if s["sample_packets_in_interval"] == len(payloads):
                    self.assertEqual(radio.end_to_end_crc32(payloads), s["sample_crc32"])
                    checked += 1
                payloads = []
        self.assertGreater(checked, 0)


if __name__ == "__main__":
    unittest.main()
