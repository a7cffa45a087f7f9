#!/usr/bin/env bash
# Prepares the VM that the SocketCAN tests boot: Debian's linux-image-amd64 kernel
# (downloaded with apt, never installed), its uncompressed vmlinux, and a base
# initramfs with busybox, the CAN modules and can-utils. Idempotent and cached:
# a second run with the same inputs only checks and prints the directory.
#
# Usage: tools/vm/prepare.sh            prints the prepared directory on stdout
# Env:   PVG_VM_CACHE  cache folder (default ${XDG_CACHE_HOME:-~/.cache}/pvg/vm)
#
# The directory holds: kernel (vmlinux, or the bzImage when no PVH entry was found),
# base.cpio, kernel-release, manifest. Exit 0 when ready, 2 when something the VM
# needs cannot be had (missing host tool, no kernel package), with the reason on stderr.
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
cache=${PVG_VM_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/pvg/vm}
# Modules the tests need; dependencies (can-dev for vcan) are resolved by modprobe.
modules=(can can-raw can-dev vcan)
can_utils=(candump cansend cangen)
# Taken when there: the ISO-TP interop steps (socketcan.vm.sh) skip, saying so, without them.
optional_modules=(can-isotp)
optional_utils=(isotpsend isotprecv)

say() { echo "vm-prepare: $*" >&2; }
unavailable() {
  say "$*"
  exit 2
}

for tool in apt-get apt-cache dpkg-deb dpkg-query depmod modprobe cpio xz readelf flock sha256sum; do
  command -v "$tool" >/dev/null || unavailable "'$tool' not found (run tools/setup.sh)"
done
[[ -x /bin/busybox && "$(readelf -l /bin/busybox)" != *INTERP* ]] ||
  unavailable "/bin/busybox missing or not static (run tools/setup.sh: busybox-static)"
for tool in "${can_utils[@]}"; do
  command -v "$tool" >/dev/null || unavailable "'$tool' not found (run tools/setup.sh: can-utils)"
done

mkdir -p "$cache/debs"
exec 9>"$cache/lock"
flock 9  # one preparer at a time across worktrees and presets

as_root=()
[[ $(id -u) -eq 0 ]] || as_root=(sudo)
apt_opts=()
[[ $(id -u) -ne 0 ]] || apt_opts=(-o APT::Sandbox::User=root)

