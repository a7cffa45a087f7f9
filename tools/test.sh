#!/usr/bin/env bash
# The whole test suite: unit and property tests under ASan + UBSan, the release
# build's tests, the SocketCAN tests in a VM, the Cortex-M boards (cross builds whose
# test images — bring-up, fault reports, the float core against the host, tick
# instruction budgets, footprint and forbidden-symbol checks — ctest runs under QEMU),
# and a time-boxed fuzz run of every parser.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)
# Each section's start, with the minutes since the first (the CI budget is 30 minutes),
# and at the end a table of what each section took.
t0=$SECONDS
names=()
starts=()
mmss() { printf '%2d:%02d' $(($1 / 60)) $(($1 % 60)); }
section() {
  names+=("$*")
  starts+=($SECONDS)
  printf '== [%s] %s\n' "$(mmss $((SECONDS - t0)))" "$*"
}
table() {
  local rc=$? i end
  starts+=($SECONDS)
  printf '\n== time per section (exit %d)\n' "$rc"
  for i in "${!names[@]}"; do
    end=${starts[$((i + 1))]}
    printf '  %s  %s\n' "$(mmss $((end - starts[i])))" "${names[$i]%%:*}"
  done
  printf '  %s  total\n' "$(mmss $((SECONDS - t0)))"
}
trap table EXIT

section "layers: every include in core against the module map (docs/architecture.md)"
bash tools/check_layers.sh

section "host-debug (ASan + UBSan): build and test"
bash tools/build.sh host-debug
ctest --preset host-debug -j "$jobs"

section "host-release: build and test"
bash tools/build.sh host-release
ctest --preset host-release -j "$jobs" -LE vm

section "SocketCAN on a real Linux CAN stack: Debian's kernel with vcan under QEMU (docs/socketcan-vm.md)"
ctest --preset host-release -j "$jobs" -L vm

# The cross builds take the test-data generator from the host-release build just made
# (instead of each building its own host sub-build).
fwdata="$PWD/build/host-release/tools/pvg-fwdata"
pack="$PWD/build/host-release/tools/pvg"
for preset in cortex-m4f cortex-m3; do
  section "$preset: cross build, QEMU test images"
  cmake --preset "$preset" -DPVG_FWDATA_TOOL="$fwdata" -DPVG_PACK_TOOL="$pack" >/dev/null
  cmake --build --preset "$preset" -j "$jobs"
  ctest --preset "$preset" -j "$jobs"
done

section "cortex-m3: no soft float on the fixed-point core's tick path"
bash tools/check_soft_float.sh build/cortex-m3

section "stm32g474: the NUCLEO-G474RE images link, fit and pass the footprint check; the tick is the M4F board's"
cmake --preset stm32g474 -DPVG_FWDATA_TOOL="$fwdata" -DPVG_PACK_TOOL="$pack" >/dev/null
cmake --build --preset stm32g474 -j "$jobs"
bash tools/compare-tick.sh build/cortex-m4f/targets/cortex-m/images/app/pvg_app_test.elf \
  build/stm32g474/targets/stm32g4/images/pvg_g474_app.elf
# The silicon calibration's two placements run the same tick: from flash, and from CCM.
g4=build/stm32g474/targets/stm32g4/images
bash tools/compare-tick.sh "$g4/pvg_g474_calibration.elf" "$g4/pvg_g474_calibration_ccm.elf"
arm-none-eabi-nm "$g4/pvg_g474_calibration_ccm.elf" |
  awk '$3 ~ /^_ZN3pvg11GuideEngineIfNS_6LimitsILi8ELi16ELi7EEEE4tick/ { found = 1; if ($1 !~ /^1000/) bad = $1 }
       END { if (!found || bad != "") { print "pvg_g474_calibration_ccm.elf: the tick is not in CCM (" bad ")"; exit 1 } }'

section "fuzz: every parser, libFuzzer + ASan + UBSan, 10 s per target (docs/fuzzing.md)"
bash tools/fuzz.sh
