#!/bin/sh
# Regenerates every golden in tests/golden/ from its scenario and seed (docs/testing.md, "Golden runs and
# the first divergence"). Review first: `hil diff` the old and new runs and say in the commit why.
#   scripts/bless-goldens.sh [BUILD_DIR]
set -eu
cd "$(dirname "$0")/.."
build="${1:-build}"
scratch="$(mktemp -d "${TMPDIR:-/tmp}/hil-bless.XXXXXX")"
trap 'rm -rf "$scratch"' EXIT
for golden in tests/golden/*.json; do
  scenario="$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["scenario_file"])' "$golden")"
  seed="$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["seed"])' "$golden")"
  "$build/bin/hil" run "$scenario" --seed "$seed" --golden tests/golden --bless --quiet --out "$scratch/$(basename "$golden" .json)"
  echo "blessed $golden ($scenario, seed $seed)"
done
