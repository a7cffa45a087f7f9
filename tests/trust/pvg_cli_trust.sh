#!/usr/bin/env bash
# The signing commands end to end, as a user runs them (issue 19 items 2-3): each case runs
# the real binary in a fresh folder and checks the exit code, the message, the files'
# modes and that nothing is lost.   usage: pvg_cli_trust.sh PVG DATA_DIR CASE
set -uo pipefail
pvg=$1 data=$2 case=$3
case_prefix=trust
source "$(dirname "${BASH_SOURCE[0]}")/../cli/case_lib.sh"
guides=$data/guides/two_guides.json
pack() { "$pvg" pack --guides "$guides" --sequence 5 --created 1700000000 "$@" >/dev/null || fail "pack $*"; }

# A board provisioned with key a; images unsigned, signed by a (security version 3), by b.
setup() {
  "$pvg" keygen -o a.key >/dev/null || fail "keygen a"
  "$pvg" keygen -o b.key >/dev/null || fail "keygen b"
  "$pvg" provision -o board.keys --key a.key.pub >/dev/null || fail "provision"
  pack -o unsigned.img
  pack -o a.img --sign a.key --security-version 3
  pack -o b.img --sign b.key --security-version 3
}

case $case in
  keygen_modes_and_no_overwrite)
    expect 0 "wrote k \(private key, mode 0600\) and k.pub \(public key\): key id [0-9a-f]{16}" "$pvg" keygen -o k
    [[ $(stat -c %a k) == 600 ]] || fail "private key mode $(stat -c %a k)"
    grep -q "BEGIN PRIVATE KEY" k || fail "k is not a PEM private key"
    grep -q "BEGIN PUBLIC KEY" k.pub || fail "k.pub is not a PEM public key"
    cp k k.copy
    expect 1 "k: exists; pvg keygen never replaces a key" "$pvg" keygen -o k
    cmp -s k k.copy || fail "the key was replaced"
    # OpenSSL reads both (the formats are the standard ones).
    if command -v openssl >/dev/null; then
      openssl pkey -in k -noout 2>/dev/null || fail "openssl cannot read k"
      openssl pkey -pubin -in k.pub -noout 2>/dev/null || fail "openssl cannot read k.pub"
    fi
    ;;
  mac_keygen_and_provision)
    expect 0 "wrote m.key \(host-command MAC key, 32 bytes, mode 0600\)" "$pvg" keygen --mac -o m.key
    [[ $(stat -c %a m.key) == 600 && $(stat -c %s m.key) == 32 ]] || fail "MAC key mode/size $(stat -c '%a %s' m.key)"
    cp m.key m.copy
    expect 1 "m.key: exists; pvg keygen never replaces a key" "$pvg" keygen --mac -o m.key
    cmp -s m.key m.copy || fail "the MAC key was replaced"
    "$pvg" keygen --mac -o n.key >/dev/null || fail keygen
    cmp -s m.key n.key && fail "two MAC keys are the same"
    expect 0 "wrote board.keys: key area with 0 key\(s\) and the host-command MAC key" "$pvg" provision -o board.keys --mac-key m.key
    # The key sits at offset 136 of the area (docs/image-format.md, "The board's key area").
    cmp -s <(dd if=board.keys bs=1 skip=136 count=32 2>/dev/null) m.key || fail "the MAC key is not at offset 136"
    expect 2 "refused: the key area is already provisioned" "$pvg" provision -o board.keys --mac-key n.key
    ;;
  provision_written_once)
    "$pvg" keygen -o a.key >/dev/null && "$pvg" keygen -o b.key >/dev/null || fail keygen
    expect 0 "wrote board.keys: key area with 1 key\(s\)" "$pvg" provision -o board.keys --key a.key.pub
    [[ $(stat -c %s board.keys) == 256 ]] || fail "key area size $(stat -c %s board.keys)"
    cp board.keys board.copy
    expect 0 "already provisioned with these keys; unchanged" "$pvg" provision -o board.keys --key a.key.pub
    expect 2 "refused: the key area is already provisioned with other keys \(written once\); left untouched" \
      "$pvg" provision -o board.keys --key b.key.pub
    cmp -s board.keys board.copy || fail "the key area was changed"
    printf 'x' | dd of=board.keys bs=1 seek=100 conv=notrunc 2>/dev/null
    cp board.keys damaged.copy
    expect 2 "refused: the key area holds a damaged record" "$pvg" provision -o board.keys --key a.key.pub
    cmp -s board.keys damaged.copy || fail "the damaged key area was changed"
    expect 1 "--key a.key.pub: the same key as a.key.pub" "$pvg" provision -o new.keys --key a.key.pub --key a.key.pub
    head -c 31 /dev/zero >short.mac
    expect 1 "--mac-key short.mac: 31 bytes; the MAC key is exactly 32" "$pvg" provision -o new.keys --key a.key.pub --mac-key short.mac
    [[ ! -e new.keys ]] || fail "new.keys written"
    ;;
  inspect_signed_against_the_board)
    setup
    expect 0 "signature: Ed25519, key id [0-9a-f]{16}: valid, by a key the board trusts" "$pvg" inspect a.img --keys board.keys
    expect 0 "security version 3" "$pvg" inspect a.img --keys board.keys
    expect 0 "valid \(self-consistent: .*no --keys given" "$pvg" inspect b.img
    expect 0 "signature: none \(unsigned, format 2\): none needed" "$pvg" inspect unsigned.img
    ;;
  inspect_refuses_unsigned)
    setup
    expect 2 "unsigned.img: rejected: the image is not signed, and the board has a signing key provisioned \[unsigned_image, code 93\] at byte 4" \
      "$pvg" inspect unsigned.img --keys board.keys
    ;;
  inspect_refuses_foreign_signed)
    setup
    expect 2 "b.img: rejected: the image is signed by a key the board does not trust \[unknown_signing_key, code 95\]" \
      "$pvg" inspect b.img --keys board.keys
    ;;
  inspect_refuses_bad_signature)
    setup
    # One byte of the params changed and the SHA-256 trailer recomputed: only the signature can tell.
    python3 - <<'PY' || fail "tamper"
