#!/usr/bin/env bash
# The fuzz targets of tests/fuzz under libFuzzer with ASan and UBSan (docs/testing.md, "Fuzzing"):
# installs clang if missing, configures build-fuzz with clang and -DHIL_FUZZ=ON, builds the fuzz
# executables, runs every fuzz.<name> test for HIL_FUZZ_SECONDS each (default 30), and prints per
# target the executions and coverage of libFuzzer's final status line. Fails on any crash, sanitizer
# report, leak, timeout or out-of-memory; the offending inputs are in build-fuzz/fuzz/<name>/artifacts/.
#   HIL_FUZZ_SECONDS=600 scripts/fuzz.sh      # longer
#   scripts/fuzz.sh -R fuzz.radio_decoder     # extra arguments go to ctest
#   FUZZ_BUILD_ALL=1 scripts/fuzz.sh          # build the whole tree with clang, not only the targets
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build_dir=${FUZZ_BUILD_DIR:-$root/build-fuzz}
seconds=${HIL_FUZZ_SECONDS:-30}

targets=hil_fuzz_targets
if [[ ${FUZZ_BUILD_ALL:-0} == 1 ]]; then targets=""; fi
CC=clang CXX=clang++ BUILD_DIR=$build_dir BUILD_TARGETS=$targets \
  CMAKE_ARGS="-DHIL_FUZZ=ON -DHIL_FUZZ_SECONDS=$seconds" "$root/scripts/bootstrap.sh" --with-fuzz

status=0
rm -f "$build_dir"/fuzz/*/fuzz.log
ctest --test-dir "$build_dir" -L '^fuzz$' --output-on-failure -j "$(nproc)" "$@" || status=$?

echo
echo "fuzz: ${seconds} s per target"
printf '%-16s %12s %8s %8s  %s\n' target executions cov ft result
for log in "$build_dir"/fuzz/*/fuzz.log; do
  [[ -f $log ]] || continue
  name=$(basename "$(dirname "$log")")
  done_line=$(grep -E '^#[0-9]+[[:space:]]+DONE' "$log" | tail -n1 || true)
  execs=$(sed -nE 's/^#([0-9]+).*/\1/p' <<<"$done_line")
  cov=$(sed -nE 's/.* cov: ([0-9]+).*/\1/p' <<<"$done_line")
  ft=$(sed -nE 's/.* ft: ([0-9]+).*/\1/p' <<<"$done_line")
  found=$(find "$(dirname "$log")/artifacts" -type f 2>/dev/null | wc -l)
  if ((found > 0)) || [[ -z $done_line ]]; then
    result="FAILED ($found inputs in $(dirname "$log")/artifacts)"
    status=1
  else
    result=ok
  fi
  printf '%-16s %12s %8s %8s  %s\n' "$name" "${execs:--}" "${cov:--}" "${ft:--}" "$result"
done
exit "$status"
