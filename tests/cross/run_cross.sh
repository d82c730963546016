#!/usr/bin/env bash
# Cross builds, outside ctest (this script is not a test itself; it runs ctest for the
# target's unit tests under qemu):
#   aarch64    configure + build the whole tree with toolchains/aarch64-linux-gnu.cmake
#              (presets in CMakePresets.json, build-aarch64/), then ctest -L unit with every
#              test binary run by qemu-aarch64-static;
#   armhf      the same for arm-linux-gnueabihf (build-armhf/; not run by default);
#   cortex-m7  the freestanding float core for a Cortex-M7 (core/baremetal, build-cortex-m7/):
#              fails on warnings or when heap, exception or stdio code is linked in, and
#              prints flash and RAM use.
#   tests/cross/run_cross.sh [aarch64|armhf|cortex-m7 ...]    default: aarch64 cortex-m7
# Dependencies: tests/install_deps.sh and tests/cross/install_cross_deps.sh [--armhf].
# CROSS_JOBS (default 2) sets the build and ctest parallelism.
set -euo pipefail
cd "$(dirname "$0")/../.."
jobs=${CROSS_JOBS:-2}
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then targets=(aarch64 cortex-m7); fi

# The python-based unit tests only run host scripts: the host interpreter serves (the venv of
# tests/install_deps.sh when it is there, as in tests/run_tests.sh).
venv=${ROV_VENV:-${XDG_CACHE_HOME:-$HOME/.cache}/rov-venv}
if [ -z "${ROV_TEST_PYTHON:-}" ] && [ -x "$venv/bin/python" ]; then ROV_TEST_PYTHON="$venv/bin/python"; fi
py=${ROV_TEST_PYTHON:-/usr/bin/python3}

summary=()
linux_cross() {  # <preset>
  local t0=$SECONDS
  cmake --preset "$1" -DROV_TEST_PYTHON="$py"
  cmake --build --preset "$1" -j"$jobs"
  local t1=$SECONDS
  ctest --preset "$1-unit" -j"$jobs"
  summary+=("$1: build $((t1 - t0)) s, ctest -L unit under qemu $((SECONDS - t1)) s")
}

for t in "${targets[@]}"; do
  case "$t" in
    aarch64 | armhf)
      linux_cross "$t"
      ;;
    cortex-m7)
      t0=$SECONDS
      cmake -S core/baremetal --preset cortex-m7
      cmake --build build-cortex-m7 -j"$jobs"
      # The no-heap check must itself catch what it is for: a tiny image that uses malloc
      # and printf has to be rejected.
      bad=build-cortex-m7/check-selftest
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
      flash=$(sed -n 's/^flash //p' build-cortex-m7/rov_core_m7.checked)
      ram=$(sed -n 's/^ram //p' build-cortex-m7/rov_core_m7.checked)
      summary+=("cortex-m7: flash $flash B, static RAM $ram B (+ 8 KiB stack), no heap/exceptions/stdio (check self-test ok), $((SECONDS - t0)) s")
      ;;
    *)
      echo "usage: tests/cross/run_cross.sh [aarch64|armhf|cortex-m7 ...]" >&2
      exit 2
      ;;
  esac
done
printf '%s\n' "${summary[@]}"
