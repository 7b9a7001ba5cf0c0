#!/usr/bin/env bash
# Wireshark reads radio.pcapng: tshark lists every block of a run with every impairment on, on the four
# interfaces, with the sizes and comments that the run's summary.json predicts.
#   tshark_capture_test.sh HIL SOURCE_DIR WORK_DIR      (exit 77: tshark is not installed, skipped)
set -euo pipefail
hil=$1 src=$2 work=$3
command -v tshark >/dev/null || { echo "tshark not found (Debian package tshark): skipped"; exit 77; }
rm -rf "$work" && mkdir -p "$work"
cd "$src"
"$hil" run tests/harness/radio/data/impaired_link.yaml --duration 3 --out "$work/run" --quiet
tshark -r "$work/run/radio.pcapng" -T fields -E separator=/t \
  -e frame.interface_id -e frame.interface_name -e frame.len -e frame.time_epoch -e frame.comment \
  >"$work/frames.tsv" 2>"$work/tshark.err"
# tshark's only complaint may be that it runs as root.
if grep -v -e 'Running as user "root"' -e '^$' "$work/tshark.err"; then echo "tshark complained"; exit 1; fi
python3 - "$work/frames.tsv" "$work/run/summary.json" "$work/run/radio.bin" <<'PY'
import collections, json, os, re, sys
frames = [line.rstrip("\n").split("\t") for line in open(sys.argv[1])]
s = json.load(open(sys.argv[2]))
c, radio = s["radio_channel"], s["radio"]
count, size, commented, last = collections.Counter(), collections.Counter(), collections.Counter(), {}
pattern = re.compile(r"^((bits? [0-9, ]+( and [0-9]+ more)? flipped|(byte|bytes) [0-9-]+ lost in fade [0-9]+|"
                     r"lost whole in fade [0-9]+|(byte|bytes) [0-9-]+ still in flight at the end of the run|"
                     r"still in flight at the end of the run|false bytes inside it)(; )?)+$|^false bytes \(noise while idle\)$")
names = {"0": "uplink-sent", "1": "uplink-received", "2": "downlink-sent", "3": "downlink-received"}
for iface, name, length, t, *comment in frames:
    assert names[iface] == name, (iface, name)
    count[name] += 1
    size[name] += int(length)
    assert float(t) >= last.get(name, 0.0), ("time order", name, t)
    last[name] = float(t)
    if comment and comment[0]:
        commented[name] += 1
        assert pattern.match(comment[0]), comment[0]
acc = c["accounting"]["channel_truth"]
checks = [
    (count["uplink-sent"], c["uplink"]["truth"]["packets_sent"]),
    (size["uplink-sent"], os.path.getsize(sys.argv[3])),
    (size["uplink-received"], radio["bytes_received"]),
    (size["downlink-sent"], s["commands"]["downlink_bytes"]),
    (size["downlink-received"], c["downlink"]["truth"]["received_stream_bytes"]),
    (commented["uplink-sent"], acc["received_corrupt"] + acc["lost_whole"]),
]
for got, want in checks:
    assert got == want, checks
assert commented["uplink-received"] > 0 and commented["downlink-received"] > 0
print("tshark read", len(frames), "blocks:", dict(count))
PY
