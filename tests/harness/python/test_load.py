"""load_run and load_campaign on folders the harness wrote, and the campaign example script."""
import os
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

import numpy as np

import hil

HIL = os.environ.get("HIL", "build/bin/hil")
SOURCE = Path(os.environ.get("HIL_SOURCE_DIR", "."))


class LoadRun(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.dir = Path(cls.tmp.name) / "run"
        subprocess.run([HIL, "run", str(SOURCE / "scenarios/bench_rotation_60deg_1hz.yaml"), "--out", str(cls.dir),
                        "--quiet"], check=True, timeout=300)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_summary_and_every_table_with_units(self):
        r = hil.load_run(self.dir)
        self.assertEqual(r.status, "ok")
        self.assertEqual(set(r.tables), {"truth", "samples", "pose", "vicon"})
        truth = r.tables["truth"]
        self.assertEqual(truth.units["omega_z_rad_s"], "rad/s")
        self.assertEqual(truth.units["f_x_m_s2"], "m/s²")
        self.assertEqual(truth.units["temperature_c"], "°C")
        self.assertEqual(truth.units["qw"], "")
        # 1 kHz truth over the scenario's duration, both ends included.
        self.assertEqual(len(truth), round(r.summary["device_time_s"] * 1000) + 1)
        self.assertTrue(np.all(np.diff(truth["t_s"]) > 0))
        self.assertLess(np.max(np.abs(truth["omega_z_rad_s"])), 4.0)

    def test_pose_errors_match_the_summary(self):
        r = hil.load_run(self.dir)
        pose = r.tables["pose"]
        self.assertAlmostEqual(float(np.nanmax(pose["angle_error_deg"])), r.summary["pose"]["angle_error"]["max_deg"], places=9)

    def test_a_folder_without_summary_is_named(self):
        with self.assertRaises(FileNotFoundError) as e:
            hil.load_run(self.tmp.name)
        self.assertIn(self.tmp.name, str(e.exception))


class LoadCampaign(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.dir = Path(cls.tmp.name) / "campaign"
        subprocess.run([HIL, "campaign", str(SOURCE / "tests/harness/campaign/data/campaign_small.yaml"), "-j", "2",
                        "--out", str(cls.dir)], check=True, timeout=300, capture_output=True)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_trials_and_rows(self):
        c = hil.load_campaign(self.dir)
        self.assertEqual(c.rows(), ["rotation", "translation"])
        self.assertEqual(len(c.trials), c.summary["trials_expected"])
        # Seeds are 64-bit: they must come back exactly, as the trials ran them.
        self.assertEqual(c.trials["seed"].dtype.kind, "u" if c.trials["seed"].max() >= 1 << 63 else "i")
        rotation = c.trials["row"] == "rotation"
        self.assertAlmostEqual(float(np.mean(c.trials["angle_error_deg"][rotation])),
                               c.summary["rows"][0]["ours"]["me_angle_deg"], places=12)

    def test_the_example_plots_the_error_growth(self):
        png = Path(self.tmp.name) / "growth.png"
        env = dict(os.environ)
        subprocess.run([sys.executable, str(SOURCE / "docs/examples/error_growth.py"), str(self.dir), "--out", str(png)],
                       check=True, timeout=120, env=env, capture_output=True)
        self.assertGreater(png.stat().st_size, 10_000)
        self.assertEqual(png.read_bytes()[:8], b"\x89PNG\r\n\x1a\n")


if __name__ == "__main__":
    unittest.main()
