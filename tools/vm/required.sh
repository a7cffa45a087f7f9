# Whether the SocketCAN VM tests must run rather than be skipped (sourced by
# run-group.sh and result.sh). PVG_VM_REQUIRED=1/0 decides; otherwise CI decides:
# in CI a missing QEMU or kernel is a failure, on a developer's machine a skip.
pvg_vm_required() {
  case "${PVG_VM_REQUIRED:-}" in
    1 | true | yes) return 0 ;;
    0 | false | no) return 1 ;;
  esac
  [[ -n "${CI:-}" && "${CI}" != false && "${CI}" != 0 ]]
}

pvg_vm_required_why() {
  if [[ -n "${PVG_VM_REQUIRED:-}" ]]; then echo "PVG_VM_REQUIRED=$PVG_VM_REQUIRED"; else echo "CI=$CI"; fi
}
