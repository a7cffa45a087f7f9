#!/usr/bin/env bash
# Runs a Cortex-M image under QEMU with semihosting output on stdout and the image's
# exit status as ours (a test image exits with its failed-check count).
#
#   qemu-run.sh -M MACHINE [-c CPU] [-i SHIFT] [-a ARGS] [-t SECONDS] \
#               [-e STATUS] [-r REGEX]... IMAGE.elf
#   -i SHIFT   deterministic -icount shift=SHIFT (one instruction = 2^SHIFT ns)
#   -a ARGS    semihosting command line for the image
#   -e STATUS  expect exactly this exit status (e.g. 255 for a fault probe); then every
#              -r REGEX (extended) must also match the output; we exit 0 if all hold
set -euo pipefail

machine="" cpu="" icount="" args="" timeout_s=300 expect="" regexes=()
while getopts "M:c:i:a:t:e:r:" opt; do
  case $opt in
    M) machine=$OPTARG ;;
    c) cpu=$OPTARG ;;
    i) icount=$OPTARG ;;
    a) args=$OPTARG ;;
    t) timeout_s=$OPTARG ;;
    e) expect=$OPTARG ;;
    r) regexes+=("$OPTARG") ;;
    *) echo "qemu-run.sh: bad option (see the header of $0)" >&2; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
[[ $# -eq 1 && -n $machine ]] || { echo "usage: qemu-run.sh -M MACHINE [options] IMAGE.elf" >&2; exit 2; }
image=$1
[[ -f $image ]] || { echo "qemu-run.sh: no image $image" >&2; exit 2; }

semihosting="enable=on,target=native,chardev=semihost"
[[ -n $args ]] && semihosting+=",arg=$args"
cmd=(qemu-system-arm -M "$machine" -nographic -display none -monitor none -serial null
     -chardev stdio,id=semihost -semihosting-config "$semihosting" -kernel "$image")
[[ -n $cpu ]] && cmd+=(-cpu "$cpu")
[[ -n $icount ]] && cmd+=(-icount "shift=$icount")

if [[ -z $expect ]]; then
  exec timeout --foreground "$timeout_s" "${cmd[@]}" </dev/null
fi

status=0
output=$(timeout --foreground "$timeout_s" "${cmd[@]}" </dev/null) || status=$?
printf '%s\n' "$output"
ok=1
if [[ $status -ne $expect ]]; then
  echo "qemu-run.sh: exit status $status, expected $expect" >&2
  ok=0
fi
for r in "${regexes[@]}"; do
  if ! grep -Eq -- "$r" <<<"$output"; then
    echo "qemu-run.sh: output does not match /$r/" >&2
    ok=0
  fi
done
((ok)) && exit 0 || exit 1
