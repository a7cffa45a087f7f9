#!/usr/bin/env bash
# One ctest test's verdict from a VM group run recorded by tools/vm/run-group.sh.
#
#   result.sh DIR step NAME               the guest step NAME: its output, then its verdict
#   result.sh DIR gtest PROGRAM ARGS...   a GoogleTest case (this is the program's
#                                         CROSSCOMPILING_EMULATOR, so gtest_discover_tests
#                                         registers one ctest test per case): --gtest_list_tests
#                                         runs PROGRAM on the host; --gtest_filter=S.C reads
#                                         the step gtest.<program>.S.C
#   result.sh DIR check [--file NAME]... -- CMD ARGS...
#                                         a host-side check of files the guest sent back
#
# Exit 0 pass, 1 fail, 77 skip (VM unavailable and not required; see required.sh).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
source "$here/required.sh"
dir=$1 kind=$2
shift 2

if [[ "$kind" == gtest && " $* " == *" --gtest_list_tests "* ]]; then
  exec "$@"  # listing only: the static program runs fine on the host
fi

[[ -f "$dir/status" ]] || {
  echo "FAIL: no VM run recorded in $dir; the group's boot test (vm.<group>.boot) must run first" \
    "(ctest runs it through the fixture; do not exclude it)"
  exit 1
}
status=$(cat "$dir/status")
case "$status" in
  unavailable:*)
    if pvg_vm_required; then
      echo "FAIL: the SocketCAN VM tests must run here ($(pvg_vm_required_why)) but the VM is ${status}"
      exit 1
    fi
    echo "SKIP: VM ${status} (see docs/socketcan-vm.md)"
    exit 77
    ;;
esac

step_verdict() {  # step_verdict NAME: replay the step's output, exit with its verdict
  local file=${1//\//%2F}
  if [[ ! -f "$dir/steps/$file.rc" ]]; then
    [[ -f "$dir/steps/$file.log" ]] && cat "$dir/steps/$file.log"
    if [[ "$status" == ok ]]; then
      echo "FAIL: step '$1' never ran in the VM (not in the group script?); console: $dir/console.log"
    else
      echo "FAIL: step '$1' did not finish: VM ${status}; console: $dir/console.log"
    fi
    exit 1
  fi
  cat "$dir/steps/$file.log"
  local rc
  rc=$(cat "$dir/steps/$file.rc")
  echo "-- VM step '$1' exited with $rc (console: $dir/console.log)"
  # The VM exists so that SocketCAN tests can run: a GoogleTest case that skipped in
  # there (its "no AF_CAN / no vcan0" guard fired) did not test anything.
  if [[ "$rc" == 0 && "$1" == gtest.* ]] && grep -q '^\[  SKIPPED \]' "$dir/steps/$file.log"; then
    echo "FAIL: the case skipped inside the VM, where AF_CAN and the group's interfaces exist"
    exit 1
  fi
  case "$rc" in 0) exit 0 ;; 77) exit 77 ;; *) exit 1 ;; esac
}

case "$kind" in
  step) step_verdict "$1" ;;
  gtest)
    program=$(basename "$1")
    shift
    filter=
    for a in "$@"; do [[ "$a" == --gtest_filter=* ]] && filter=${a#--gtest_filter=}; done
    [[ -n "$filter" ]] || { echo "FAIL: result.sh gtest needs --gtest_filter=Suite.Case"; exit 1; }
    step_verdict "gtest.$program.$filter"
    ;;
  check)
    while [[ "${1:-}" == --file ]]; do
      f="$dir/files/$2"
      if [[ ! -f "$f" ]]; then
        [[ -f "$f.error" ]] && { echo "FAIL: $(cat "$f.error")"; exit 1; }
        echo "FAIL: the guest sent no file '$2' back (VM ${status}); console: $dir/console.log"
        exit 1
      fi
      shift 2
    done
    [[ "${1:-}" == -- ]] && shift
    (($#)) || { echo "FAIL: result.sh check needs a command after --"; exit 1; }
    exec "$@"
    ;;
  *) echo "FAIL: result.sh: unknown kind '$kind'"; exit 1 ;;
esac
