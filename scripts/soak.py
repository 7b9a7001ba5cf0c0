#!/usr/bin/env python3
"""Soak: one long `hil run` with the resident memory and open file descriptors of `hil` and of each node
sampled from /proc, then every counter of the run's summary.json checked for consistency.

    scripts/soak.py [SCENARIO] [--duration S] [--transport ipc|tcp|inproc] [--out DIR] [--check]

Writes DIR/soak.csv (one row per process per sample) and DIR/soak.json (per process: first, last and peak
RSS, the RSS slope per device minute over the second half, the file-descriptor range; the counter checks),
and prints a table. With --check it exits 1 when a node's descriptors change after start-up, a node's RSS
grows by more than --max-node-growth-mb over the second half, or a counter does not add up (docs/reliability.md).
Standard library only.
"""
import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def children_of(pid):
    """Direct children of `pid`, from /proc/*/stat (field 4 is the parent)."""
    out = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
            if int(fields[1]) == pid:
                out.append(int(entry))
        except (OSError, IndexError, ValueError):
            continue  # the process ended while we looked
    return out


def sample(pid):
    """(name, rss_kb, fds) of a live process, or None when it is gone."""
    try:
        with open(f"/proc/{pid}/status") as f:
            status = dict(line.split(":", 1) for line in f if ":" in line)
        fds = len(os.listdir(f"/proc/{pid}/fd"))
        rss_kb = int(status.get("VmRSS", "0 kB").split()[0])
        return status["Name"].strip(), rss_kb, fds
    except (OSError, KeyError, ValueError):
        return None


def slope_per_minute(points):
    """Least-squares slope of (device-ish time s, rss MB) in MB per minute; 0 for fewer than 2 points."""
    if len(points) < 2:
        return 0.0
    n = len(points)
    mt = sum(t for t, _ in points) / n
    mr = sum(r for _, r in points) / n
    den = sum((t - mt) ** 2 for t, _ in points)
    return 60.0 * sum((t - mt) * (r - mr) for t, r in points) / den if den > 0 else 0.0


