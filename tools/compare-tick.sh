#!/usr/bin/env bash
# Is the engine's tick the same machine code on two Cortex-M images? Used to carry the QEMU
# M4F board's instruction counts (mps2-an386, -icount) over to the NUCLEO-G474RE, whose
# core (Cortex-M4F, FPv4-SP) and compiler flags are the same: CI compares the controller
# app's images (pvg_app_test.elf on QEMU, pvg_g474_app.elf on the part). Compare images
# whose translation units call the engine alike: GCC's inlining inside the tick depends on
# what else in its file calls the same helpers (the timing image, which also swaps guides,
# allocates registers differently from the app's).
#
#   tools/compare-tick.sh A.elf B.elf [FUNCTION]
#
# FUNCTION defaults to the float engine's tick. Every function the tick calls is compared
# too (the libm and Eigen code it runs), recursively, by name. Addresses differ between
# the images (the G4's flash is at 0x0800 0000, the MPS2's code SRAM at 0): branch and
# call targets are compared by the symbol they name, literal-pool loads by the value they
# load when it is a constant and by the symbol when it is an address. Prints the number of
# instructions compared and exits 0 when they are identical, 1 with the first difference
# (2: the function is not in both images). A literal-pool word that is an address is
# compared by the object it points into (and the offset), or, where no object is there
# (merged strings), by the section; small words (< 1024) are constants.
set -euo pipefail
a=$1 b=$2
func=${3:-'pvg::GuideEngine<float, pvg::Limits<8, 16, 7> >::tick('}
objdump=${OBJDUMP:-arm-none-eabi-objdump}
nm=${NM:-arm-none-eabi-nm}


# The mangled name of the first symbol whose demangled name starts with $2.
mangled() {
  paste -d '\t' <("$nm" "$1" | awk '{print $NF}') <("$nm" -C "$1" | cut -d' ' -f3-) |
    awk -F '\t' -v f="$2" '!done && index($2, f) == 1 { print $1; done = 1 }'
}

# The normalised listing of one function: mnemonic and operands, targets by name, and a
# literal-pool word that is the address of a data symbol replaced by that symbol's name.
listing() {
  local symbols sections
  symbols=$("$nm" -S "$1" | awk 'NF == 4 && $3 ~ /^[dDbBrRtT]$/ { print $1, $2, $4 }')  # sized objects only
  sections=$("$objdump" -h "$1" | awk '$1 ~ /^[0-9]+$/ { print $4, $3, $2 }')       # VMA size name
  "$objdump" -d --no-show-raw-insn --disassemble="$2" "$1" |
    awk -v symbols="$symbols" -v sections="$sections" '
      function hex(s,    i, c, v) {
        s = tolower(s); sub(/^0x/, "", s); v = 0
        for (i = 1; i <= length(s); ++i) { c = index("0123456789abcdef", substr(s, i, 1)); if (c == 0) return -1; v = v * 16 + c - 1 }
        return v
      }
      BEGIN {
        n = split(symbols, lines, "\n")
        for (i = 1; i <= n; ++i) { split(lines[i], f, " "); start[i] = hex(f[1]); size[i] = hex(f[2]); name[i] = f[3] }
        m = split(sections, slines, "\n")
        for (i = 1; i <= m; ++i) { split(slines[i], f, " "); sstart[i] = hex(f[1]); ssize[i] = hex(f[2]); sname[i] = f[3] }
      }
      /^ *[0-9a-f]+:\t/ {
        sub(/^ *[0-9a-f]+:\t/, "");
        sub(/\t?@ .*$/, "");                    # literal-pool comments
        gsub(/[ \t][0-9a-f]+ </, " <");         # absolute targets before their <symbol>
        gsub(/<[^>+]+\+0x[0-9a-f]+>/, "<+>");  # offsets inside a function
        if ($1 == ".word") {                    # an address inside an object: the object and offset
          v = hex($2); if (v < 1024) { print; next }  # a small constant (0.0f, counts), not an address
          found = 0
          for (i = 1; i <= n; ++i) if (v >= start[i] && v < start[i] + size[i]) { $2 = "<" name[i] "+" (v - start[i]) ">"; found = 1; break }
          # No object there (a merged string or constant): only that it points into this section.
          if (!found) for (i = 1; i <= m; ++i) if (v >= sstart[i] && v < sstart[i] + ssize[i]) { $2 = "<address in " sname[i] ">"; break }
        }
        print }'
}

ma=$(mangled "$a" "$func")
mb=$(mangled "$b" "$func")
[[ -n "$ma" && -n "$mb" && "$ma" == "$mb" ]] || { echo "compare-tick: $func not found in both images" >&2; exit 2; }
la=$(mktemp) lb=$(mktemp)
trap 'rm -f "$la" "$lb"' EXIT

# Breadth first over the call graph from the tick: each function once, by its symbol.
queue=("$ma") seen=" $ma " total=0 functions=0
while ((${#queue[@]} > 0)); do
  f=${queue[0]}
  queue=("${queue[@]:1}")
  listing "$a" "$f" > "$la"
  listing "$b" "$f" > "$lb"
  n=$(grep -c . "$la" || true)
  [[ "$n" -gt 0 ]] || { echo "compare-tick: nothing disassembled for $f" >&2; exit 2; }
  if ! diff -q "$la" "$lb" >/dev/null; then
    echo "compare-tick: $(echo "$f" | c++filt) differs between $(basename "$a") and $(basename "$b"):"
    diff "$la" "$lb" | head -20 || true
    exit 1
  fi
  total=$((total + n))
  functions=$((functions + 1))
  for callee in $(grep -oE '(bl|b\.w|b)[[:space:]]+<[^>+]+>' "$la" | sed -E 's/.*<([^>]+)>/\1/' | sort -u); do
    [[ "$seen" == *" $callee "* ]] && continue
    seen+="$callee "
    queue+=("$callee")
  done
done
echo "compare-tick: $func and the $((functions - 1)) functions it calls: $total instructions (literal pools" \
     "included), identical in $(basename "$a") and $(basename "$b")"
