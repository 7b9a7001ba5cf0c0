"""The Python node SDK: a Python rig replaying the C++ rig's frame capture gives the same run bit for bit,
and a motion computed in Python drives the C++ device and firmware."""
import os
import subprocess
import tempfile
import unittest
from pathlib import Path

import numpy as np

import hil

HIL = os.environ.get("HIL", "build/bin/hil")
SOURCE = Path(os.environ.get("HIL_SOURCE_DIR", "."))
PROFILES = SOURCE / "virtual-device/profiles"


def hil_run(*args, check=True):
    return subprocess.run([HIL, "run", *map(str, args), "--profiles", str(PROFILES), "--quiet"], capture_output=True,
                          text=True, timeout=300, check=check)


class ReplayOfTheCppRig(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.dir = Path(cls.tmp.name)
        text = (SOURCE / "scenarios/rotation_60deg_1hz.yaml").read_text()
        cls.scenario = cls.dir / "capture.yaml"
        cls.scenario.write_text(text.replace("name: rotation_60deg_1hz", "name: capture") + "output:\n  rig_frames: on\n")
        hil_run(cls.scenario, "--out", cls.dir / "cpp")
        cls.capture = cls.dir / "cpp" / "rig_frames.bin"

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def replay(self, out, *extra, check=True):
        rig = f"rig={SOURCE / 'docs/examples/replay_rig.py'} {self.capture}"
        return hil_run(self.scenario, "--node", rig, "--out", out, *extra, check=check)

    def test_the_capture_holds_every_frame_the_rig_sent(self):
        from hil.node import CAPTURE_TO_DEVICE, CAPTURE_TO_HARNESS, read_frame_capture
        records = read_frame_capture(self.capture)
        summary = hil.load_run(self.dir / "cpp").summary
        to_harness = [f for d, f in records if d == CAPTURE_TO_HARNESS]
        self.assertEqual(len(to_harness), summary["links"]["rig"]["frames_sent"] - 3)  # less Hello, Ready, Stopped
        self.assertEqual(len(to_harness), len([1 for d, _ in records if d == CAPTURE_TO_DEVICE]))
        samples = sum(f.rig_state.sample_count for d, f in records if d == CAPTURE_TO_DEVICE)
        self.assertEqual(samples, 4 * 10000 + 1)  # the 10 kHz analog grid over 4 s, both ends

    def test_a_python_rig_replaying_it_gives_the_same_run_bit_for_bit(self):
        for transport in ("ipc", "tcp"):
            out = self.dir / f"python-{transport}"
            self.replay(out, "--transport", transport)
            for name in ("radio.bin", "truth.csv", "samples.csv", "pose.csv"):
                self.assertEqual((out / name).read_bytes(), (self.dir / "cpp" / name).read_bytes(), f"{name} over {transport}")

    def test_a_node_that_exits_cleanly_when_told_to_stop_ends_the_run_ok(self):
        # Its Stopped frame never arrives: the exit with status 0 after Stop is its stop, not a death.
        out = self.dir / "exits-on-stop"
        rig = f"rig={SOURCE / 'tests/harness/python/rig_exits_on_stop.py'} {self.capture}"
        r = hil_run(self.scenario, "--node", rig, "--out", out, "--transport", "ipc", check=False)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(hil.load_run(out).status, "ok")
        self.assertEqual((out / "radio.bin").read_bytes(), (self.dir / "cpp" / "radio.bin").read_bytes())

    def test_a_replay_that_does_not_match_the_run_is_named(self):
        r = self.replay(self.dir / "mismatch", "--quantum-ms", "100", check=False)
        self.assertEqual(r.returncode, 3, r.stderr)
        self.assertIn("node 'rig'", r.stderr)
        self.assertIn("past this step's end", r.stderr)


class AMotionComputedInPython(unittest.TestCase):
    def test_it_drives_the_device_and_firmware(self):
        with tempfile.TemporaryDirectory() as tmp:
            out = Path(tmp) / "run"
            hil_run(SOURCE / "scenarios/rotation_60deg_1hz.yaml", "--node", f"rig={SOURCE / 'docs/examples/python_rig.py'}",
                    "--out", out)
            run = hil.load_run(out)
            self.assertEqual(run.status, "ok")
            truth = run.tables["truth"]
            self.assertAlmostEqual(float(np.max(truth["yaw_deg"])), 45.0, places=6)
            self.assertAlmostEqual(float(truth["roll_deg"][0]), 10.0, places=9)
            # Peak yaw rate A/2·2πf = 70.7 deg/s about the world's z, cos 10° of it on the device's z axis.
            expected = 45 / 2 * 2 * np.pi * 0.5 * np.cos(np.radians(10))
            self.assertLess(abs(float(np.nanmax(run.tables["samples"]["gyro_z_deg_s"])) - expected), 1.0)
            self.assertEqual(run.summary["radio"]["packets_sent"], run.summary["radio"]["packets_received"])

    def test_a_node_command_that_is_not_an_executable_is_bad_input(self):
        r = hil_run(SOURCE / "scenarios/rotation_60deg_1hz.yaml", "--node", "rig=/nonexistent/rig", "--out",
                    "/tmp/never-written", check=False)
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("--node rig: /nonexistent/rig is not an executable", r.stderr)
        self.assertFalse(Path("/tmp/never-written").exists())


if __name__ == "__main__":
    unittest.main()
