"""Python access to the harness's outputs: load_run, load_campaign, and the radio format decoder.

Debian's python3 with python3-numpy; docs/python.md."""
from .campaign import Campaign, load_campaign
from .radio import decode as decode_radio
from .run import Run, Table, load_csv, load_run

__all__ = ["Campaign", "Run", "Table", "decode_radio", "load_campaign", "load_csv", "load_run"]
