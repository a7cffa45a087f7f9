#!/usr/bin/env bash
# Exact instruction mix and Cortex-M4 cycle range of the timing image's ticks, with the
# insn_mix QEMU plugin (qemu-insn-mix/insn_mix.c), next to the image's own SysTick count.
#
#   tick-mix.sh [-c] [-u CYCLES] PLUGIN.so TIMING.elf MACHINE CPU SCENARIO [TICKS]
#   -c   check mode: fail unless the plugin's largest tick is within 8 instructions of
#        SysTick's (the plugin also counts the marker's own 3 instructions)
#   -u   budget mode: fail when the upper cycle estimate of a tick (the Cortex-M4 timings
#        applied to the mean mix of the ticks) is above CYCLES. The mix is exact under
#        -icount, so the estimate is a deterministic count, not a timing.
set -euo pipefail
check=0 upper_budget=
while [[ ${1:-} == -* ]]; do
  case $1 in
    -c) check=1; shift ;;
    -u) upper_budget=$2; shift 2 ;;
    *) echo "tick-mix.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
[[ $# -ge 5 ]] || { echo "usage: tick-mix.sh [-c] [-u CYCLES] PLUGIN.so TIMING.elf MACHINE CPU SCENARIO [TICKS]" >&2; exit 2; }
plugin=$1 elf=$2 machine=$3 cpu=$4 scenario=$5 ticks=${6:-100}
marker=$(arm-none-eabi-nm "$elf" | awk '/tick_counter_mark/ && !found {print $1; found = 1}')
[[ -n $marker ]] || { echo "tick-mix.sh: no tick_counter_mark in $elf" >&2; exit 2; }
# The timing image calibrates its markers with 8 empty regions first: skip them.
out=$(timeout 600 qemu-system-arm -M "$machine" -cpu "$cpu" -nographic -display none -monitor none -serial null \
  -chardev stdio,id=semihost -semihosting-config "enable=on,target=native,chardev=semihost,arg=$scenario $ticks 4000000000" \
  -icount shift=6 -d plugin -plugin "$plugin,marker=0x$marker,skip=8" -kernel "$elf" 2>&1 </dev/null)
grep -E '^(timing |insn_mix)' <<<"$out"
if [[ -n $upper_budget ]]; then
  upper=$(sed -nE 's/^insn_mix: total per region +[0-9.]+ +[0-9.]+ +([0-9.]+)$/\1/p' <<<"$out")
  [[ -n $upper ]] || { echo "tick-mix.sh: no cycle estimate in the plugin's output" >&2; exit 1; }
  echo "upper cycle estimate per tick: $upper (budget $upper_budget)"
  awk -v u="$upper" -v b="$upper_budget" 'BEGIN { exit !(u <= b) }' ||
    { echo "tick-mix.sh: the upper cycle estimate $upper is above the budget $upper_budget" >&2; exit 1; }
fi
((check)) || exit 0
systick=$(sed -nE 's/^timing .* max=([0-9]+)$/\1/p' <<<"$out")
exact=$(sed -nE 's/^insn_mix: .* max ([0-9]+)$/\1/p' <<<"$out")
[[ -n $systick && -n $exact ]] || { echo "tick-mix.sh: missing counts" >&2; exit 1; }
diff=$((exact - systick))
echo "largest tick: SysTick $systick, plugin $exact (difference $diff)"
((diff >= 0 && diff <= 8)) || { echo "tick-mix.sh: the two counts disagree" >&2; exit 1; }
