#!/usr/bin/env bash
# Boots the SocketCAN test VM once for a group of tests and records each step's result.
#
# Usage: tools/vm/run-group.sh --name GROUP --out DIR --script FILE
#          [--iface vcan0]... [--gtest PROGRAM]... [--program PROGRAM]...
#          [--dynamic-program PROGRAM]... [--data FILE]...
#          [--timeout SECS]
#          [--icount-shift N]
#        tools/vm/run-group.sh --prepare-only    check QEMU, prepare the kernel, exit
#
# The programs (statically linked) go into a per-run cpio appended to the cached base
# initramfs (tools/vm/prepare.sh); a --dynamic-program (one that needs shared libraries
# Debian ships only as such, e.g. MuJoCo) goes with the host's copies of the libraries
# it loads, at the paths it loads them from; --data files in /pvg/data, and /pvg/run: it runs every --gtest program's tests
# (one step per test), then the group script (sourced, with tools/vm/guest-lib.sh).
# Afterwards DIR holds:
#   status              "ok" | "unavailable: why" | "failed: why"
#   console.log         the whole serial console
#   steps/NAME.log/.rc  each step's output and exit code   (read by tools/vm/result.sh)
#   files/NAME          each file the guest sent back, size and MD5 checked
# Exit: 0 when the VM ran the whole script (step failures are reported by their own
# tests), 1 when it did not, 77 (skip) when QEMU or the kernel cannot be had — unless
# the VM is required (CI set, or PVG_VM_REQUIRED=1): then that is a failure too.
# PVG_VM_QEMU names another QEMU binary (default qemu-system-x86_64 on PATH).
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
name= out= script= timeout_s=120 prepare_only=0 icount_shift=2
ifaces=() gtests=() programs=() dynamic_programs=() datas=()
while (($#)); do
  case "$1" in
    --name) name=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --script) script=$2; shift 2 ;;
    --iface) ifaces+=("$2"); shift 2 ;;
    --gtest) gtests+=("$2"); shift 2 ;;
    --program) programs+=("$2"); shift 2 ;;
    --dynamic-program) dynamic_programs+=("$2"); shift 2 ;;
    --data) datas+=("$2"); shift 2 ;;
    --timeout) timeout_s=$2; shift 2 ;;
    --icount-shift) icount_shift=$2; shift 2 ;;
    --prepare-only) prepare_only=1; shift ;;
    *) echo "run-group: unknown argument '$1'" >&2; exit 1 ;;
  esac
done
((prepare_only)) || [[ -n "$name" && -n "$out" && -n "$script" ]] ||
  { echo "run-group: --name, --out and --script are required" >&2; exit 1; }

source "$here/required.sh"
if ((prepare_only)); then
  out=$(mktemp -d)
  trap 'rm -rf "$out"' EXIT
else
  rm -rf "$out"
fi
mkdir -p "$out/steps" "$out/files"
status() { echo "$*" >"$out/status"; }

unavailable() {
  status "unavailable: $*"
  if pvg_vm_required; then
    echo "FAIL: the SocketCAN VM tests must run here ($(pvg_vm_required_why)) but $*" >&2
    exit 1
  fi
  echo "SKIP: $* — the SocketCAN VM tests did not run (run tools/setup.sh; see docs/socketcan-vm.md)" >&2
  exit 77
}
failed() {
  status "failed: $*"
  echo "FAIL: VM group $name: $* (console: $out/console.log)" >&2
  exit 1
}

qemu=$(command -v "${PVG_VM_QEMU:-qemu-system-x86_64}") || unavailable "${PVG_VM_QEMU:-qemu-system-x86_64} is not installed"
command -v cpio >/dev/null || unavailable "cpio is not installed"
prep_err="$out/prepare.stderr"
set +e
vm=$(bash "$here/prepare.sh" 2>"$prep_err")
prep_rc=$?
set -e
if ((prep_rc != 0)); then
  cat "$prep_err" >&2
  unavailable "the VM kernel or initramfs could not be prepared: $(tail -n1 "$prep_err")"