# ---- Which kernel: the package linux-image-amd64 depends on, at apt's candidate version.
resolve_kernel() {
  pkg=$(apt-cache depends linux-image-amd64 2>/dev/null |
    sed -n 's/^ *Depends: \(linux-image-[0-9][^ ]*-amd64\)$/\1/p' | head -n1)
  [[ -n "$pkg" ]] || return 1
  ver=$(apt-cache policy "$pkg" 2>/dev/null | sed -n 's/^ *Candidate: //p')
  [[ -n "$ver" && "$ver" != "(none)" ]]
}
# apt-cache takes seconds here; its answer only changes when apt's index files do, so
# it is remembered under their names, sizes and times.
lists_signature() { stat -c '%n %s %Y' /var/lib/apt/lists/*Packages* 2>/dev/null | sha256sum | cut -c1-16; }
resolve_and_remember() { resolve_kernel && echo "$(lists_signature) $pkg $ver" >"$cache/resolved"; }
if [[ -f "$cache/resolved" ]] && read -r sig pkg ver <"$cache/resolved" && [[ "$sig" == "$(lists_signature)" ]]; then
  :  # resolved before against the same index
elif ! resolve_and_remember; then
  say "apt does not know linux-image-amd64 yet: running apt-get update"
  "${as_root[@]}" apt-get update -q >&2 || true
  if ! resolve_and_remember; then
    if [[ -f "$cache/current/complete" ]]; then
      say "apt cannot resolve the kernel package; using the cached VM in $cache/current"
      readlink -f "$cache/current"
      exit 0
    fi
    unavailable "apt cannot resolve linux-image-amd64 to a kernel package (no network or no Debian sources?)"
  fi
fi
deb="$cache/debs/${pkg}_${ver//:/%3a}_amd64.deb"

# ---- Inputs of the base image. Any change rebuilds it; nothing else does.
key=$( {
  echo "kernel $pkg $ver"
  dpkg-query -W busybox-static can-utils libc6
  echo "modules ${modules[*]}"
  echo "can-utils ${can_utils[*]}"
  echo "optional ${optional_modules[*]} ${optional_utils[*]}"
  sha256sum "$here/prepare.sh" "$here/init" | cut -d' ' -f1
} | sha256sum | cut -c1-16)
out="$cache/base-$key"
if [[ -f "$out/complete" ]]; then
  touch "$out/complete"  # recently used: kept by the pruning below
  ln -sfn "base-$key" "$cache/current"
  echo "$out"
  exit 0
fi

# ---- Download (verified by apt against the signed archive index), never install.
if [[ ! -f "$deb" ]]; then
  say "downloading $pkg $ver with apt-get download"
  dl=$(mktemp -d "$cache/debs/dl.XXXXXX")
  if ! (cd "$dl" && apt-get download -q "${apt_opts[@]}" "$pkg=$ver" >&2); then
    rm -rf "$dl"
    unavailable "apt-get download $pkg=$ver failed"
  fi
  mv "$dl"/*.deb "$deb"
  rmdir "$dl"
fi

say "building the base image $out"
work=$(mktemp -d "$cache/build.XXXXXX")
trap 'rm -rf "$work"' EXIT
tree="$work/kernel"
root="$work/initramfs"
mkdir -p "$tree" "$root"/{bin,sbin,usr/bin,usr/sbin,lib/modules,etc/pvg,proc,sys,dev,tmp}

# Unpack only the bzImage and the module tree's CAN part and index files: the full
# package is 400 MB, the VM needs about 1 MB of it.
dpkg-deb --fsys-tarfile "$deb" | tar -x -C "$tree" --wildcards \
  './boot/vmlinuz-*' './lib/modules/*/modules.order' './lib/modules/*/modules.builtin*' \
  './lib/modules/*/kernel/net/can/*' './lib/modules/*/kernel/drivers/net/can/*'
release=$(basename "$(ls -d "$tree"/lib/modules/*)")
bzimage="$tree/boot/vmlinuz-$release"
[[ -f "$bzimage" ]] || unavailable "$deb has no /boot/vmlinuz-$release"
depmod -b "$tree" "$release"  # the .deb ships no modules.dep

# Modules in load order (dependencies first), each once.
: >"$root/etc/pvg/modules"
wanted=("${modules[@]}")
for m in "${optional_modules[@]}"; do
  if modprobe -d "$tree" -S "$release" --show-depends "$m" >/dev/null 2>&1; then
    wanted+=("$m")
  else
    say "the kernel has no module $m: the tests that need it will skip"
  fi
done
for m in "${wanted[@]}"; do
  modprobe -d "$tree" -S "$release" --show-depends "$m" | while read -r verb path _; do
    [[ "$verb" == insmod ]] || continue
    name=$(basename "$path")
    name=${name%.xz}
    grep -qxF "$name" "$root/etc/pvg/modules" && continue
    case "$path" in
      *.ko) cp "$path" "$root/lib/modules/$name" ;;
      *.ko.xz) xz -dc "$path" >"$root/lib/modules/$name" ;;  # busybox insmod wants plain .ko
      *) unavailable "module $path has a compression this script does not unpack" ;;
    esac
    echo "$name" >>"$root/etc/pvg/modules"
  done
done

# The uncompressed kernel boots in about half the time of the bzImage under TCG (no
# in-guest xz decompression). The bzImage header (boot protocol >= 2.08) says where the
# compressed payload is; its last 4 bytes are the uncompressed size.
extract_vmlinux() {
  local img=$1 dst=$2 setup_sects offset length size
  setup_sects=$(od -A n -t u1 -j $((0x1f1)) -N 1 "$img" | tr -d ' ')
  offset=$(od -A n -t u4 -j $((0x248)) -N 4 "$img" | tr -d ' ')
  length=$(od -A n -t u4 -j $((0x24c)) -N 4 "$img" | tr -d ' ')
  local start=$(((setup_sects + 1) * 512 + offset))
  size=$(od -A n -t u4 -j $((start + length - 4)) -N 4 "$img" | tr -d ' ')
  dd if="$img" iflag=skip_bytes,count_bytes skip="$start" count="$length" status=none |
    xz -dc --single-stream >"$dst" 2>/dev/null || return 1
  [[ $(stat -c %s "$dst") == "$size" ]] || return 1
  # QEMU loads an ELF kernel only through its PVH entry note (Xen note type 18).
  local notes
  notes=$(readelf -n "$dst" 2>/dev/null) || return 1
  [[ "$notes" == *"Unknown note type: (0x00000012)"* ]]
}
mkdir -p "$work/out"
if extract_vmlinux "$bzimage" "$work/out/kernel"; then
  kernel_kind=vmlinux
else
  say "could not extract a PVH-bootable vmlinux; booting the bzImage (slower)"
  cp "$bzimage" "$work/out/kernel"
  kernel_kind=bzImage
fi

# busybox and its applets (not the "busybox" entry itself: that link would replace the binary).
cp /bin/busybox "$root/bin/busybox"
/bin/busybox --list-full | while read -r applet; do
  [[ "$applet" == bin/busybox || -e "$root/$applet" ]] || ln -s /bin/busybox "$root/$applet"
done

# can-utils with the shared libraries and loader they need.
tools=("${can_utils[@]}")
for tool in "${optional_utils[@]}"; do
  if command -v "$tool" >/dev/null; then tools+=("$tool"); else say "can-utils has no $tool: the tests that need it will skip"; fi
done
for tool in "${tools[@]}"; do
  bin=$(command -v "$tool")
  cp "$bin" "$root/usr/bin/$tool"
  ldd "$bin" | grep -o '/[^ ]*' | while read -r lib; do
    mkdir -p "$root$(dirname "$lib")"
    cp -L "$lib" "$root$lib"
  done
done

install -m 0755 "$here/init" "$root/init"
(cd "$root" && find . -mindepth 1 | LC_ALL=C sort | cpio -o -H newc --reproducible --quiet) >"$work/out/base.cpio"
echo "$release" >"$work/out/kernel-release"
{
  echo "package $pkg $ver"
  echo "deb $(basename "$deb")"
  echo "kernel-release $release"
  echo "kernel $kernel_kind"
  echo "modules $(tr '\n' ' ' <"$root/etc/pvg/modules")"
  dpkg-query -W busybox-static can-utils libc6
} >"$work/out/manifest"
touch "$work/out/complete"

rm -rf "$out"
mv "$work/out" "$out"
ln -sfn "base-$key" "$cache/current"
# Keep the three most recently used base images (worktrees on different versions of
# these scripts share the cache and must not rebuild each other's away) and the kernel
# packages they were built from.
ls -1t "$cache"/base-*/complete | tail -n +4 | while read -r stamp; do rm -rf "$(dirname "$stamp")"; done
for old in "$cache"/debs/*.deb; do
  grep -qxF "deb $(basename "$old")" "$cache"/base-*/manifest || rm -f "$old"
done
say "ready: $(tr '\n' ';' <"$out/manifest")"
echo "$out"
