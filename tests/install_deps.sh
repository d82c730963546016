#!/usr/bin/env bash
# Installs what building, running and testing needs on Debian 12 (root, or via sudo).
# Idempotent: apt-get skips what is already there.
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
packages=(
  cmake make g++ libeigen3-dev          # build
  libgtest-dev libgmock-dev libbenchmark-dev  # tests and benchmarks
  python3 python3-matplotlib            # rov_sim plots
  clang-format                          # style check
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing: ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
