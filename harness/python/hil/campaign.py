"""A campaign's folder as Python objects (docs/campaigns.md): its summary, the per-trial table and the spec."""
from dataclasses import dataclass
import json
from pathlib import Path

from .run import Table, load_csv


@dataclass
class Campaign:
    dir: Path
    summary: dict
    trials: Table      # trials.csv: one row per trial and row of the spec
    spec: dict         # campaign.json: the spec and its fingerprint

    def rows(self):
        """The spec's row names, in the order of summary.json."""
        return [r["name"] for r in self.summary.get("rows", [])]


def load_campaign(directory) -> Campaign:
    """Reads a campaign folder; raises FileNotFoundError naming the folder when it has no summary.json."""
    directory = Path(directory)
    summary_file = directory / "summary.json"
    if not summary_file.is_file():
        raise FileNotFoundError(f"{directory}: no summary.json (not a campaign folder, or it has not reported yet)")
    spec_file = directory / "campaign.json"
    spec = json.loads(spec_file.read_text()) if spec_file.is_file() else {}
    return Campaign(directory, json.loads(summary_file.read_text()), load_csv(directory / "trials.csv"), spec)
