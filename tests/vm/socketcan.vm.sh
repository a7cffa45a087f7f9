# Guest script of the "socketcan" VM group (busybox sh; helpers: tools/vm/guest-lib.sh).
# The raw-API GoogleTest cases have already run. Here: candump -L records vcan0 while
# a program sends one frame of every shape and cansend injects frames a program waits
# for; then a second recording of a master and two drives in separate processes.

inject() {
  rm -f /tmp/listening
  /pvg/bin/vm_can_traffic expect-injected vcan0 /tmp/listening &
  listener=$!
  pvg_wait_for_file /tmp/listening 5 || { echo "listener never became ready"; kill "$listener"; return 1; }
  for frame in $(/pvg/bin/vm_can_traffic injected); do
    cansend vcan0 "$frame" || { echo "cansend vcan0 $frame failed"; kill "$listener"; return 1; }
  done
  wait "$listener"
}

cycle() {
  rm -f /tmp/drives-ready
  /pvg/bin/vm_can_traffic drives vcan0 /tmp/drives-ready &
  drives=$!
  pvg_wait_for_file /tmp/drives-ready 5 || { echo "drives never became ready"; kill "$drives"; return 1; }
  /pvg/bin/vm_can_traffic master vcan0
  master_rc=$?
  wait "$drives"
  drives_rc=$?
  [ "$master_rc" = 0 ] && [ "$drives_rc" = 0 ]
}

# The error mask filter (#FFFFFFFF) makes candump record the vocabulary's error frame.
pvg_candump_start vocabulary.log "vcan0,0:0,#FFFFFFFF"
pvg_step traffic.vocabulary /pvg/bin/vm_can_traffic vocabulary vcan0
pvg_step traffic.inject inject
pvg_candump_stop vocabulary.log

pvg_candump_start cycle.log vcan0
pvg_step traffic.cycle cycle
pvg_candump_stop cycle.log
