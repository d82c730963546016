#!/usr/bin/env bash
# Cross builds, outside ctest (this script is not a test itself; it runs ctest for the
# target's unit tests under qemu, and the package tests):
#   aarch64    configure with toolchains/aarch64-linux-gnu.cmake (preset aarch64,
#              build-cross-aarch64/), build rov_firmware and the unit-test executables only
#              (target rov_tests_unit; no sitl, no benchmarks, no rov_sim), check that a second
#              build is a no-op, ctest -L unit with every test binary run by
#              qemu-aarch64-static, then the arm64 package (cpack);
#   armhf-pkg  rov_firmware alone for arm-linux-gnueabihf (preset armhf-pkg, no tests) and
#              the armhf package;
#   armhf      as aarch64 for arm-linux-gnueabihf (build-cross-armhf/; needs
#              install_cross_deps.sh --armhf; not run by default);
#   host-pkg   rov_firmware and the package for this machine's architecture
#              (build-cross-host-pkg/; not run by default);
#   package    tests/package/test_package.sh on the packages built by this run (or, run
#              alone, on those in build-cross-*/packages/);
#   cortex-m7  the freestanding float core for a Cortex-M7 (core/baremetal,
#              build-cross-cortex-m7/): fails on warnings or when heap, exception or stdio
#              code is linked in, and prints flash and RAM use.
#   tests/cross/run_cross.sh [aarch64|armhf-pkg|armhf|host-pkg|package|cortex-m7 ...]
#     default: aarch64 armhf-pkg package cortex-m7
# Dependencies: tests/install_deps.sh and tests/cross/install_cross_deps.sh [--armhf].
# CROSS_JOBS (default 2) sets the build and ctest parallelism. The Linux builds leave out
# debug info (-O2 -DNDEBUG instead of the presets' RelWithDebInfo -O2 -g -DNDEBUG): -g costs a
# third of the compile time here, and the packaged binary is stripped either way, so the
# package holds the same code. CROSS_DEBUG_INFO=1 keeps -g.
set -euo pipefail
cd "$(dirname "$0")/../.."
jobs=${CROSS_JOBS:-2}
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then targets=(aarch64 armhf-pkg package cortex-m7); fi
t_start=$SECONDS

# The python-based unit tests only run host scripts: the host interpreter serves (the venv of
# tests/install_deps.sh when it is there, as in tests/run_tests.sh).
venv=${ROV_VENV:-${XDG_CACHE_HOME:-$HOME/.cache}/rov-venv}
if [ -z "${ROV_TEST_PYTHON:-}" ] && [ -x "$venv/bin/python" ]; then ROV_TEST_PYTHON="$venv/bin/python"; fi
py=${ROV_TEST_PYTHON:-/usr/bin/python3}

