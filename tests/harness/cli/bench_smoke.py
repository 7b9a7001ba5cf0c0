"""hil-bench runs every row of its default invocation and its fault-campaign comparison, briefly.

Figures are not checked (benchmarks print figures; no test fails on them): only that each row is
measured, printed and written to --json, so that a change that breaks the benchmark is seen.
"""
import json
import os
import subprocess
import sys
import tempfile

bench = sys.argv[1]
source = sys.argv[2]
os.chdir(source)

with tempfile.TemporaryDirectory() as scratch:
    figures_file = os.path.join(scratch, "figures.json")
    run = subprocess.run([bench, "--repeats", "1", "--duration", "1", "--transports", "inproc", "ipc",
                          "--campaign-shard", "0/600", "--json", figures_file],
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stdout + run.stderr
    for row in ["floor (models, no frames)", "inproc (one process)", "ipc (each node a process)",
                "whole hil run, ipc", "whole hil run, inproc", "whole hil run, ipc, servo computed",
                "campaign scenarios/campaigns/table2_simulation_4s.yaml, shard 0/600", "servo axis alone, exact"]:
        assert row in run.stdout, f"row '{row}' missing:\n{run.stdout}"
    figures = json.load(open(figures_file))
    for key in ["floor", "sustained", "whole_process", "whole_process_rig_scenario_ipc", "campaign", "rig"]:
        assert key in figures, f"{key} missing from --json: {sorted(figures)}"
    assert figures["campaign"]["trials"] == 10, figures["campaign"]
    assert figures["sustained"]["inproc"]["cpu_s"] > 0, figures["sustained"]

    faults = subprocess.run([bench, "--fault-campaign", "scenarios/campaigns/faults_all_kinds.yaml",
                             "--fault-shard", "0/500"], capture_output=True, text=True, timeout=600)
    assert faults.returncode == 0, faults.stdout + faults.stderr
    assert "outcomes identical trial for trial" in faults.stdout, faults.stdout
    assert "shared, nodes executed" in faults.stdout, faults.stdout
print("hil-bench: every row measured")
