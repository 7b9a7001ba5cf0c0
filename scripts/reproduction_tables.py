#!/usr/bin/env python3
"""Writes the tables of docs/reproduction.md from the campaigns' summary.json files.

    scripts/reproduction_tables.py [--runs DIR] [--doc docs/reproduction.md] [--check]

Each campaign of scenarios/campaigns/ is read from DIR/campaign-<name>/summary.json (the folder
`hil campaign SPEC` writes by default; DIR defaults to runs). The text between the markers
"<!-- generated tables: begin -->" and "<!-- generated tables: end -->" is replaced, the rest of the page
is kept. Inside it each campaign's block starts with "<!-- campaign NAME -->": a campaign without a report
in DIR keeps the block the page has (named on stderr as not regenerated), so that one campaign can be
re-run and its tables renewed without re-running the others. Every cell is ours, and beside it ours/paper; a ratio outside [0.5, 2] is marked with "!" so that
each one needs its reason in the page's prose. --check exits 1, writing nothing, when the page differs
from what the reports give (the page drifted from the code), 2 on a missing or malformed report; the line
of each campaign's wall time is not compared (it differs from run to run of the same code).
"""
import argparse
import json
import math
import os
import sys

BEGIN = "<!-- generated tables: begin -->"
END = "<!-- generated tables: end -->"
STATISTICS = [("me_angle_deg", "ME angle"), ("max_angle_deg", "Max angle"), ("sd_angle_deg", "SD angle"),
              ("me_displacement_m", "ME disp"), ("max_displacement_m", "Max disp"), ("sd_displacement_m", "SD disp")]
# The campaigns, in the paper's order; a campaign without a report is listed as not run.
CAMPAIGNS = ["table1_simulation_1s", "table2_simulation_4s", "table3_bench", "table3_bench_calibrated",
             "table4_locomotion", "table4_locomotion_calibrated", "eq7_static_growth", "displacement_candidates"]
DISPLACEMENT = [key for key, _ in STATISTICS if key.endswith("_displacement_m")]


def number(x):
    """Three significant digits, as the paper's tables are read."""
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "–"
    return f"{x:.3g}"


def cell(ours, paper):
    if paper is None or ours is None or paper == 0:
        return number(ours)
    ratio = ours / paper
    mark = "" if 0.5 <= ratio <= 2 else " !"
    return f"{number(ours)} ({number(ratio)}{mark})"


def table(summary):
    lines = [f"**{summary['title']}** (`{summary['campaign']}`, seed {summary['seed']}, "
             f"{summary['trials_per_row']} trials per row in the spec; cells: ours (ours/paper), ! outside [0.5, 2])", "",
             "| row | trials | " + " | ".join(name for _, name in STATISTICS) + " |",
             "|---|---|" + "---|" * len(STATISTICS)]
    for row in summary["rows"]:
        ours, paper = row["ours"], row.get("paper") or {}
        cells = [cell(ours.get(key), paper.get(key)) for key, _ in STATISTICS]
        lines.append(f"| {row['name']} | {row.get('trials_ok', '–')} | " + " | ".join(cells) + " |")
        if paper:
            lines.append("| paper | | " + " | ".join(number(paper.get(key)) for key, _ in STATISTICS) + " |")
    fits = [(row["name"], row["growth"]["fit"]) for row in summary["rows"] if row.get("growth", {}).get("fit")]
    if summary["campaign"].startswith("eq7"):
        lines += ["", "| row | fit a + b·t + c·t² (deg) | eq. 7 |", "|---|---|---|"]
        for name, f in fits:
            lines.append(f"| {name} | {number(f['a_deg'])} + {number(f['b_deg_per_s'])}·t + {number(f['c_deg_per_s2'])}·t² "
                         "| 0.02 + 0.03·t + 0.0001·t² |")
    candidates = [row for row in summary["rows"] if row.get("displacement_candidates")]
    if candidates:
        lines += ["", "Displacement by definition (metres; cells: ours (ours/paper)):", "",
                  "| row | definition | ME disp | Max disp | SD disp |", "|---|---|---|---|---|"]
        for row in candidates:
            paper = row.get("paper") or {}
            lines.append(f"| {row['name']} | as_defined | "
                         + " | ".join(cell(row["ours"].get(key), paper.get(key)) for key in DISPLACEMENT) + " |")
            for name, stats in sorted(row["displacement_candidates"].items()):
                lines.append(f"| | {name} | " + " | ".join(cell(stats.get(key), paper.get(key)) for key in DISPLACEMENT) + " |")
    timing = summary.get("timing", {})
    if timing:
        lines += ["", f"{timing.get('trials_run', 0)} trials in {number(timing.get('wall_s'))} s "
                  f"with {timing.get('jobs')} workers."]
    return "\n".join(lines)


