#!/usr/bin/env bash
# Installs the Debian packages that pvg's build, tools and tests need.
# Idempotent: checks each package first, installs only what is missing, and runs
# `apt-get update` only when something is missing. Safe to run on every build.
set -euo pipefail

packages=(
  # build
  cmake ninja-build g++ pkg-config ccache
  # core
  libeigen3-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # profiling (the profiles in docs/timing.md and docs/simulation.md: callgrind, perf)
  valgrind linux-perf
  # reference kinematics for tests (never linked into core)
  liburdfdom-dev liborocos-kdl-dev
  # the URDF XML checks before urdfdom reads a file (urdfdom's own parser)
  libtinyxml-dev
  # host tools
  nlohmann-json3-dev libcli11-dev libssl-dev
  # Cortex-M cross build and QEMU
  gcc-arm-none-eabi libstdc++-arm-none-eabi-newlib libnewlib-arm-none-eabi qemu-system-arm
  # fuzzing
  clang libfuzzer-14-dev
  # simulation and plots
  libmujoco-dev libqhull-dev gnuplot-nox  # (MuJoCo's CMake config names qhull's headers)
  # scikit-learn for Debian's /usr/bin/python3: tests/train/peer_sklearn.py checks EM against it
  python3-sklearn
  # `import pvg` (host/python, docs/python.md): pybind11, and numpy, pytest and matplotlib
  # for its tests and example, all for Debian's /usr/bin/python3
  pybind11-dev python3-numpy python3-pytest python3-matplotlib
  # SocketCAN tests in a VM: QEMU boots Debian's kernel (fetched by tools/vm/prepare.sh)
  # with an initramfs of busybox, the CAN modules and can-utils
  qemu-system-x86 busybox-static can-utils kmod cpio
)

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done

if ((${#missing[@]} == 0)); then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi

echo "setup: installing ${missing[*]}"
sudo_cmd=()
[[ $(id -u) -eq 0 ]] || sudo_cmd=(sudo)
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -q
"${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
