#!/usr/bin/env bash
# The whole test suite: configure, build (warnings are errors), run every ctest tier.
#   tests/run_tests.sh              release-with-asserts build in build-test/
#   tests/run_tests.sh --sanitize   AddressSanitizer + UBSan build in build-asan/ (unit, sitl)
#   tests/run_tests.sh --format     clang-format check of our sources only
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc 2>/dev/null || echo 2)
mode=${1:-}
case "$mode" in
  "")
    cmake -S . -B build-test -DCMAKE_BUILD_TYPE=RelWithDebInfo -DROV_BUILD_BENCHMARKS=ON
    cmake --build build-test -j"$jobs"
    ctest --test-dir build-test --output-on-failure -j"$jobs"
    ;;
  --sanitize)
    cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Debug -DROV_SANITIZE=address,undefined -DROV_BUILD_BENCHMARKS=OFF
    cmake --build build-asan -j"$jobs"
    ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
      ctest --test-dir build-asan --output-on-failure -j"$jobs" -L 'unit|sitl'
    ;;
  --format)
    files=$(git ls-files '*.cpp' '*.hpp' '*.h' '*.cc')
    # shellcheck disable=SC2086
    clang-format --dry-run -Werror $files
    echo "clang-format: $(echo "$files" | wc -l) files clean"
    ;;
  *)
    echo "usage: tests/run_tests.sh [--sanitize|--format]" >&2
    exit 2
    ;;
esac