def without_timing(text):
    """The text without the lines table() writes for a campaign's wall time."""
    return "\n".join(line for line in text.split("\n")
                     if not (line.endswith(" workers.") and " trials in " in line and line.split(" ", 1)[0].isdigit()))


def marker(name):
    return f"<!-- campaign {name} -->"


def existing_blocks(body):
    """The page's generated blocks by campaign name (the text after each marker, up to the next)."""
    blocks, name = {}, None
    for line in body.splitlines(keepends=True):
        if line.startswith("<!-- campaign ") and line.rstrip().endswith("-->"):
            name = line.strip()[len("<!-- campaign "):-len(" -->")]
            blocks[name] = ""
        elif name is not None:
            blocks[name] += line
    return {k: v.strip("\n") for k, v in blocks.items()}


def generated(runs, old_body):
    """The new generated text, and the campaigns kept from the page for want of a report."""
    old = existing_blocks(old_body)
    parts, kept = [], []
    for name in CAMPAIGNS:
        path = os.path.join(runs, "campaign-" + name, "summary.json")
        if not os.path.exists(path):
            kept.append(name)
            text = old.get(name) or (f"**`{name}`**: no report yet "
                                     f"(`build/bin/hil campaign scenarios/campaigns/{name}.yaml -j2`).")
        else:
            try:
                with open(path, encoding="utf-8") as f:
                    text = table(json.load(f))
            except (OSError, ValueError, KeyError, TypeError) as e:
                raise SystemExit(f"{path}: not a campaign summary ({e})") from None
        parts.append(marker(name) + "\n" + text)
    return "\n\n".join(parts), kept


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", default="runs")
    parser.add_argument("--doc", default="docs/reproduction.md")
    parser.add_argument("--check", action="store_true")
    args = parser.parse_args()
    try:
        with open(args.doc, encoding="utf-8") as f:
            page = f.read()
    except OSError as e:
        print(f"{args.doc}: cannot read ({e.strerror})", file=sys.stderr)
        return 2
    if page.count(BEGIN) != 1 or page.count(END) != 1 or page.index(BEGIN) > page.index(END):
        print(f"{args.doc}: needs one '{BEGIN}' line before one '{END}' line", file=sys.stderr)
        return 2
    head, rest = page.split(BEGIN, 1)
    old_body, tail = rest.split(END, 1)
    try:
        body, kept = generated(args.runs, old_body)
    except SystemExit as e:
        print(e, file=sys.stderr)
        return 2
    for name in kept:
        print(f"{name}: no report in {args.runs}; its block of {args.doc} is kept as it is", file=sys.stderr)
    new_page = head + BEGIN + "\n" + body + "\n" + END + tail
    if args.check:
        if without_timing(new_page) != without_timing(page):
            print(f"{args.doc}: differs from the reports in {args.runs}", file=sys.stderr)
            return 1
        return 0
    staged = args.doc + ".partial"
    with open(staged, "w", encoding="utf-8") as f:
        f.write(new_page)
        f.flush()
        os.fsync(f.fileno())
    os.replace(staged, args.doc)
    return 0


if __name__ == "__main__":
    sys.exit(main())
