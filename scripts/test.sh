#!/usr/bin/env bash
# The whole test suite: build sdre with its tests and examples, run ctest and the examples.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/build.sh"
build=${SDRE_BUILD_DIR:-$root/build}
# A missing peer (SLICOT) or data file fails here instead of skipping.
SDRE_REQUIRE_PEERS=1 ctest --test-dir "$build" --output-on-failure -j"$(nproc)"
