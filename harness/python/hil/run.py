"""A run's folder as Python objects: the summary as a dict, every CSV time series as NumPy arrays with their
units, and the radio capture decoded from radio.bin (docs/scenarios.md lists the files)."""
from dataclasses import dataclass, field
import json
from pathlib import Path

import numpy as np

from . import radio

# Column-name suffixes and the units they stand for (units are in every physical name).
_UNIT_SUFFIXES = [("_rad_s2", "rad/s²"), ("_rad_s", "rad/s"), ("_deg_s", "deg/s"), ("_m_s2", "m/s²"), ("_deg", "deg"),
                  ("_rad", "rad"), ("_m", "m"), ("_s", "s"), ("_c", "°C"), ("_code", "ADC code"), ("_v", "V")]


def unit_of(column: str) -> str:
    """The unit a column's name carries ("" for a dimensionless one such as a quaternion component)."""
    for suffix, unit in _UNIT_SUFFIXES:
        if column.endswith(suffix):
            return unit
    return ""


@dataclass
class Table:
    """One CSV file: a NumPy array per column (float; an empty field is NaN) and each column's unit."""
    file: Path
    columns: dict = field(default_factory=dict)
    units: dict = field(default_factory=dict)

    def __getitem__(self, name):
        return self.columns[name]

    def __len__(self):
        return len(next(iter(self.columns.values()))) if self.columns else 0


def load_csv(file) -> Table:
    """A CSV file of the harness (header row, numbers in shortest round-trip form, text columns kept as str)."""
    file = Path(file)
    with open(file) as f:
        header = f.readline().strip().split(",")
        rows = [line.rstrip("\n").split(",") for line in f if line.strip()]
    table = Table(file)
    for k, name in enumerate(header):
        values = [r[k] if k < len(r) else "" for r in rows]
        table.columns[name] = _column(values)
        table.units[name] = unit_of(name)
    return table


def _column(values):
    """Integers exactly (seeds need all 64 bits), else floats (an empty field is NaN), else text."""
    if values and all(v.lstrip("-").isdigit() for v in values):
        ints = [int(v) for v in values]
        if all(0 <= i < 1 << 64 for i in ints):
            return np.array(ints, dtype=np.uint64 if max(ints) >= 1 << 63 else np.int64)
        if all(-(1 << 63) <= i < 1 << 63 for i in ints):
            return np.array(ints, dtype=np.int64)
    try:
        return np.array([float(v) if v != "" else np.nan for v in values])
    except ValueError:
        return np.array(values, dtype=object)


@dataclass
class Run:
    """A run's folder: summary.json, the tables (truth, samples, pose, vicon when present) and the radio."""
    dir: Path
    summary: dict
    tables: dict
    radio_capture: radio.Decoded

    @property
    def status(self):
        return self.summary.get("status")

    def radio_samples(self):
        """Every decoded scan from radio.bin: (device time s, sequence, codes (n, 7))."""
        return radio.sample_table(self.radio_capture)


def load_run(directory) -> Run:
    """Reads a run's folder; raises FileNotFoundError naming the folder when it has no summary.json."""
    directory = Path(directory)
    summary_file = directory / "summary.json"
    if not summary_file.is_file():
        raise FileNotFoundError(f"{directory}: no summary.json (not a run folder, or the run is still going)")
    summary = json.loads(summary_file.read_text())
    tables = {f.stem: load_csv(f) for f in sorted(directory.glob("*.csv"))}
    capture = radio.decode((directory / "radio.bin").read_bytes()) if (directory / "radio.bin").is_file() else radio.Decoded()
    return Run(directory, summary, tables, capture)
