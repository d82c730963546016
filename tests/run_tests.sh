#!/usr/bin/env bash
# The whole test suite: configure, build (warnings are errors), run every ctest tier.
#   tests/run_tests.sh              release-with-asserts build in build-test/, all tiers
#   tests/run_tests.sh --sanitize   AddressSanitizer + UBSan build in build-asan/ (unit, sitl)
#   tests/run_tests.sh --fuzz       clang libFuzzer harnesses, FUZZ_SECONDS each (default 30)
#   tests/run_tests.sh --format     clang-format check of our sources
#   tests/run_tests.sh --cross      cross tier: aarch64 build + unit tests under qemu, the arm64
#                                   and armhf rov-firmware packages and their tests
#                                   (tests/package/test_package.sh), Cortex-M7 core
#                                   (tests/cross/run_cross.sh; deps: tests/cross/install_cross_deps.sh)
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc 2>/dev/null || echo 2)
mode=${1:-}
venv=${ROV_VENV:-${XDG_CACHE_HOME:-$HOME/.cache}/rov-venv}
if [ -z "${ROV_TEST_PYTHON:-}" ] && [ -x "$venv/bin/python" ]; then export ROV_TEST_PYTHON="$venv/bin/python"; fi
py_flag=()
if [ -n "${ROV_TEST_PYTHON:-}" ]; then py_flag=(-DROV_TEST_PYTHON="$ROV_TEST_PYTHON"); fi
# Line tables only (-g1): backtraces and sanitizer reports keep file:line, and the builds
# compile about a third faster than with full -g (Eigen's templates make huge debug info).
# ROV_DEBUG_INFO=full keeps -g.
if [ "${ROV_DEBUG_INFO:-lines}" = full ]; then dbg=-g; else dbg=-g1; fi
dbg_flag=(-DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 $dbg -DNDEBUG")
case "$mode" in
  "")
    cmake -S . -B build-test -DCMAKE_BUILD_TYPE=RelWithDebInfo -DROV_BUILD_BENCHMARKS=ON "${py_flag[@]}" "${dbg_flag[@]}"
    cmake --build build-test -j"$jobs"
    # Host tiers in parallel; then the VM tiers (vcan, hil, systemd), one VM at a time and
    # nothing else running. The VM suites run under software emulation on a shared machine:
    # a timing miss there is retried once.
    ctest --test-dir build-test --output-on-failure -j"$jobs" -LE '^(vcan|hil|hil_latency|systemd)$'
    ctest --test-dir build-test --output-on-failure -L '^(vcan|hil|systemd)$' --repeat until-pass:2
    ;;
  --sanitize)
    # -O1 (the level AddressSanitizer's documentation suggests): optimized enough that the
    # 6-DOF scenarios run in seconds (at -O0 they take minutes each), and a third less compile
    # time than -O2 under ASan + UBSan (core/src/instances.cpp alone: 348 s against 489 s).
    cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DROV_SANITIZE=address,undefined -DROV_BUILD_BENCHMARKS=OFF \
      "${py_flag[@]}" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 $dbg -DNDEBUG"
    # Only what the unit and sitl tiers run (their tests, rov_sim, rov_firmware): not the
    # benchmarks, the VM tiers' programs or core/src/instances.cpp (a compile-only check of
    # every core template, 8 minutes under ASan; the release and cross builds make it).
    cmake --build build-asan -j"$jobs" --target rov_tests_unit rov_tests_sitl rov_sim rov_firmware
    ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
      ctest --test-dir build-asan --output-on-failure -j"$jobs" -L 'unit|sitl'
    ;;
  --fuzz)
    cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DROV_BUILD_BENCHMARKS=OFF -DROV_BUILD_TESTS=ON "${dbg_flag[@]}"
    cmake --build build-fuzz -j"$jobs" --target fuzz_dronecan fuzz_mru fuzz_commands fuzz_mavlink fuzz_dvl
    for f in fuzz_dronecan fuzz_mru fuzz_commands fuzz_mavlink fuzz_dvl; do
      corpus=$(mktemp -d)
      echo "fuzzing $f for ${FUZZ_SECONDS:-30} s"
      "build-fuzz/tests/fuzz/$f" -max_total_time="${FUZZ_SECONDS:-30}" -print_final_stats=1 "$corpus" 2>&1 | tail -n 12
      rm -rf "$corpus"
    done
    ;;
  --format)
    files=$(git ls-files '*.cpp' '*.hpp' '*.h' '*.cc')
    # shellcheck disable=SC2086
    clang-format --dry-run -Werror $files
    echo "clang-format: $(echo "$files" | wc -l) files clean"
    ;;
  --cross)
    CROSS_JOBS="$jobs" tests/cross/run_cross.sh
    ;;
  *)
    echo "usage: tests/run_tests.sh [--sanitize|--fuzz|--format|--cross]" >&2
    exit 2
    ;;
esac
