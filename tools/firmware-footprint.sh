#!/usr/bin/env bash
# Footprint and forbidden-symbol check of a Cortex-M firmware ELF.
#
#   tools/firmware-footprint.sh [--allow-soft-float] [--allow-soft-double] IMAGE.elf
#
# Prints arm-none-eabi-size (flash = text + data, RAM = data + bss, stack included) and
# fails (exit 1) when the image contains anything the firmware must not: the heap
# (malloc & co, _sbrk), operator new/delete, C++ exception or RTTI runtime (__cxa_*,
# _Unwind_*), the printf family, or soft-double arithmetic (__aeabi_d*, libgcc *df*).
# --allow-soft-float also accepts single-precision soft float (__aeabi_f*), for a float
# core on an FPU-less part. --allow-soft-double accepts soft double, for the fixed-point
# firmware on an FPU-less part, whose image loader converts the model once at boot in
# double (core/include/pvg/fixed/load.hpp); tools/check_soft_float.sh proves that its
# tick path has no soft-float or soft-double call.
set -euo pipefail

allow_soft_float=0 allow_soft_double=0
while [[ ${1:-} == --allow-soft-* ]]; do
  case $1 in
    --allow-soft-float) allow_soft_float=1 ;;
    --allow-soft-double) allow_soft_double=1 ;;
    *) echo "firmware-footprint.sh: unknown option $1" >&2; exit 2 ;;
  esac
  shift
done
[[ $# -eq 1 ]] || { echo "usage: firmware-footprint.sh [--allow-soft-float] [--allow-soft-double] IMAGE.elf" >&2; exit 2; }
elf=$1
nm=arm-none-eabi-nm
size=arm-none-eabi-size

read -r text data bss _ < <($size -B "$elf" | tail -n 1)
echo "$(basename "$elf"): flash $((text + data)) B (text $text, data $data), RAM $((data + bss)) B (data $data, bss+stacks $bss)"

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
