#!/usr/bin/env bash
# Sets up, builds and runs the whole test suite: Release, then AddressSanitizer + UBSan.
# Warnings are errors when CI=true. (The tsan preset exists, but Debian's oneTBB is not built
# with TSan, so its reports are about oneTBB's own internals; see README.)
# Usage: tools/test.sh            (from anywhere; builds under build/<preset>)
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
jobs=$(nproc)
if [ "${CI:-}" = "true" ]; then export GESTALT_WERROR=ON; fi
for preset in release asan; do
  echo "== $preset =="
  cmake --preset "$preset" > /dev/null
  cmake --build --preset "$preset" -j "$jobs"
  ctest --preset "$preset" -j "$jobs"
done
