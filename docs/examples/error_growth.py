#!/usr/bin/python3
"""The growth of a campaign's mean orientation error over time, per row, beside the paper's eq. 7, as a PNG.

    PYTHONPATH=harness/python docs/examples/error_growth.py runs/campaign-table2 [--out growth.png]

Reads the campaign with hil.load_campaign (harness/python); needs Debian's python3-matplotlib.
"""
import argparse
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only: no display needed
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import hil  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("campaign", help="a campaign folder (hil campaign --out)")
    parser.add_argument("--out", help="the PNG to write (default: CAMPAIGN/error_growth_py.png)")
    args = parser.parse_args()
    campaign = hil.load_campaign(args.campaign)
    out = Path(args.out) if args.out else campaign.dir / "error_growth_py.png"

    fig, ax = plt.subplots(figsize=(8, 4.5), dpi=100)
    for row in campaign.summary["rows"]:
        growth = row.get("growth") or {}
        if not growth.get("t_s"):
            continue
        t = np.asarray(growth["t_s"])
        line, = ax.plot(t, growth["mean_angle_error_deg"], marker="o", label=f"{row['name']}: mean over trials")
        fit = growth.get("fit")
        if fit:
            tt = np.linspace(0, t.max(), 100)
            ax.plot(tt, fit["a_deg"] + fit["b_deg_per_s"] * tt + fit["c_deg_per_s2"] * tt**2, color=line.get_color(),
                    linestyle=":", label=f"{row['name']}: fit a + b·t + c·t²")
    eq7 = next((r["growth"]["paper_eq7"] for r in campaign.summary["rows"] if (r.get("growth") or {}).get("paper_eq7")), None)
    if eq7 and ax.lines:
        tt = np.linspace(0, max(max(r["growth"]["t_s"]) for r in campaign.summary["rows"] if r.get("growth")), 100)
        ax.plot(tt, eq7["a_deg"] + eq7["b_deg_per_s"] * tt + eq7["c_deg_per_s2"] * tt**2, color="black", linestyle="--",
                label="paper eq. 7 (after drift correction)")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("orientation error [deg]")
    ax.set_title(f"campaign {campaign.summary['campaign']}: error growth")
    ax.grid(True, alpha=0.3)
    if ax.lines:
        ax.legend()
    fig.tight_layout()
    fig.savefig(out)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
