# Guest script of the "teach" VM group (busybox sh; helpers: tools/vm/guest-lib.sh).
# The paper's Fig. 9 as three processes over a real Linux CAN bus (issue 18 item 6):
# `pvg sim --can vcan0` is the MuJoCo arm, its drives and the person; `pvg app --can
# vcan0 --hot-swap` runs guide 1 (lower shelf) alone in soft mode; `pvg teach --can vcan0`
# waits for the person to escape it. The person does the upper-shelf task: the first three
# times are recorded and trained into guide 2, which is uploaded and swapped in while the
# loop runs; the person then uses it (the last episodes), and teach reports its weight.

IMAGE=/pvg/data/teach.pvgimg
GUIDES=/pvg/data/teach_guides.json
URDF=/pvg/data/panda_like.urdf
LIMITS=87,87,87,87,12,12,12  # the bundled robot's URDF efforts [N m]

teach_run() {
  rm -f /tmp/sim-ready
  /pvg/bin/pvg sim --can vcan0 --image "$IMAGE" --urdf "$URDF" --mode soft --task 1 --episodes 5 \
    --seed 1 --rt-priority 20 --ready-file /tmp/sim-ready >/tmp/sim.out 2>&1 &
  sim=$!
  if ! pvg_wait_for_file /tmp/sim-ready 20; then
    echo "pvg sim never became ready:"; kill "$sim"; wait; cat /tmp/sim.out; return 1
  fi
  /pvg/bin/pvg teach --can vcan0 --image "$IMAGE" --guides "$GUIDES" --urdf "$URDF" --count 3 --rest 0.2 \
    --gaussians 6 --name "upper shelf (taught)" --use-motions 1 --timeout 100 -o /tmp/taught.pvgimg >/tmp/teach.out 2>&1 &
  teach=$!
  /pvg/bin/pvg app --can vcan0 --image "$IMAGE" --torque-limits "$LIMITS" --hot-swap --rt-priority 10 >/tmp/app.out 2>&1 &
  app=$!
  wait "$sim"
  sim_rc=$?
  kill -TERM "$app"  # before its drives' heartbeats are missed
  wait "$app"
  app_rc=$?
  wait "$teach"
  teach_rc=$?
  echo "--- pvg sim (exit $sim_rc)"; cat /tmp/sim.out
  echo "--- pvg teach (exit $teach_rc)"; cat /tmp/teach.out
  echo "--- pvg app (exit $app_rc)"; cat /tmp/app.out
  pvg_send_file teach.out /tmp/teach.out
  pvg_send_file app.out /tmp/app.out
  [ "$sim_rc" = 0 ] && [ "$teach_rc" = 0 ] && [ "$app_rc" = 0 ]
}

pvg_step teach.run -t 380 teach_run
