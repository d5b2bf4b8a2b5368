#!/usr/bin/env bash
# Installs the Debian packages visforce needs, if any are missing. As root it runs
# `apt-get install -y`; otherwise it prints the exact command to run and fails.
set -euo pipefail

PACKAGES=(
  cmake ninja-build g++ make pkg-config
  libeigen3-dev libgtest-dev libgmock-dev libbenchmark-dev
  libtomlplusplus-dev libcli11-dev nlohmann-json3-dev
  gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib binutils-arm-none-eabi
  qemu-system-arm
  python3 python3-numpy python3-matplotlib
  valgrind clang libclang-rt-14-dev
  can-utils
)
# Optional: only for the OpenCV baseline in bench_vision (test/timing). Their absence never
# fails the setup; installing them may (a warning, the required install still stands).
OPTIONAL_PACKAGES=(
  libopencv-dev
)

install_optional() {
  local opt_missing=()
  for p in "${OPTIONAL_PACKAGES[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
      opt_missing+=("$p")
    fi
  done
  [ ${#opt_missing[@]} -eq 0 ] && return 0
  if [ "$(id -u)" -ne 0 ]; then
    echo "visforce setup: optional packages not installed (bench_vision's OpenCV baseline): ${opt_missing[*]}"
    return 0
  fi
  if ! apt-get install -y --no-install-recommends "${opt_missing[@]}"; then
    echo "visforce setup: warning: could not install the optional packages ${opt_missing[*]}"
  fi
  return 0
}

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  install_optional
  exit 0
fi

echo "visforce setup: missing Debian packages: ${missing[*]}"
if [ "$(id -u)" -ne 0 ]; then
  echo "visforce setup: run this as root, then try again:"
  echo "  sudo apt-get install -y ${missing[*]}"
  exit 1
fi

export DEBIAN_FRONTEND=noninteractive
if ! apt-get install -y --no-install-recommends "${missing[@]}"; then
  apt-get update
  apt-get install -y --no-install-recommends "${missing[@]}"
fi
install_optional
