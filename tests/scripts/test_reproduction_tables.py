#!/usr/bin/env python3
"""scripts/reproduction_tables.py: a campaign's block is regenerated from its report, one without a report
is kept as the page has it, --check tells a page that drifted, and a malformed report is refused."""
import json
import os
import subprocess
import sys
import tempfile
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPT = os.path.join(ROOT, "scripts", "reproduction_tables.py")

PAGE = """# Page

<!-- generated tables: begin -->
<!-- campaign table1_simulation_1s -->
**Old table one** (`table1_simulation_1s`, by hand)

<!-- campaign table2_simulation_4s -->
**Kept table two** (`table2_simulation_4s`, from an earlier report)
<!-- generated tables: end -->

Prose after.
"""

SUMMARY = {"campaign": "table1_simulation_1s", "title": "Table I", "seed": 7, "trials_per_row": 2,
           "rows": [{"name": "rotation", "trials_ok": 2,
                     "ours": {"me_angle_deg": 0.3, "max_angle_deg": 0.5, "sd_angle_deg": 0.1,
                              "me_displacement_m": 0.003, "max_displacement_m": 0.004, "sd_displacement_m": 0.001},
                     "paper": {"me_angle_deg": 0.4, "max_angle_deg": 0.5, "sd_angle_deg": 0.08,
                               "me_displacement_m": 0.002, "max_displacement_m": 0.003, "sd_displacement_m": 0.0005},
                     "displacement_candidates": {
                         "true_tilt": {"me_displacement_m": 0.002, "max_displacement_m": 0.0031,
                                       "sd_displacement_m": 0.0004}}}],
           "timing": {"trials_run": 2, "wall_s": 1.5, "jobs": 2}}


class ReproductionTables(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        self.doc = os.path.join(self.dir.name, "page.md")
        self.runs = os.path.join(self.dir.name, "runs")
        with open(self.doc, "w", encoding="utf-8") as f:
            f.write(PAGE)
        os.makedirs(os.path.join(self.runs, "campaign-table1_simulation_1s"))
        self.write_summary(SUMMARY)

    def tearDown(self):
        self.dir.cleanup()

    def write_summary(self, content):
        with open(os.path.join(self.runs, "campaign-table1_simulation_1s", "summary.json"), "w", encoding="utf-8") as f:
            f.write(content if isinstance(content, str) else json.dumps(content))

    def run_script(self, *extra):
        return subprocess.run([sys.executable, SCRIPT, "--runs", self.runs, "--doc", self.doc, *extra],
                              capture_output=True, text=True, timeout=60)

    def page(self):
        with open(self.doc, encoding="utf-8") as f:
            return f.read()

    def test_regenerates_the_reported_campaign_and_keeps_the_others(self):
        self.assertEqual(self.run_script("--check").returncode, 1)
        result = self.run_script()
        self.assertEqual(result.returncode, 0, result.stderr)
        page = self.page()
        self.assertNotIn("Old table one", page)
        self.assertIn("| rotation | 2 | 0.3 (0.75) | 0.5 (1) | 0.1 (1.25) | 0.003 (1.5) | 0.004 (1.33) | 0.001 (2) |", page)
        self.assertIn("| | true_tilt | 0.002 (1) | 0.0031 (1.03) | 0.0004 (0.8) |", page)
        self.assertIn("**Kept table two** (`table2_simulation_4s`, from an earlier report)", page)
        self.assertIn("table2_simulation_4s: no report", result.stderr)
        self.assertTrue(page.endswith("Prose after.\n"))
        self.assertEqual(self.run_script("--check").returncode, 0)

    def test_check_passes_a_page_whose_only_difference_is_a_wall_time(self):
        self.assertEqual(self.run_script().returncode, 0)
        self.write_summary(dict(SUMMARY, timing={"trials_run": 2, "wall_s": 9.25, "jobs": 2}))
        self.assertEqual(self.run_script("--check").returncode, 0)

    def test_check_finds_a_page_edited_by_hand(self):
        self.assertEqual(self.run_script().returncode, 0)
        edited = self.page().replace("0.003 (1.5)", "0.002 (1)")
        with open(self.doc, "w", encoding="utf-8") as f:
            f.write(edited)
        self.assertEqual(self.run_script("--check").returncode, 1)

    def test_a_malformed_report_is_refused_and_the_page_left_alone(self):
        self.write_summary("{not json")
        result = self.run_script()
        self.assertEqual(result.returncode, 2)
        self.assertIn("not a campaign summary", result.stderr)
        self.assertEqual(self.page(), PAGE)


if __name__ == "__main__":
    unittest.main()
