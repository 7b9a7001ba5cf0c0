#!/usr/bin/env bash
# Installs what is missing (Debian packages only), then configures and builds into build/.
# Idempotent and non-interactive: a second run installs nothing and rebuilds only what changed.
#   BUILD_DIR=build-asan CMAKE_ARGS="-DHIL_SANITIZE=ON" scripts/bootstrap.sh   # a sanitizer build
#   scripts/bootstrap.sh --with-slurm    # also Slurm and munge, for scripts/slurm-smoke.sh
#   scripts/bootstrap.sh --with-fuzz     # (or WITH_FUZZ=1) also clang and its libFuzzer and sanitizer
#                                        # runtimes, for scripts/fuzz.sh; the default build does not need them
#   BUILD_TARGETS="a b": build only these targets (default: all).
set -euo pipefail

with_slurm=0
with_fuzz=${WITH_FUZZ:-0}
for arg in "$@"; do
  case $arg in
    --with-slurm) with_slurm=1 ;;
    --with-fuzz) with_fuzz=1 ;;
    *) echo "bootstrap: unknown option '$arg' (known: --with-slurm, --with-fuzz)" >&2; exit 2 ;;
  esac
done

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build_dir=${BUILD_DIR:-$root/build}

packages=(
  build-essential cmake ninja-build pkg-config git python3
  libeigen3-dev libsundials-dev
  libzmq3-dev cppzmq-dev
  libprotobuf-dev protobuf-compiler
  verilator
  libgtest-dev libgmock-dev libbenchmark-dev
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libssl-dev
  gcc-arm-none-eabi libnewlib-arm-none-eabi   # the firmware's Cortex-M4 build (scripts/build-firmware-target.sh)
  librsvg2-bin                                # rsvg-convert: the PNG plots of `hil characterize`
  tshark                                      # reads radio.pcapng in the capture tests (docs/radio-channel.md)
  gtkwave                                     # fst2vcd: the waveform test reads `hil run --trace` files (docs/waveforms.md)
  python3-numpy python3-zmq python3-protobuf python3-matplotlib   # the Python package (docs/python.md)
  tshark                                      # the Wireshark dissector's test (tests/harness/radio)
)
if ((with_slurm)); then packages+=(slurm-wlm munge); fi   # a one-node cluster for scripts/slurm-smoke.sh
if [[ $with_fuzz == 1 ]]; then
  packages+=(clang libclang-rt-14-dev)          # libFuzzer, ASan and UBSan runtimes of clang 14
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "bootstrap: installing ${missing[*]}"
  sudo_cmd=()
  if [[ $(id -u) -ne 0 ]]; then sudo_cmd=(sudo); fi
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -qq
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

generator=()
if [[ ! -f $build_dir/CMakeCache.txt ]] && command -v ninja >/dev/null; then generator=(-G Ninja); fi
# shellcheck disable=SC2086
cmake -S "$root" -B "$build_dir" "${generator[@]}" -DCMAKE_BUILD_TYPE=${BUILD_TYPE:-RelWithDebInfo} ${CMAKE_ARGS:-}
# shellcheck disable=SC2086
cmake --build "$build_dir" -j "$(nproc)" ${BUILD_TARGETS:+--target $BUILD_TARGETS}
