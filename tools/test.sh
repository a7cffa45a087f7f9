#!/usr/bin/env bash
# The whole test suite: unit and property tests under ASan + UBSan, the release
# build's tests, the SocketCAN tests in a VM, and the Cortex-M cross builds of the core.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)

echo "== host-debug (ASan + UBSan): build and test"
bash tools/build.sh host-debug
ctest --preset host-debug -j "$jobs"

echo "== host-release: build and test"
bash tools/build.sh host-release
ctest --preset host-release -j "$jobs" -LE vm

echo "== SocketCAN on a real Linux CAN stack: Debian's kernel with vcan under QEMU (docs/socketcan-vm.md)"
ctest --preset host-release -j "$jobs" -L vm

echo "== cortex-m4f: cross build of the core"
bash tools/build.sh cortex-m4f

echo "== cortex-m3: cross build of the fixed-point core; no soft float on its tick path"
bash tools/build.sh cortex-m3
bash tools/check_soft_float.sh build/cortex-m3

echo "== fuzz: image validator, libFuzzer + ASan + UBSan, 60 s"
bash tools/fuzz.sh 60