summary=()
debs=()
if [ "${CROSS_DEBUG_INFO:-0}" = 1 ]; then
  flags=(-DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g -DNDEBUG")
else
  flags=(-DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -DNDEBUG")
fi

# A second build right after the first must compile and link nothing: the version header
# (firmware/cmake/git_version.cmake) is regenerated at every build but rewritten only when
# the commit changed.
noop_rebuild() {  # <build dir>
  local log=$1/noop-rebuild.log
  cmake --build "$1" --target rov_firmware > "$log" 2>&1
  if grep -Eq "Building CXX object|Linking CXX" "$log"; then
    echo "FAIL [$1] a second build of rov_firmware recompiled or relinked:" >&2
    grep -E "Building CXX object|Linking CXX" "$log" >&2
    exit 1
  fi
  echo "PASS [$1] a second build of rov_firmware compiles and links nothing"
}

package() {  # <build dir>: cpack into <build dir>/packages (firmware/packaging/), the .deb joins debs
  cmake --build "$1" --target rov_firmware_package > "$1/cpack.log" 2>&1 || {
    cat "$1/cpack.log" >&2
    exit 1
  }
  local d
  for d in "$1"/packages/*.deb; do debs+=("$d"); done
}

linux_cross() {  # <preset>: lean build, no-op check, unit tests under qemu, package
  local t0=$SECONDS dir=build-cross-$1
  cmake --preset "$1" -DROV_TEST_PYTHON="$py" "${flags[@]}" > /dev/null
  cmake --build --preset "$1" -j"$jobs" --target rov_firmware rov_tests_unit
  local t1=$SECONDS
  noop_rebuild "$dir"
  ctest --preset "$1-unit" -j"$jobs"
  local t2=$SECONDS
  package "$dir"
  summary+=("$1: build $((t1 - t0)) s, ctest -L unit under qemu $((t2 - t1)) s, package $((SECONDS - t2)) s")
}

for t in "${targets[@]}"; do
  case "$t" in
    aarch64 | armhf)
      linux_cross "$t"
      ;;
    armhf-pkg)
      t0=$SECONDS
      cmake --preset armhf-pkg --no-warn-unused-cli "${flags[@]}" > /dev/null  # (ROV_TEST_PYTHON unused)
      cmake --build --preset armhf-pkg -j"$jobs"
      package build-cross-armhf-pkg
      summary+=("armhf-pkg: build and package $((SECONDS - t0)) s")
      ;;
    host-pkg)
      t0=$SECONDS
      cmake -S . -B build-cross-host-pkg -DCMAKE_BUILD_TYPE=RelWithDebInfo -DROV_BUILD_TESTS=OFF \
        -DROV_BUILD_BENCHMARKS=OFF "${flags[@]}" > /dev/null
      cmake --build build-cross-host-pkg -j"$jobs" --target rov_firmware
      package build-cross-host-pkg
      summary+=("host-pkg: build and package $((SECONDS - t0)) s")
      ;;
    package)
      t0=$SECONDS
      if [ ${#debs[@]} -eq 0 ]; then
        shopt -s nullglob
        debs=(build-cross-*/packages/*.deb)
        shopt -u nullglob
      fi
      if [ ${#debs[@]} -eq 0 ]; then
        echo "package: no .deb built (run aarch64, armhf-pkg or host-pkg first)" >&2
        exit 1
      fi
      ROV_PKG_TEST_DIR=build-pkg-test tests/package/test_package.sh "${debs[@]}"
      summary+=("package: ${#debs[@]} package(s) tested in $((SECONDS - t0)) s")
      ;;
    cortex-m7)
      t0=$SECONDS
      cmake -S core/baremetal --preset cortex-m7 > /dev/null
      cmake --build build-cross-cortex-m7 -j"$jobs"
      # The no-heap check must itself catch what it is for: a tiny image that uses malloc
      # and printf has to be rejected.
      bad=build-cross-cortex-m7/check-selftest
      mkdir -p "$bad"
      printf '%s\n' '#include <stdio.h>' '#include <stdlib.h>' \
        'void Reset_Handler(void) { void* p = malloc(16); printf("%p", p); for (;;) {} }' > "$bad/bad.c"
      arm-none-eabi-gcc -mcpu=cortex-m7 -mthumb -mfpu=fpv5-d16 -mfloat-abi=hard -Os \
        --specs=nano.specs --specs=nosys.specs -nostartfiles -T core/baremetal/cortex_m7.ld \
        "$bad/bad.c" -o "$bad/bad.elf" -Wl,-Map="$bad/bad.map"
      if cmake -DNM=arm-none-eabi-nm -DSIZE=arm-none-eabi-size -DELF="$bad/bad.elf" \
        -P core/baremetal/check_image.cmake > "$bad/check.log" 2>&1; then
        echo "check_image.cmake passed an image with malloc and printf" >&2
        exit 1
      fi
      grep -q "malloc" "$bad/check.log" && grep -q "printf" "$bad/check.log"
      flash=$(sed -n 's/^flash //p' build-cross-cortex-m7/rov_core_m7.checked)
      ram=$(sed -n 's/^ram //p' build-cross-cortex-m7/rov_core_m7.checked)
      summary+=("cortex-m7: flash $flash B, static RAM $ram B (+ 8 KiB stack), no heap/exceptions/stdio (check self-test ok), $((SECONDS - t0)) s")
      ;;
    *)
      echo "usage: tests/cross/run_cross.sh [aarch64|armhf-pkg|armhf|host-pkg|package|cortex-m7 ...]" >&2
      exit 2
      ;;
  esac
done
printf '%s\n' "${summary[@]}" "cross tier: $((SECONDS - t_start)) s"
