#!/usr/bin/env bash
# The unit tests under AddressSanitizer + UndefinedBehaviorSanitizer, in their own build tree.
#
#   scripts/sanitize.sh [build-dir]        (default: build-asan)
#
# Plugins are built with the same sanitizers (every target of the tree is), so what the host
# loads is instrumented too. Benchmarks are left out.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR="${1:-build-asan}"
JOBS="${ONSAC_JOBS:-$(nproc)}"
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DONSAC_SANITIZE=ON \
  -DONSAC_BUILD_BENCHMARKS=OFF
cmake --build "$BUILD_DIR" -j "$JOBS"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
ctest --test-dir "$BUILD_DIR" -L unit --output-on-failure -j "$JOBS"
