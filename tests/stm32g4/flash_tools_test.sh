#!/usr/bin/env bash
# pvg slots and tools/flash.sh without a board: the slot area holds the image at slot A's
# start (bank 2's first byte) and is the size of bank 2; flash.sh --dry-run programs the
# firmware into bank 1 and the slots at 0x08040000, then resets.
set -euo pipefail
pvg=$1 src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$pvg" pack --guides "$src/host/data/guides/two_guides.json" --sequence 1 --created 0 -o "$tmp/g.img" >/dev/null
"$pvg" slots "$tmp/g.img" -o "$tmp/slots.bin"
[[ $(stat -c %s "$tmp/slots.bin") -eq 262144 ]] || { echo "slot area is not bank 2's 256 KiB"; exit 1; }
cmp -n "$(stat -c %s "$tmp/g.img")" "$tmp/g.img" "$tmp/slots.bin" || { echo "slot A does not start with the image"; exit 1; }
# A damaged image is refused with the validator's reason and nothing is written.
cp "$tmp/g.img" "$tmp/bad.img"
byte=$(od -An -tu1 -j 700 -N 1 "$tmp/g.img" | tr -d ' ')   # inside a Gaussian: one bit flipped
printf "\\$(printf '%03o' $((byte ^ 16)))" | dd of="$tmp/bad.img" bs=1 seek=700 conv=notrunc 2>/dev/null
cmp -s "$tmp/g.img" "$tmp/bad.img" && { echo "the damage did not change the image"; exit 1; }
if "$pvg" slots "$tmp/bad.img" -o "$tmp/bad.bin" 2>"$tmp/err"; then echo "a damaged image was accepted"; exit 1; fi
grep -q "rejected by the validator" "$tmp/err" || { cat "$tmp/err"; exit 1; }
[[ ! -e "$tmp/bad.bin" ]] || { echo "a refused image left a file"; exit 1; }
out=$(PVG="$pvg" bash "$src/tools/flash.sh" --dry-run --image "$tmp/g.img")
grep -q "program.*pvg_g474_app.elf.*verify" <<<"$out" || { echo "$out"; exit 1; }
grep -q "program.*0x08040000.*verify" <<<"$out" || { echo "$out"; exit 1; }
grep -q "reset.*run" <<<"$out" || { echo "$out"; exit 1; }
echo "pvg slots and flash.sh --dry-run: ok"
