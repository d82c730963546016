#!/usr/bin/env bash
# Installs what building, running and testing needs on Debian 12 (root, or via sudo).
# Idempotent: apt-get skips what is already there. Also makes the Python venv the tests
# use for independent protocol implementations (prints its path; see ROV_TEST_PYTHON).
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
packages=(
  cmake make g++ libeigen3-dev libtomlplusplus-dev rapidjson-dev   # build
  git                                                 # the firmware's version header: firmware/cmake/git_version.cmake and its test call git
  libgtest-dev libgmock-dev libbenchmark-dev          # tests and benchmarks
  python3 python3-matplotlib                          # rov_sim plots
  clang clang-format                                  # fuzzing (libFuzzer), style check
  python3-venv python3-nmea2 python3-can              # independent protocol peers for tests
  systemd passwd                                      # the systemd tier boots this systemd in a VM (useradd there)
  logrotate                                           # the systemd tier forces the package's logrotate job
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

# The dronecan reference stack, pymavlink (mavgen for the build, and the ground station of the
# tests) and MAVProxy come from PyPI, pinned; Debian's python is externally managed, so they
# go into a venv that also sees Debian's pynmea2 and python-can.
venv=${ROV_VENV:-${XDG_CACHE_HOME:-$HOME/.cache}/rov-venv}
if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c "import dronecan, pynmea2, can, MAVProxy; from importlib.metadata import version as v; assert v('pymavlink') == '2.4.49' and v('MAVProxy') == '1.8.75'" 2>/dev/null; then
  /usr/bin/python3 -m venv --system-site-packages "$venv"
  "$venv/bin/python" -m pip install -q --disable-pip-version-check "dronecan==1.0.27" "pymavlink==2.4.49" \
    "defusedxml==0.7.1" "pyserial==3.5" "pynmeagps==1.1.8"
  # MAVProxy without its optional GUI/map stack (vtk, opencv, a newer matplotlib and numpy
  # that would shadow Debian's): the console ground station needs only the packages above
  # and Debian's numpy.
  "$venv/bin/python" -m pip install -q --disable-pip-version-check --no-deps "MAVProxy==1.8.75"
fi
echo "test python: $venv/bin/python"

# Real SocketCAN tests need vcan: where this kernel lacks it, they run in a small VM whose
# kernel and initramfs tests/vcan/prepare_vm.sh fetches from Debian (once, cached). The
# systemd tier (tests/systemd) always boots that VM, with systemd as its PID 1.
$SUDO "$(dirname "$0")/vcan/prepare_vm.sh"
