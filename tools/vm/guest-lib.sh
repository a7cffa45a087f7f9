# Helpers for the scripts that run inside the SocketCAN test VM (busybox sh, sourced by
# /pvg/run). Every result goes to the serial console as "@@PVG:" marker lines, which
# tools/vm/run-group.sh turns into per-step results and files on the host.
#
#   pvg_step NAME [-t SECS] CMD ARGS...   run CMD as the test step NAME (exit 0 pass,
#                                         77 skip, anything else fail)
#   pvg_gtest BINARY                      every test of a GoogleTest binary, one step each,
#                                         named gtest.<binary>.<Suite.Case>
#   pvg_candump_start NAME IFACE[,FILTERS] [OPT...]
#                                         record IFACE with `candump -L` in the background
#   pvg_candump_stop NAME                 stop it and send the log back as the file NAME
#   pvg_send_file NAME PATH               send PATH back to the host as the file NAME
#   pvg_wait_for_file PATH [SECS]         wait until PATH exists (a program's "ready")

PVG_STEP_TIMEOUT=${PVG_STEP_TIMEOUT:-30}

pvg_uptime() {
  read -r pvg_up _ </proc/uptime
  echo "$pvg_up"
}

# Signals a process and all its descendants (found through /proc/PID/stat's ppid).
pvg_kill_tree() {
  local sig=$1 pid=$2 stat child ppid
  for stat in /proc/[0-9]*/stat; do
    read -r child _ _ ppid _ <"$stat" 2>/dev/null || continue
    [ "$ppid" = "$pid" ] && pvg_kill_tree "$sig" "$child"
  done
  kill "-$sig" "$pid" 2>/dev/null
}

# A step runs in the background under a watchdog: on time-out its whole process tree
# is terminated and the step reports 124, whatever the program's own exit code (candump,
# for one, exits 0 on SIGTERM). Its stdin is /dev/null so it can never eat the input of
# the loop that runs it. CMD may be a shell function.
pvg_step() {
  pvg_name=$1
  shift
  case "$pvg_name" in
    -* | "" | *[!A-Za-z0-9_.%-]*)
      echo "@@PVG:FATAL pvg_step: bad step name '$pvg_name' (usage: pvg_step NAME [-t SECS] CMD ARGS...)"
      return 1
      ;;
  esac
  pvg_secs=$PVG_STEP_TIMEOUT
  if [ "$1" = -t ]; then
    pvg_secs=$2
    shift 2
  fi
  echo "@@PVG:STEP-BEGIN $pvg_name t=$(pvg_uptime)"
  rm -f /tmp/pvg-timed-out
  "$@" </dev/null &
  pvg_pid=$!
  (sleep "$pvg_secs" && touch /tmp/pvg-timed-out && pvg_kill_tree TERM "$pvg_pid" &&
    sleep 2 && pvg_kill_tree KILL "$pvg_pid") </dev/null >/dev/null 2>&1 &
  pvg_watchdog=$!
  wait "$pvg_pid"
  pvg_rc=$?
  kill "$pvg_watchdog" 2>/dev/null  # its sleep lingers, harmless, until it ends
  wait "$pvg_watchdog" 2>/dev/null
  if [ -e /tmp/pvg-timed-out ]; then
    echo "step $pvg_name: timed out after ${pvg_secs}s (exit code was $pvg_rc)"
    pvg_rc=124
  fi
  echo "@@PVG:STEP-END $pvg_name $pvg_rc t=$(pvg_uptime)"
}

# --gtest_list_tests prints "Suite." lines followed by "  Case" lines (each maybe with a
# "  # GetParam() = ..." comment); anything else (gtest_main's banner) is skipped.
pvg_gtest() {
  pvg_bin=$1
  pvg_base=$(basename "$pvg_bin")
  if ! "$pvg_bin" --gtest_list_tests >/tmp/pvg-gtest-list 2>&1; then
    pvg_step "gtest.$pvg_base.list" sh -c "cat /tmp/pvg-gtest-list; echo '$pvg_bin --gtest_list_tests failed'; exit 1"
    return
  fi
  pvg_suite=
  while IFS= read -r pvg_line; do
    case "$pvg_line" in
      "  "*)
        pvg_case=${pvg_line#  }
        pvg_case=${pvg_case%% *}
        [ -n "$pvg_suite" ] && pvg_step "gtest.$pvg_base.$pvg_suite$pvg_case" \
          "$pvg_bin" "--gtest_filter=$pvg_suite$pvg_case" --gtest_also_run_disabled_tests --gtest_color=no
        ;;
      *.|*.\ \ \#*) pvg_suite=${pvg_line%% *} ;;
      *) ;;
    esac
  done </tmp/pvg-gtest-list
}

pvg_send_file() {
  if [ ! -f "$2" ]; then
    echo "@@PVG:FILE-MISSING $1 $2"
    return 1
  fi
  echo "@@PVG:FILE-BEGIN $1 $(wc -c <"$2") $(md5sum <"$2" | cut -d' ' -f1)"
  base64 "$2"
  echo "@@PVG:FILE-END $1"
}

pvg_wait_for_file() {
  pvg_left=$((${2:-10} * 20))
  while [ ! -e "$1" ]; do
    pvg_left=$((pvg_left - 1))
    [ "$pvg_left" -gt 0 ] || return 1
    usleep 50000
  done
}

# Receive filters registered on IFACE, in every list (all, fil, inv, sff, eff, err):
# one per listening CAN_RAW socket and filter.
pvg_rx_entries() {
  cat /proc/net/can/rcvlist_* 2>/dev/null | grep -c "^ *$1 "
}

pvg_var() {
  echo "pvg_candump_pid_$1" | tr -c 'A-Za-z0-9_\n' _
}

# candump is ready once its filter is registered on the interface: wait for that, so no
# frame sent afterwards can be missed. IFACE may carry candump's filters: "vcan0,0:0,#FFFFFFFF"
# records error frames too (candump 2020.11 refuses -e together with -L). Extra
# arguments go to candump.
pvg_candump_start() {
  pvg_name=$1
  pvg_spec=$2
  pvg_iface=${pvg_spec%%,*}
  shift 2
  pvg_before=$(pvg_rx_entries "$pvg_iface")
  candump -L "$@" "$pvg_spec" >"/tmp/candump-$pvg_name" &
  eval "$(pvg_var "$pvg_name")=$!"
  pvg_left=100
  while [ "$(pvg_rx_entries "$pvg_iface")" -le "$pvg_before" ]; do
    pvg_left=$((pvg_left - 1))
    if [ "$pvg_left" -le 0 ]; then
      echo "@@PVG:FATAL candump on $pvg_iface did not register a receive filter within 5 s"
      return 1
    fi
    usleep 50000
  done
}

pvg_candump_pid() {
  eval "echo \$$(pvg_var "$1")"
}

# candump ends cleanly on SIGTERM (it flushes its output).
pvg_candump_stop() {
  eval "pvg_pid=\$$(pvg_var "$1")"
  kill -TERM "$pvg_pid"
  wait "$pvg_pid" || echo "candump for $1 exited with $?"
  pvg_send_file "$1" "/tmp/candump-$1"
}