fi
if ((prepare_only)); then
  cat "$prep_err" >&2
  echo "VM ready: $vm ($(tr '\n' ' ' <"$vm/manifest"))"
  exit 0
fi

# ---- The per-run archive: /pvg/run, the guest library, the group script, the programs.
stage="$out/stage"
mkdir -p "$stage/pvg/bin"
add_program() {
  local src=$1
  [[ -f "$src" ]] || failed "program $src does not exist (build it first)"
  [[ "$(readelf -l "$src" 2>/dev/null)" != *INTERP* ]] ||
    failed "$src is dynamically linked; programs for the VM must be linked -static"
  strip -o "$stage/pvg/bin/$(basename "$src")" "$src"
}
# The host's shared libraries the program loads (ldd), at the same paths: the guest runs
# the host's Debian userland for it, as a container would.
add_dynamic_program() {
  local src=$1 deps lib
  [[ -f "$src" ]] || failed "program $src does not exist (build it first)"
  deps=$(ldd "$src") || failed "ldd $src failed"
  [[ "$deps" != *"not found"* ]] || failed "$src needs a library that is not installed: $(grep 'not found' <<<"$deps" | head -n1)"
  strip -o "$stage/pvg/bin/$(basename "$src")" "$src"
  while read -r lib; do
    mkdir -p "$stage$(dirname "$lib")"
    cp -L "$lib" "$stage$lib"
  done < <(awk '$2 == "=>" && $3 ~ /^\// { print $3 } $1 ~ /^\// { print $1 }' <<<"$deps")
}
{
  echo '#!/bin/sh'
  echo '. /pvg/lib.sh'
} >"$stage/pvg/run"
for p in "${gtests[@]}"; do
  add_program "$p"
  echo "pvg_gtest /pvg/bin/$(basename "$p")" >>"$stage/pvg/run"
done
for p in "${programs[@]}"; do add_program "$p"; done
for p in "${dynamic_programs[@]}"; do add_dynamic_program "$p"; done
mkdir -p "$stage/pvg/data"
for d in "${datas[@]}"; do
  [[ -f "$d" ]] || failed "data file $d does not exist (build it first)"
  cp "$d" "$stage/pvg/data/"
done
echo '. /pvg/group.sh' >>"$stage/pvg/run"
chmod 0755 "$stage/pvg/run"
cp "$here/guest-lib.sh" "$stage/pvg/lib.sh"
cp "$script" "$stage/pvg/group.sh"
echo "${ifaces[*]}" >"$stage/pvg/ifaces"
(cd "$stage" && find . -mindepth 1 | LC_ALL=C sort | cpio -o -H newc --reproducible --quiet) >"$out/run.cpio"
cat "$vm/base.cpio" "$out/run.cpio" >"$out/initrd.cpio"

# ---- Boot. No NIC (-net none): nothing needs one and its option ROM costs boot time.
# -icount shift=2,sleep=off: the guest clock counts instructions (2^shift ns each, 4 ns
# by default) instead of following the host's, so timing inside the VM (a SYNC period, a
# timeout) does not depend on how loaded the host is, and time the guest spends idle
# costs nothing: a 5 ms sleep is skipped over. It costs about a fifth more CPU than
# free-running TCG. A smaller shift makes a faster guest (shift 0: 1 ns per
# instruction) but the kernel's busy-wait loops then take more instructions.
# cryptomgr.notests skips the kernel's crypto self-tests: 3.5 of the 6.4 s the boot takes
# in guest time, about 2 s of host CPU; nothing here uses kernel crypto.
start=$(date +%s.%N)
set +e
timeout --kill-after=5 "$timeout_s" "$qemu" -accel tcg -M pc -m 256 -smp 1 -nographic -no-reboot -net none \
  -icount "shift=$icount_shift,sleep=off" -kernel "$vm/kernel" -initrd "$out/initrd.cpio" \
  -append "console=ttyS0 panic=-1 quiet cryptomgr.notests" </dev/null >"$out/console.raw" 2>"$out/qemu.stderr"
