# Guest script of the "upload" VM group (busybox sh; helpers: tools/vm/guest-lib.sh).
# The image upload over a real Linux CAN bus: `pvg drives` and `pvg app` as separate
# processes on vcan0, booting sequence 1; while the app runs its closed loop, `pvg
# upload` sends it sequence 2 (committed as the trial image), then sequence 1 again
# (refused: not newer, exit 2 with the app's reason). The app runs with --stop-on-fault:
# its exit code 0 says no fault latched during the uploads. upload.authenticated: the app
# with a key area holding a MAC key (docs/can-protocol.md, "Authenticated commands"): a
# plain upload is refused as unauthenticated (exit 2), the same upload with --mac-key is
# committed.

IMAGE=/pvg/data/system.pvgimg
NEWER=/pvg/data/upload.pvgimg
LIMITS=87,87,87,87,12,12,12  # the bundled robot's URDF efforts [N m]

upload_run() {
  rm -f /tmp/drives-ready /tmp/app-running
  /pvg/bin/pvg drives --can vcan0 --image "$IMAGE" --profile pvg-e2e --rated-torque "$LIMITS" --rt-priority 20 \
    --ready-file /tmp/drives-ready >/tmp/drives.out 2>&1 &
  drives=$!
  if ! pvg_wait_for_file /tmp/drives-ready 5; then
    echo "pvg drives never became ready:"; cat /tmp/drives.out; kill "$drives"; return 1
  fi
  /pvg/bin/pvg app --can vcan0 --image "$IMAGE" --profile pvg-e2e --torque-limits "$LIMITS" --ticks 3000 --stop-on-fault \
    --rt-priority 10 --ready-file /tmp/app-running >/tmp/app.out 2>&1 &
  app=$!
  if ! pvg_wait_for_file /tmp/app-running 10; then
    echo "pvg app never reached running"; kill "$app" "$drives"; wait; cat /tmp/app.out /tmp/drives.out; return 1
  fi
  /pvg/bin/pvg upload --can vcan0 "$NEWER" >/tmp/upload.out 2>/tmp/upload.err
  upload_rc=$?
  /pvg/bin/pvg upload --can vcan0 "$IMAGE" >/tmp/refused.out 2>/tmp/refused.err
  refused_rc=$?
  wait "$app"
  app_rc=$?
  kill -TERM "$drives"
  wait "$drives"
  echo "--- pvg upload $NEWER (exit $upload_rc)"; cat /tmp/upload.err /tmp/upload.out
  echo "--- pvg upload $IMAGE (exit $refused_rc)"; cat /tmp/refused.err /tmp/refused.out
  echo "--- pvg app (exit $app_rc)"; cat /tmp/app.out
  [ "$upload_rc" = 0 ] || { echo "the upload failed"; return 1; }
  [ "$refused_rc" = 2 ] || { echo "the older image was not refused with exit 2"; return 1; }
  grep -q "not newer" /tmp/refused.err || { echo "the refusal does not give the app's reason"; return 1; }
  grep -q "upload committed to slot 1" /tmp/app.out || { echo "the app did not commit"; return 1; }
  [ "$app_rc" = 0 ] || { echo "the app latched a fault"; return 1; }
}

pvg_step upload.run -t 60 upload_run

authenticated_run() {
  rm -f /tmp/drives-ready /tmp/app-running /tmp/boots
  /pvg/bin/pvg drives --can vcan0 --image "$IMAGE" --profile pvg-e2e --rated-torque "$LIMITS" --rt-priority 20 \
    --ready-file /tmp/drives-ready >/tmp/drives.out 2>&1 &
  drives=$!
  if ! pvg_wait_for_file /tmp/drives-ready 5; then
    echo "pvg drives never became ready:"; cat /tmp/drives.out; kill "$drives"; return 1
  fi
  /pvg/bin/pvg app --can vcan0 --image "$IMAGE" --profile pvg-e2e --torque-limits "$LIMITS" --ticks 3000 --stop-on-fault \
    --keys /pvg/data/upload.keys --boot-counter /tmp/boots --rt-priority 10 --ready-file /tmp/app-running \
    >/tmp/app.out 2>&1 &
  app=$!
  if ! pvg_wait_for_file /tmp/app-running 10; then
    echo "pvg app never reached running"; kill "$app" "$drives"; wait; cat /tmp/app.out /tmp/drives.out; return 1
  fi
  /pvg/bin/pvg upload --can vcan0 "$NEWER" >/tmp/plain.out 2>/tmp/plain.err
  plain_rc=$?
  /pvg/bin/pvg upload --can vcan0 --mac-key /pvg/data/upload.mac "$NEWER" >/tmp/upload.out 2>/tmp/upload.err
  upload_rc=$?
  wait "$app"
  app_rc=$?
  kill -TERM "$drives"
  wait "$drives"
  echo "--- pvg upload $NEWER, plain (exit $plain_rc)"; cat /tmp/plain.err /tmp/plain.out
  echo "--- pvg upload --mac-key $NEWER (exit $upload_rc)"; cat /tmp/upload.err /tmp/upload.out
  echo "--- pvg app (exit $app_rc)"; cat /tmp/app.out
  [ "$plain_rc" = 2 ] || { echo "the plain upload was not refused with exit 2"; return 1; }
  grep -q "unauthenticated" /tmp/plain.err || { echo "the refusal does not say unauthenticated"; return 1; }
  [ "$upload_rc" = 0 ] || { echo "the authenticated upload failed"; return 1; }
  grep -q "boot epoch 1" /tmp/app.out || { echo "the app did not start authenticated commands at epoch 1"; return 1; }
  grep -q "upload committed to slot 1" /tmp/app.out || { echo "the app did not commit"; return 1; }
  grep -q "command_unauthenticated=1 " /tmp/app.out || { echo "the plain begin was not counted"; return 1; }
  [ "$app_rc" = 0 ] || { echo "the app latched a fault"; return 1; }
}

pvg_step upload.authenticated -t 60 authenticated_run
