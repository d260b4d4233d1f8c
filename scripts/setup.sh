#!/usr/bin/env bash
# Installs every Debian 12 package the project needs (idempotent) and builds the release preset.
# Usage: scripts/setup.sh [--no-build]
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake ninja-build pkg-config git ccache
  libeigen3-dev cpputest libbenchmark-dev valgrind
  libtomlplusplus-dev libcli11-dev
  clang-14 libclang-rt-14-dev   # libFuzzer harnesses (tests/hal, tests/sim)
  python3 python3-matplotlib
  # CAN: can-utils (candump logs), python-can and canmatrix (read the project's logs and DBC)
  can-utils python3-can python3-canmatrix
  # the vcan VM test (tests/vm): emulator, initramfs tools, static BusyBox, candump, apt's downloader
  qemu-system-x86 busybox-static cpio xz-utils zstd binutils apt
  # the controller board VMs (tests/vm): iproute2's ip and tc configure the emulated CAN links;
  # the arm64 board boots in qemu-system-aarch64 (package qemu-system-arm, listed below)
  iproute2
  # the physics check (tools/physics): MuJoCo 2.2.2; its CMake config lists libqhull-dev's headers
  libmujoco-dev libqhull-dev
)
# Cross targets (scripts/cross_check.sh): Linux cross compilers with qemu-user, bare-metal Cortex-M
# with qemu-system-arm, and CppUTest for the Linux targets through Debian multiarch.
packages+=(
  g++-aarch64-linux-gnu g++-arm-linux-gnueabihf qemu-user-static
  gcc-arm-none-eabi libnewlib-arm-none-eabi libnewlib-dev libstdc++-arm-none-eabi-dev qemu-system-arm
  libcpputest-dev:arm64 libcpputest-dev:armhf
  libtomlplusplus-dev:arm64   # cmpc-fw / cmpc-plant for aarch64 (preset aarch64-linux-tools)
)
foreign_architectures=(arm64 armhf)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  sudo_cmd=""
  [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
  echo "setup: installing ${missing[*]}"
  # The :arm64/:armhf packages need their architectures known to dpkg before apt-get update.
  for arch in "${foreign_architectures[@]}"; do
    dpkg --print-foreign-architectures | grep -qx "$arch" || $sudo_cmd dpkg --add-architecture "$arch"
  done
  $sudo_cmd apt-get update
  # env, not a prefix assignment: sudo would drop the variable.
  $sudo_cmd env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends "${missing[@]}"
else
  echo "setup: all Debian packages present"
fi

if [ "${1:-}" != "--no-build" ]; then
  cmake --preset host-release
  cmake --build --preset host-release
fi
