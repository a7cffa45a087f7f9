# Guest script of the "system" VM group (busybox sh; helpers: tools/vm/guest-lib.sh).
# The whole system over a real Linux CAN bus: the simulated drives and the controller
# app as separate processes on vcan0 — the same `pvg drives` and `pvg app` a user runs
# (docs/socketcan-vm.md) — booting from a packed image, 5 000 closed-loop ticks,
# recorded by candump -L. While the app runs, cansend injects a host-link mode
# command, two bad frames and a read-counters command (/pvg/data/inject.txt, made by
# check_system_log with the core's encoders). The host checks the log afterwards.

IMAGE=/pvg/data/system.pvgimg
LIMITS=87,87,87,87,12,12,12  # the bundled robot's URDF efforts [N m]

system_run() {
  rm -f /tmp/drives-ready /tmp/app-running
  /pvg/bin/pvg drives --can vcan0 --image "$IMAGE" --rated-torque "$LIMITS" --ready-file /tmp/drives-ready \
    >/tmp/drives.out 2>&1 &
  drives=$!
  if ! pvg_wait_for_file /tmp/drives-ready 5; then
    echo "pvg drives never became ready:"; cat /tmp/drives.out; kill "$drives"; return 1
  fi
  /pvg/bin/pvg app --can vcan0 --image "$IMAGE" --torque-limits "$LIMITS" --ticks 5000 --ready-file /tmp/app-running &
  app=$!
  if ! pvg_wait_for_file /tmp/app-running 10; then
    echo "pvg app never reached running"; kill "$app" "$drives"; cat /tmp/drives.out; return 1
  fi
  usleep 100000  # a few telemetry frames in the image's mode first
  while read -r name frame; do
    echo "cansend vcan0 $frame   # $name"
    cansend vcan0 "$frame" || { echo "cansend failed"; kill "$app" "$drives"; return 1; }
    usleep 20000
  done </pvg/data/inject.txt
  wait "$app"
  app_rc=$?
  usleep 50000  # the drives' reaction to the silent master goes on the log too
  kill -TERM "$drives"
  wait "$drives"
  drives_rc=$?
  cat /tmp/drives.out
  echo "pvg app exit $app_rc, pvg drives exit $drives_rc"
  [ "$app_rc" = 0 ] && [ "$drives_rc" = 0 ]
}

pvg_candump_start system.log vcan0
pvg_step system.run -t 60 system_run
pvg_candump_stop system.log
