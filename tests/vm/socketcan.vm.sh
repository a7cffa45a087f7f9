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

# ---- ISO-TP: pvg's endpoint (isotp_peer) against the kernel's can-isotp, through
# can-utils' isotprecv and isotpsend. The kernel tool is the host side of the host-link
# pair (sends on 0x6A0, receives on 0x6A1); each message is a pattern seeded by its size.

isotp_available() {
  if ! grep -q '^can_isotp ' /proc/modules; then
    echo "skipped: the VM kernel $(uname -r) has no can-isotp module (tools/vm/prepare.sh found none)"
    return 77
  fi
  for tool in isotpsend isotprecv; do
    command -v "$tool" >/dev/null || { echo "skipped: can-utils in the VM has no $tool"; return 77; }
  done
}

# pvg sends, isotprecv receives. $1: isotp_peer options, $2: isotprecv options, then sizes.
isotp_to_kernel() {
  isotp_available || return
  peer_opts=$1
  kernel_opts=$2
  shift 2
  for size in "$@"; do
    before=$(pvg_rx_entries vcan0)
    # shellcheck disable=SC2086
    isotprecv -s 6A0 -d 6A1 $kernel_opts vcan0 >/tmp/isotp.out &
    rx=$!
    left=100
    while [ "$(pvg_rx_entries vcan0)" -le "$before" ]; do
      left=$((left - 1))
      [ "$left" -gt 0 ] || { echo "isotprecv did not bind within 5 s"; kill "$rx"; return 1; }
      usleep 50000
    done
    # shellcheck disable=SC2086
    if ! /pvg/bin/isotp_peer send vcan0 $peer_opts "$size" "$size"; then
      kill "$rx"
      return 1
    fi
    wait "$rx" || { echo "isotprecv $kernel_opts exited with $? (size $size)"; return 1; }
    /pvg/bin/isotp_peer check-hex /tmp/isotp.out "$size" "$size" || return 1
  done
}

# isotpsend sends, pvg receives. $1: isotp_peer options, $2: isotpsend options, then sizes.
isotp_from_kernel() {
  isotp_available || return
  peer_opts=$1
  kernel_opts=$2
  shift 2
  for size in "$@"; do
    rm -f /tmp/isotp-ready
    # shellcheck disable=SC2086
    /pvg/bin/isotp_peer recv vcan0 $peer_opts "$size" "$size" /tmp/isotp-ready &
    rx=$!
    pvg_wait_for_file /tmp/isotp-ready 5 || { echo "isotp_peer recv never became ready"; kill "$rx"; return 1; }
    # shellcheck disable=SC2086
    if ! /pvg/bin/isotp_peer hex "$size" "$size" | isotpsend -s 6A0 -d 6A1 $kernel_opts vcan0; then
      echo "isotpsend $kernel_opts failed (size $size)"
      kill "$rx"
      return 1
    fi
    wait "$rx" || { echo "isotp_peer recv $peer_opts failed (size $size)"; return 1; }
  done
}

isotp_sizes="1 7 8 62 63 64 100 4095 4096 4999"
pvg_step isotp.classic.to-kernel isotp_to_kernel "--no-padding" "" $isotp_sizes
pvg_step isotp.classic.from-kernel isotp_from_kernel "" "" $isotp_sizes
pvg_step isotp.fd.to-kernel isotp_to_kernel "--fd --no-padding" "-L 72:64:0" $isotp_sizes
pvg_step isotp.fd.from-kernel isotp_from_kernel "--fd" "-L 72:64:1" $isotp_sizes
pvg_step isotp.fd.tx-dl-16 isotp_to_kernel "--fd --tx-dl 16 --brs" "-L 72:16:1" 13 14 15 100 4096
# Block size and STmin both ways, recorded for check_isotp_log: the kernel asks for 4 CFs
# per block 500 us apart (and checks pvg's padding), pvg for 3 at 200 us and 5 at 1 ms.
pvg_candump_start isotp-timing.log vcan0
pvg_step isotp.classic.to-kernel.padded-bs-stmin isotp_to_kernel "" "-p CC:CC -P a -b 4 -m F5" 8 100 1000
pvg_step isotp.classic.from-kernel.bs-stmin isotp_from_kernel "--bs 3 --stmin 0xF2" "-p CC:CC" 8 100 1000
pvg_step isotp.fd.from-kernel.tx-dl-16-bs isotp_from_kernel "--fd --bs 5 --stmin 1" "-L 72:16:0" 13 14 15 100 1000
pvg_candump_stop isotp-timing.log
