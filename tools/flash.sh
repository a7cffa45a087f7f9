#!/usr/bin/env bash
# Programs a NUCLEO-G474RE over its on-board ST-LINK with OpenOCD (Debian `openocd`,
# board/st_nucleo_g4.cfg), and reads the board's log from the ST-LINK virtual COM port.
#
#   tools/flash.sh [--elf FIRMWARE.elf] [--image GUIDES.img] [--log] [--port /dev/ttyACM0] [--dry-run]
#
#   --elf    the firmware (default build/stm32g474/targets/stm32g4/images/pvg_g474_app.elf),
#            written into bank 1, verified, then the part is reset
#   --image  a packed guide image (pvg pack / pvg train -o X.img): `pvg slots` turns it into
#            the A/B slot area with the image in slot A and its commit record, written into
#            bank 2 at 0x0804 0000 (the app boots it; later images come by `pvg upload`)
#   --log    after flashing, print the board's log (115 200 8N1) until Ctrl-C
#   --dry-run  print the commands instead of running them (no board needed)
# Dual-bank mode (option bit DBANK = 1) is the part's factory default; the firmware checks it
# at boot and does not start without it. Alternatives that work with the same files: STM32CubeProgrammer
# (`STM32_Programmer_CLI -c port=SWD -w FIRMWARE.elf -v -rst`, the slots with `-w slots.bin
# 0x08040000`), pyOCD (`pyocd flash -t stm32g474retx FIRMWARE.elf`, `pyocd flash -t
# stm32g474retx --base-address 0x08040000 slots.bin`); stlink's `st-flash` only writes raw
# binaries (`st-flash write slots.bin 0x08040000`).
set -euo pipefail
cd "$(dirname "$0")/.."
elf=build/stm32g474/targets/stm32g4/images/pvg_g474_app.elf
image="" log=0 port=/dev/ttyACM0 dry=0
pvg=${PVG:-build/host-release/tools/pvg}
while (($#)); do
  case "$1" in
    --elf) elf=$2; shift 2 ;;
    --image) image=$2; shift 2 ;;
    --log) log=1; shift ;;
    --port) port=$2; shift 2 ;;
    --dry-run) dry=1; shift ;;
    *) echo "flash.sh: unknown argument '$1' (see the header of tools/flash.sh)" >&2; exit 1 ;;
  esac
done

run() {
  if ((dry)); then printf '%q ' "$@"; echo; else "$@"; fi
}

[[ -f "$elf" || $dry -eq 1 ]] || { echo "flash.sh: $elf not found: cmake --preset stm32g474 && cmake --build --preset stm32g474" >&2; exit 1; }
commands=("program $elf verify")
if [[ -n "$image" ]]; then
  slots=$(mktemp --suffix=.slots.bin)
  trap 'rm -f "$slots"' EXIT
  run "$pvg" slots "$image" -o "$slots"
  commands+=("program $slots 0x08040000 verify")
fi
commands+=("reset run" "shutdown")
args=(-f board/st_nucleo_g4.cfg)
for c in "${commands[@]}"; do args+=(-c "$c"); done
run openocd "${args[@]}"
if ((log)); then
  run stty -F "$port" 115200 raw -echo
  run cat "$port"
fi
