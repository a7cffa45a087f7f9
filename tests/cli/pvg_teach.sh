#!/usr/bin/env bash
# `pvg teach` with a signed running image (issue 18): it repacks the running image with the
# key given (Ed25519 signs deterministically, so the right key gives the same bytes) before
# it goes on the bus, and the new image is signed with the same key and security version.
# The bus part runs in the VM (tests/vm/teach.vm.sh); here the checks before it.
#   usage: pvg_teach.sh PVG DATA_DIR CASE
set -uo pipefail
pvg=$1 data=$2 case=$3
case_prefix=teach
source "$(dirname "${BASH_SOURCE[0]}")/case_lib.sh"
one_guide_set "$data/guides/two_guides.json" one.json
"$pvg" keygen -o a.key >/dev/null || fail "keygen a"
"$pvg" keygen -o b.key >/dev/null || fail "keygen b"
"$pvg" pack --guides one.json -o s.img --mode soft --sequence 1 --created 1700000000 --sign a.key \
  --security-version 2 >/dev/null || fail "pack"
teach() { "$pvg" teach --can pvgnocan9 --image s.img --guides one.json "$@"; }

case $case in
  signed_image_needs_its_key)
    expect 1 "s.img: a signed image \(key id [0-9a-f]{16}\): give --sign" teach
    ;;
  another_key_is_refused)
    expect 1 "was not packed from one.json and .* and signed with b.key" teach --sign b.key
    ;;
  its_key_passes_the_repack_check)
    # Past the check, the next step opens the interface (absent here, and no AF_CAN on
    # this machine's kernel): the error names it, not the image.
    expect 1 "pvgnocan9" teach --sign a.key
    out=$(teach --sign a.key 2>&1)
    grep -q "not packed from" <<<"$out" && fail "the right key was refused: $out"
    ;;
  *) fail "unknown case" ;;
esac
echo "PASS [$case]"
