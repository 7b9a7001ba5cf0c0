#!/usr/bin/env bash
# Bootstrap, then run the default scenario (4 s, 60 deg rest-to-rest rotations at 1 Hz) with the
# firmware in its own process, and print its result table. The run's folder is runs/demo/.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
# Only what the demo runs (the command and its three nodes): the suite's executables are for scripts/test.sh.
BUILD_TARGETS=${BUILD_TARGETS:-hil hil-rig hil-device hil-firmware} "$root/scripts/bootstrap.sh"
build_dir=${BUILD_DIR:-$root/build}
cd "$root"
"$build_dir/bin/hil" run scenarios/rotation_60deg_1hz.yaml --out runs/demo --force "$@"
