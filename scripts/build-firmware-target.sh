#!/usr/bin/env bash
# Cross-compiles the firmware core and the Cortex-M4 target HAL (firmware-under-test/hal/cortex_m4/) into
# an ELF for a generic STM32F4-class part, with the flags the firmware must always build with, and
# prints its flash and RAM use. Exits non-zero if anything fails to compile or link, or if the image
# pulls in the heap.
#
#   scripts/build-firmware-target.sh [OUT_DIR]     (default: build-firmware-target/)
#
# Needs Debian's gcc-arm-none-eabi and libnewlib-arm-none-eabi.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${1:-$root/build-firmware-target}"
cross="${ARM_NONE_EABI_PREFIX:-arm-none-eabi-}"
cc="${cross}gcc"
fw="$root/firmware-under-test"
target="$fw/hal/cortex_m4"

if ! command -v "$cc" >/dev/null 2>&1; then
  echo "build-firmware-target: $cc not found (apt-get install gcc-arm-none-eabi libnewlib-arm-none-eabi)" >&2
  exit 1
fi

cpu_flags=(-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16)
c_flags=("${cpu_flags[@]}" -std=c11 -Wall -Wextra -Werror -pedantic -Os -g
         -ffunction-sections -fdata-sections -I"$fw/include")
ld_flags=("${cpu_flags[@]}" -Wl,--gc-sections --specs=nano.specs -nostartfiles
          -T"$target/stm32f4_generic.ld" -Wl,-Map="$out/firmware.map")

mkdir -p "$out/obj"
rm -f "$out"/obj/*.o "$out/firmware.elf"

objects=()
for source in "$fw"/src/*.c "$target"/*.c; do
  object="$out/obj/$(basename "$source" .c).o"
  "$cc" "${c_flags[@]}" -c "$source" -o "$object"
  objects+=("$object")
done
"$cc" "${ld_flags[@]}" "${objects[@]}" -o "$out/firmware.elf"

# No heap: nothing may reference the allocator.
if "${cross}nm" "$out/firmware.elf" | grep -Eq ' (malloc|_malloc_r|free|_sbrk|_sbrk_r)$'; then
  echo "build-firmware-target: the image uses the heap" >&2
  exit 1
fi

"${cross}size" "$out/firmware.elf"
read -r text data bss < <("${cross}size" "$out/firmware.elf" | awk 'NR == 2 { print $1, $2, $3 }')
percent() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.2f", 100 * a / b }'; }
flash=$((text + data))
ram=$((data + bss))
echo "flash: $flash bytes of 524288 ($(percent "$flash" 524288) %)"
echo "ram:   $ram bytes of 131072 ($(percent "$ram" 131072) %), including the 4096-byte stack reserve"
# --gc-sections keeps only what fw_main reaches; the sum over the objects is the size of all the code.
read -r all_text all_data all_bss < <("${cross}size" -t "${objects[@]}" | awk 'END { print $1, $2, $3 }')
echo "all objects before --gc-sections: text $all_text, data $all_data, bss $all_bss bytes"
echo "elf: $out/firmware.elf"
