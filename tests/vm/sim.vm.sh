# Guest script of the "sim" VM group (busybox sh; helpers: tools/vm/guest-lib.sh).
# The paper's setup as separate processes over a real Linux CAN bus, with the binary a
# user runs (tools/pvg, dynamically linked: MuJoCo comes only as a shared library):
# `pvg sim --can vcan0` is the MuJoCo arm, its seven CiA 402 drives and the simulated
# person; `pvg app --can vcan0` is the firmware app booted from the packed image. The
# sim drives the app over the host link (disable, enable, set mode) for each episode
# of the cupboard sequence; its printed metrics go back to the host, which checks them
# (check_sim_output.sh).

IMAGE=/pvg/data/system.pvgimg
URDF=/pvg/data/panda_like.urdf
LIMITS=87,87,87,87,12,12,12  # the bundled robot's URDF efforts [N m]

sim_run() {
  rm -f /tmp/sim-ready
  # The world above the app, as the drives are in the system group: a burst of feedback
  # frames is not interrupted by the app waking for each one.
  /pvg/bin/pvg sim --can vcan0 --image "$IMAGE" --urdf "$URDF" --mode hard --scenario sequence --episodes 2 \
    --seed 1 --rt-priority 20 --ready-file /tmp/sim-ready >/tmp/sim.out 2>&1 &
  sim=$!
  if ! pvg_wait_for_file /tmp/sim-ready 20; then
    echo "pvg sim never became ready:"; kill "$sim"; wait; cat /tmp/sim.out; return 1
  fi
  /pvg/bin/pvg app --can vcan0 --image "$IMAGE" --torque-limits "$LIMITS" --rt-priority 10 >/tmp/app.out 2>&1 &
  app=$!
  wait "$sim"
  sim_rc=$?
  kill -TERM "$app"
  wait "$app"
  app_rc=$?
  cat /tmp/sim.out /tmp/app.out
  pvg_send_file sim.out /tmp/sim.out
  echo "pvg sim exit $sim_rc, pvg app exit $app_rc"
  # A fault the next episode's enable cleared would not show in the exit code.
  if ! grep -q ' fault_latched=0 ' /tmp/app.out; then
    echo "the app latched a fault during the run: $(grep -o 'fault_latched=[0-9]*' /tmp/app.out)"
    return 1
  fi
  [ "$sim_rc" = 0 ] && [ "$app_rc" = 0 ]
}

pvg_step sim.run -t 90 sim_run

# The same sequence with authenticated commands (docs/can-protocol.md, "Authenticated
# commands"): the app holds a key area with a MAC key, the sim signs enable, disable and
# set mode with it; one episode.
sim_authenticated() {
  rm -f /tmp/sim-ready /tmp/boots
  /pvg/bin/pvg sim --can vcan0 --image "$IMAGE" --urdf "$URDF" --mode hard --scenario sequence --episodes 1 \
    --seed 1 --mac-key /pvg/data/upload.mac --rt-priority 20 --ready-file /tmp/sim-ready >/tmp/sim.out 2>&1 &
  sim=$!
  if ! pvg_wait_for_file /tmp/sim-ready 20; then
    echo "pvg sim never became ready:"; kill "$sim"; wait; cat /tmp/sim.out; return 1
  fi
  /pvg/bin/pvg app --can vcan0 --image "$IMAGE" --torque-limits "$LIMITS" --keys /pvg/data/upload.keys \
    --boot-counter /tmp/boots --rt-priority 10 >/tmp/app.out 2>&1 &
  app=$!
  wait "$sim"
  sim_rc=$?
  kill -TERM "$app"
  wait "$app"
  app_rc=$?
  cat /tmp/sim.out /tmp/app.out
  echo "pvg sim exit $sim_rc, pvg app exit $app_rc"
  grep -q "boot epoch 1" /tmp/app.out || { echo "the app did not take authenticated commands"; return 1; }
  for c in command_unauthenticated command_replayed command_stale command_bad_mac fault_latched; do
    grep -qE " $c=0( |$)" /tmp/app.out || { echo "the app counted $(grep -o "$c=[0-9]*" /tmp/app.out)"; return 1; }
  done
  # The sim's exit 0 says every disable, enable and set mode was acknowledged (a refused
  # one gets no ack and fails it after three tries).
  [ "$sim_rc" = 0 ] && [ "$app_rc" = 0 ]
}

pvg_step sim.authenticated -t 60 sim_authenticated
