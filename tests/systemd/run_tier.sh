#!/usr/bin/env bash
# The systemd tier (ctest label systemd): the amd64 rov-firmware package of this build, and a
# newer build of it (package release 2: the same binary, so dpkg sees an upgrade), installed and
# run under systemd as PID 1 in one VM boot (tests/vcan/with_vcan.sh --systemd), checked by
# tests/systemd/service_test.py.
#   tests/systemd/run_tier.sh BUILD_DIR PYTHON ROV_SIM
set -euo pipefail
[ $# -eq 3 ] || { echo "usage: tests/systemd/run_tier.sh BUILD_DIR PYTHON ROV_SIM" >&2; exit 2; }
build=$(cd "$1" && pwd)
py=$2
rov_sim=$3
src=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
work=$build/systemd-tier
rm -rf "$work"
mkdir -p "$work/new"
if ! cmake --build "$build" --target rov_firmware_package > "$work/cpack.log" 2>&1; then
  cat "$work/cpack.log" >&2
  echo "run_tier: packaging failed" >&2
  exit 1
fi
old=$(ls "$build"/packages/rov-firmware_*.deb)
if ! cpack --config "$build/CPackConfig.cmake" -B "$work/new" -D CPACK_DEBIAN_PACKAGE_RELEASE=2 >> "$work/cpack.log" 2>&1; then
  cat "$work/cpack.log" >&2
  echo "run_tier: packaging the newer release failed" >&2
  exit 1
fi
new=$(ls "$work"/new/rov-firmware_*.deb)
echo "packages: $(basename "$old") -> $(basename "$new")"
exec "$src/tests/vcan/with_vcan.sh" --systemd -- "$py" "$src/tests/systemd/service_test.py" \
  --deb "$old" --deb-new "$new" --rov-sim "$rov_sim" --can-scenarios "$src/tests/vcan/can" --workdir "$work/run"