import hashlib
b = bytearray(open("a.img", "rb").read())
b[1000] ^= 1
b[-32:] = hashlib.sha256(b[:-32]).digest()
open("tampered.img", "wb").write(b)
PY
    expect 2 "tampered.img: rejected: the image's Ed25519 signature does not verify: it was altered or forged \[bad_signature, code 96\]" \
      "$pvg" inspect tampered.img --keys board.keys
    expect 2 "\[bad_signature, code 96\]" "$pvg" inspect tampered.img  # without keys too: not self-consistent
    ;;
  inspect_refuses_rolled_back)
    setup
    expect 0 "security version 3, board counter 3" "$pvg" inspect a.img --keys board.keys --security-counter 3
    expect 2 "a.img: rejected: the image's security version is below the board's security counter \(rollback\) \[security_version_too_low, code 97\] at byte 56" \
      "$pvg" inspect a.img --keys board.keys --security-counter 4
    ;;
  inspect_json_names_the_signer)
    setup
    expect 0 "\"key_id\": \"[0-9a-f]{16}\"" "$pvg" inspect --json a.img --keys board.keys
    expect 0 "\"security_version\": 3" "$pvg" inspect --json a.img
    ;;
  pack_security_version_needs_a_key)
    expect 1 "--security-version 2: only a signed image carries a security version \(add --sign KEY\)" \
      "$pvg" pack --guides "$guides" --security-version 2 -o x.img
    [[ ! -e x.img ]] || fail "x.img written"
    printf 'not a key\n' >bad.key
    expect 1 "--sign bad.key: not a PEM private key" "$pvg" pack --guides "$guides" --sign bad.key -o x.img
    [[ ! -e x.img ]] || fail "x.img written"
    ;;
  pack_failed_sign_keeps_the_old_image)
    "$pvg" keygen -o a.key >/dev/null || fail keygen
    pack -o g.img --sign a.key
    cp g.img g.copy
    expect 1 "--sign a.key.pub: not a PEM private key" "$pvg" pack --guides "$guides" --sign a.key.pub -o g.img
    cmp -s g.img g.copy || fail "g.img was changed"
    ;;
  unsigned_pack_is_format_2)
    pack -o u.img
    expect 0 "header: format 2, header 64 B, total 1876 B" "$pvg" inspect u.img
    ;;
  train_signs)
    "$pvg" keygen -o a.key >/dev/null && "$pvg" provision -o board.keys --key a.key.pub >/dev/null || fail setup
    "$pvg" train "$data/demos" -o t.json -o t.img --gaussians 2 --restarts 1 --samples 20 --no-progress \
      --created 1700000000 --sequence 1 --sign a.key --security-version 7 >/dev/null || fail "train --sign"
    expect 0 "security version 7.*signature: Ed25519, key id [0-9a-f]{16}: valid, by a key the board trusts" \
      bash -c "'$pvg' inspect t.img --keys board.keys | tr '\n' ' '"
    ;;
  sim_boots_signed_refuses_the_rest)
    setup
    expect 0 "summary: 1 episodes, completed 1" "$pvg" sim --image a.img --keys board.keys --scenario task --episodes 1
    expect 1 "boot failed.*\[unsigned_image, code 93\]" "$pvg" sim --image unsigned.img --keys board.keys --episodes 1
    expect 1 "boot failed.*\[unknown_signing_key, code 95\]" "$pvg" sim --image b.img --keys board.keys --episodes 1
    expect 0 "summary: 1 episodes" "$pvg" sim --image unsigned.img --scenario task --episodes 1  # a board without keys
    ;;
  *) fail "unknown case" ;;
esac
echo "PASS [$case]"