def counter_checks(summary):
    """Every counter that must add up, as (name, holds, detail)."""
    checks = []
    radio = summary.get("radio", {})
    checks.append(("radio: sent = received + lost", bool(radio.get("accounted")),
                   f"sent {radio.get('packets_sent')}, received {radio.get('packets_received')}, "
                   f"lost {radio.get('packets_lost')}"))
    checks.append(("radio: bytes sent = bytes received", radio.get("bytes_sent") == radio.get("bytes_received"),
                   f"{radio.get('bytes_sent')} / {radio.get('bytes_received')}"))
    for node, link in summary.get("links", {}).items():
        checks.append((f"link {node}: frames sent = frames received", link.get("frames_sent") == link.get("frames_received"),
                       f"{link.get('frames_sent')} / {link.get('frames_received')}"))
    commands = summary.get("commands", {})
    if commands:
        checks.append(("commands: sent = acknowledged + unanswered", bool(commands.get("accounted")), ""))
    checks.append(("run status ok", summary.get("status") == "ok", str(summary.get("status"))))
    return checks


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("scenario", nargs="?", default=str(ROOT / "scenarios/bench_combined_60deg_0p5m_1hz.yaml"))
    parser.add_argument("--duration", type=float, default=1800.0, help="virtual seconds (default 1800)")
    parser.add_argument("--transport", default="ipc", choices=["ipc", "tcp", "inproc"])
    parser.add_argument("--out", default="runs/soak", help="folder of the soak's own files (default runs/soak)")
    parser.add_argument("--hil", default=str(ROOT / "build/bin/hil"))
    parser.add_argument("--interval", type=float, default=1.0, help="wall seconds between samples")
    parser.add_argument("--timeout", type=float, default=7200.0, help="wall seconds before the run is killed")
    parser.add_argument("--check", action="store_true", help="exit 1 when a promise does not hold")
    parser.add_argument("--max-node-growth-mb", type=float, default=16.0)
    args = parser.parse_args()

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    run_dir = out / "run"
    cmd = [args.hil, "run", args.scenario, "--duration", str(args.duration), "--transport", args.transport,
           "--out", str(run_dir), "--force", "--quiet"]
    start = time.monotonic()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    rows = []  # (t_wall_s, role, pid, rss_kb, fds)
    roles = {proc.pid: "hil"}
    next_report = start + 10
    while proc.poll() is None:
        now = time.monotonic() - start
        if now > args.timeout:
            proc.kill()
            print(f"soak: the run did not end within {args.timeout} s and was killed", file=sys.stderr)
            return 2
        for child in children_of(proc.pid):
            if child not in roles:
                s = sample(child)
                roles[child] = s[0] if s else f"pid{child}"
        for pid, role in roles.items():
            s = sample(pid)
            if s:
                rows.append((now, role, pid, s[1], s[2]))
        if time.monotonic() > next_report:
            print(f"soak: {now:.0f} s wall, {len(roles)} processes sampled", file=sys.stderr, flush=True)
            next_report += 10
        time.sleep(args.interval)
    stderr = proc.stderr.read().decode(errors="replace")
    wall_s = time.monotonic() - start
    if proc.returncode != 0:
        print(f"soak: hil exited {proc.returncode}: {stderr.strip()}", file=sys.stderr)
        return 2

    with open(out / "soak.csv", "w") as f:
        f.write("t_wall_s,process,pid,rss_kb,fds\n")
        for r in rows:
            f.write(f"{r[0]:.3f},{r[1]},{r[2]},{r[3]},{r[4]}\n")

    summary = json.loads((run_dir / "summary.json").read_text())
    per_process = {}
    failures = []
    for pid, role in roles.items():
        pts = [r for r in rows if r[2] == pid]
        if not pts:
            continue
        t_end = pts[-1][0]
        second_half = [(r[0] * args.duration / max(t_end, 1e-9), r[3] / 1024.0) for r in pts if r[0] >= t_end / 2]
        after_start = [r[4] for r in pts if r[0] >= min(2.0, t_end / 4)]
        growth_mb = (second_half[-1][1] - second_half[0][1]) if second_half else 0.0
        entry = {
            "samples": len(pts),
            "rss_first_mb": pts[0][3] / 1024.0,
            "rss_last_mb": pts[-1][3] / 1024.0,
            "rss_peak_mb": max(r[3] for r in pts) / 1024.0,
            "rss_growth_second_half_mb": growth_mb,
            "rss_slope_mb_per_device_minute": slope_per_minute(second_half),
            "fds_min": min(after_start) if after_start else pts[0][4],
            "fds_max": max(after_start) if after_start else pts[0][4],
        }
        per_process[f"{role} ({pid})"] = entry
        # The steady-state rules hold for the nodes (hil-rig, hil-device, hil-firmware), which live through
        # the run; a tool started for the outputs (rsvg-convert for the PNGs) opens and closes its files as
        # it starts and ends, and is only reported.
        if role.startswith("hil-"):
            if entry["fds_max"] != entry["fds_min"]:
                failures.append(f"{role}: open descriptors moved between {entry['fds_min']} and {entry['fds_max']}")
            if growth_mb > args.max_node_growth_mb:
                failures.append(f"{role}: RSS grew {growth_mb:.1f} MB over the second half")
    if not any(role.startswith("hil-") for role in roles.values()):
        failures.append("no node process (hil-*) was sampled: nothing held to the steady-state rules")
    checks = counter_checks(summary)
    failures += [f"{name}: {detail}" for name, holds, detail in checks if not holds]
    report = {"scenario": args.scenario, "duration_s": args.duration, "transport": args.transport, "wall_s": wall_s,
              "processes": per_process, "counters": [{"check": n, "holds": h, "detail": d} for n, h, d in checks],
              "failures": failures}
    (out / "soak.json").write_text(json.dumps(report, indent=2) + "\n")

    print(f"soak: {args.duration:g} device s of {Path(args.scenario).name} over {args.transport} in {wall_s:.1f} s wall")
    print(f"{'process':<22}{'RSS first':>11}{'last':>9}{'peak':>9}{'MB/dev-min':>12}{'fds':>9}")
    for name, e in per_process.items():
        print(f"{name:<22}{e['rss_first_mb']:>11.1f}{e['rss_last_mb']:>9.1f}{e['rss_peak_mb']:>9.1f}"
              f"{e['rss_slope_mb_per_device_minute']:>12.2f}{e['fds_min']:>5}-{e['fds_max']:<3}")
    for name, holds, detail in checks:
        print(f"{'ok  ' if holds else 'FAIL'} {name} {detail}")
    for f in failures:
        print(f"soak: FAIL {f}", file=sys.stderr)
    return 1 if (failures and args.check) else 0


if __name__ == "__main__":
    sys.exit(main())
