#!/usr/bin/env bash
# The fixed-point tick path of the Cortex-M3 build calls no soft-float routine.
# Usage: tools/check_soft_float.sh [build dir, default build/cortex-m3]
#
# It runs arm-none-eabi-nm on two probe ELFs (tools/soft_float/): each has one entry point
# that calls one engine's tick() and is linked with --gc-sections, so its symbols are
# exactly what that tick reaches. It fails if
#   * the fixed-point probe does not contain the fixed engine's tick (nothing was checked),
#   * the fixed-point probe contains __aeabi_f* / __aeabi_d* (soft float or soft double),
#     or heap, exception or RTTI machinery (malloc, operator new, __cxa_*, _Unwind*),
#   * the float control probe contains no soft-float call (the check would be blind).
set -euo pipefail
build=${1:-build/cortex-m3}
probes=$build/tools/soft_float
fixed=$probes/pvg_fixed_tick_probe.elf
control=$probes/pvg_float_tick_probe.elf
nm=arm-none-eabi-nm
for f in "$fixed" "$control"; do
  [[ -f $f ]] || { echo "check_soft_float: $f not found (build the cortex-m3 preset first)" >&2; exit 1; }
done

if ! "$nm" -C "$fixed" | grep -qE 'pvg::GuideEngine<pvg::Fixed<[0-9]+>, .*>::tick\('; then
  echo "check_soft_float: FAIL: $fixed does not contain the fixed-point engine's tick" >&2
  exit 1
fi
soft=$("$nm" "$fixed" | grep -E '__aeabi_[fd]' || true)
if [[ -n $soft ]]; then
  echo "check_soft_float: FAIL: the fixed-point tick path calls soft-float routines:" >&2
  echo "$soft" >&2
  exit 1
fi
runtime=$("$nm" -C "$fixed" | grep -E ' (malloc|free|operator new|operator delete|__cxa_|_Unwind)' || true)
if [[ -n $runtime ]]; then
  echo "check_soft_float: FAIL: the fixed-point tick path pulls in heap or exception support:" >&2
  echo "$runtime" >&2
  exit 1
fi
control_calls=$("$nm" "$control" | grep -cE '__aeabi_[fd]' || true)
if [[ $control_calls -eq 0 ]]; then
  echo "check_soft_float: FAIL: the float control probe shows no soft-float call; the check is blind" >&2
  exit 1
fi
size=$(arm-none-eabi-size -A "$fixed" | awk '$1 == ".text" { print $2 }')
echo "check_soft_float: ok: the fixed-point tick path ($size bytes of .text) has no __aeabi_f*/__aeabi_d* call" \
     "(the float control has $control_calls)"
