#!/usr/bin/env bash
# Footprint and forbidden-symbol check of a Cortex-M firmware ELF.
#
#   tools/firmware-footprint.sh [--allow-soft-float] [--allow-soft-double] [--top N] IMAGE.elf
#
# Prints arm-none-eabi-size (flash = text + data, RAM = data + bss, stack included), the
# main stack's size, and with --top N the N largest symbols by RAM (.data, .bss) and by
# flash (code, constants, .data's initial image), from nm --size-sort. It fails (exit 1) when the image contains anything the firmware must not: the heap
# (malloc & co, _sbrk), operator new/delete, C++ exception or RTTI runtime (__cxa_*,
# _Unwind_*), the printf family, or soft-double arithmetic (__aeabi_d*, libgcc *df*).
# --allow-soft-float also accepts single-precision soft float (__aeabi_f*), for a float
# core on an FPU-less part. --allow-soft-double accepts soft double, for the fixed-point
# firmware on an FPU-less part, whose image loader converts the model once at boot in
# double (core/include/pvg/fixed/load.hpp); tools/check_soft_float.sh proves that its
# tick path has no soft-float or soft-double call.
set -euo pipefail

usage="usage: firmware-footprint.sh [--allow-soft-float] [--allow-soft-double] [--top N] IMAGE.elf"
allow_soft_float=0 allow_soft_double=0 top=0
while [[ ${1:-} == --* ]]; do
  case $1 in
    --allow-soft-float) allow_soft_float=1 ;;
    --allow-soft-double) allow_soft_double=1 ;;
    --top)
      [[ ${2:-} =~ ^[0-9]+$ ]] || { echo "firmware-footprint.sh: --top needs a count" >&2; exit 2; }
      top=$2
      shift ;;
    *) echo "firmware-footprint.sh: unknown option $1" >&2; exit 2 ;;
  esac
  shift
done
[[ $# -eq 1 ]] || { echo "$usage" >&2; exit 2; }
elf=$1
nm=arm-none-eabi-nm
size=arm-none-eabi-size

read -r text data bss _ < <($size -B "$elf" | tail -n 1)
echo "$(basename "$elf"): flash $((text + data)) B (text $text, data $data), RAM $((data + bss)) B (data $data, bss+stacks $bss)"

# The linker script's stack symbols (absent from an ELF not linked by this project's scripts).
read -r stack_limit stack_top < <($nm "$elf" | awk '
  $3 == "__main_stack_limit" { l = $1 } $3 == "__main_stack_top" { t = $1 }
  END { if (l != "" && t != "") print l, t }') || true
[[ -n ${stack_limit:-} ]] && stack_limit=$((16#$stack_limit)) stack_top=$((16#$stack_top))
if [[ -n ${stack_limit:-} && -n ${stack_top:-} ]]; then
  echo "$(basename "$elf"): main stack $((stack_top - stack_limit)) B (in bss+stacks)"
fi

if ((top > 0)); then
  # nm's System V format names each symbol's section: RAM is .data and .bss, flash is
  # code and constants plus .data's initial image. Sizes in hex; names may hold '|'.
  sized=$($nm -C -S --format=sysv "$elf" | awk -F'|' 'NF >= 7 && $(NF-2) ~ /[0-9a-f]/ {
    name = $1; for (i = 2; i <= NF - 6; ++i) name = name "|" $i
    sub(/ +$/, "", name); gsub(/ /, "", $NF); gsub(/ /, "", $(NF-2))
    print $NF "\t" $(NF-2) "\t" name }')
  table() {  # table SECTION-REGEX: the top sized symbols of those sections, largest first
    local section size name
    while IFS=$'\t' read -r section size name; do
      ((${#name} > 90)) && name="${name:0:87}..."
      printf '%d\t%s\n' $((16#$size)) "$name"
    done < <(grep -E "^($1)"$'\t' <<<"$sized") | sort -t$'\t' -k1,1nr | awk -v n="$top" 'NR <= n' |
      while IFS=$'\t' read -r size name; do printf '  %7d  %s\n' "$size" "$name"; done
  }
  echo "top $top symbols by RAM (B):"
  table '\.data|\.bss'
  echo "top $top symbols by flash (B):"
  table '\.vectors|\.text|\.rodata|\.data|\.pvg_image_flash'
fi

forbidden=(
  '^_?_?(malloc|calloc|realloc|free|memalign|aligned_alloc|posix_memalign)(_r)?$'
  '^_malloc_r$|^_free_r$|^_sbrk(_r)?$|^__malloc_'
  '^_Zn[wa]'            # operator new, new[]
  '^_Zd[la]'            # operator delete, delete[]
  '^__cxa_'             # C++ runtime: exceptions, guards, atexit, pure virtual
  '^_Unwind_|^__gxx_personality|^__aeabi_unwind'
  '^_?_?(v?(f|s|sn|as|d)?i?printf)(_r)?$|^_?_?s?v?fi?printf|^_printf_|^_svfi?printf'
)
if ((!allow_soft_double)); then
  forbidden+=('^__aeabi_(d[a-z0-9]+|f2d|i2d|ui2d|l2d|ul2d)$'
              '^__(add|sub|mul|div|neg)df3$|^__(extendsfdf2|truncdfsf2)$|^__(fix|fixuns)df|^__float(un)?[sd]idf$|^__(eq|ne|lt|le|gt|ge|un)df2$')
fi
if ((!allow_soft_float)); then
  forbidden+=('^__aeabi_(f[a-z0-9]+|i2f|ui2f|l2f|ul2f)$' '^__(add|sub|mul|div|neg)sf3$')
fi

symbols=$($nm --format=just-symbols "$elf" | sort -u)
status=0
for pattern in "${forbidden[@]}"; do
  hits=$(grep -E -- "$pattern" <<<"$symbols" || true)
  if [[ -n $hits ]]; then
    echo "$(basename "$elf"): forbidden symbols (/$pattern/):" $hits >&2
    status=1
  fi
done
((status == 0)) && echo "$(basename "$elf"): no heap, new, C++ runtime or printf;" \
  "$( ((allow_soft_double)) && echo 'soft double allowed (boot-time loader)' || echo 'no soft double')," \
  "$( ((allow_soft_float)) && echo 'soft float allowed' || echo 'no soft float')"
exit $status