qemu_rc=$?
set -e
end=$(date +%s.%N)
tr -d '\r' <"$out/console.raw" >"$out/console.log"
rm -f "$out/console.raw" "$out/initrd.cpio"
seconds=$(awk -v s="$start" -v e="$end" 'BEGIN { printf "%.1f", e - s }')
# CPU used by QEMU (the children's line of `times`; earlier children are this script's
# few helpers, a rounding error): what a boot costs independent of host load.
times >"$out/times"  # not in a pipeline: a subshell would have no children
cpu=$(tail -n1 "$out/times" | awk '{ split($1, u, /[ms]/); split($2, k, /[ms]/); printf "%.1f", u[1] * 60 + u[2] + k[1] * 60 + k[2] }')
virtual=$(sed -n 's/^\[ *\([0-9.]*\)\] reboot: Power down.*/\1/p' "$out/console.log" | tail -n1)

# ---- Split the console into step logs, exit codes and files.
awk -v dir="$out" '
  function fname(n) { gsub("/", "%2F", n); return n }
  /^@@PVG:STEP-BEGIN / { step = fname($2); log_file = dir "/steps/" step ".log"; printf "" > log_file; next }
  /^@@PVG:STEP-END / {
    if (fname($2) == step) { print $3 > (dir "/steps/" step ".rc"); close(dir "/steps/" step ".rc"); close(log_file) }
    step = ""; next
  }
  /^@@PVG:FILE-BEGIN / { file = fname($2); meta = $3 " " $4; b64 = dir "/files/" file ".b64"; printf "" > b64; next }
  /^@@PVG:FILE-END / {
    if (fname($2) == file) { close(b64); print meta > (dir "/files/" file ".meta"); close(dir "/files/" file ".meta") }
    file = ""; next
  }
  /^@@PVG:/ { next }
  file != "" { print > b64; next }
  step != "" { print > log_file }
' "$out/console.log"

for meta in "$out"/files/*.meta; do
  [[ -e "$meta" ]] || continue
  f=${meta%.meta}
  read -r size md5 <"$meta"
  if base64 -d "$f.b64" >"$f" 2>/dev/null && [[ $(stat -c %s "$f") == "$size" ]] &&
    [[ $(md5sum <"$f" | cut -d' ' -f1) == "$md5" ]]; then
    rm -f "$f.b64" "$meta"
  else
    rm -f "$f"
    echo "file $(basename "$f") came back damaged (size or MD5 differs); see $f.b64" >"$f.error"
  fi
done

# ---- Summary: one line per step.
printf 'VM group %s: %s s wall, %s s CPU, %s s guest time (boot + %d steps), kernel %s\n' "$name" "$seconds" \
  "$cpu" "${virtual:-?}" "$(find "$out/steps" -name '*.rc' | wc -l)" "$(cat "$vm/kernel-release")"
for rc_file in "$out"/steps/*.rc; do
  [[ -e "$rc_file" ]] || continue
  rc=$(cat "$rc_file")
  case "$rc" in 0) verdict=ran ;; 77) verdict=skip ;; *) verdict="FAIL (exit $rc)" ;; esac
  printf '  %-60s %s\n' "$(basename "$rc_file" .rc)" "$verdict"
done
for f in "$out"/files/*; do
  case "$f" in
    *.b64 | *.meta) ;;
    *.error) printf '  file %-55s DAMAGED\n' "$(basename "$f" .error)" ;;
    *) [[ -e "$f" ]] && printf '  file %-55s %s bytes\n' "$(basename "$f")" "$(stat -c %s "$f")" ;;
  esac
done

fatal=$(sed -n 's/^@@PVG:FATAL //p' "$out/console.log" | head -n1)
[[ -z "$fatal" ]] || failed "the guest stopped: $fatal"
if ! grep -q '^@@PVG:DONE' "$out/console.log"; then
  if ((qemu_rc == 124 || qemu_rc == 137)); then
    failed "QEMU did not finish within ${timeout_s}s"
  fi
  grep -q '^@@PVG:BOOTED' "$out/console.log" ||
    failed "the kernel did not reach /init (QEMU exit $qemu_rc; $(tail -n1 "$out/qemu.stderr" 2>/dev/null))"
  failed "the guest ended before its script finished (QEMU exit $qemu_rc)"
fi
status ok
