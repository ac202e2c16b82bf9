#!/usr/bin/env bash
# The whole test suite: build sdre with its tests, examples and Python module, run ctest (which
# runs pytest on the module too), then build a consumer of the C++ package three ways and install
# the Python package into a fresh virtual environment.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
# shellcheck source=scripts/phase.sh
. "$root/scripts/phase.sh"
sdre_phase "release build" "$root/scripts/build.sh"
build=${SDRE_BUILD_DIR:-$root/build}
# A missing peer (SLICOT) or data file fails here instead of skipping.
SDRE_REQUIRE_PEERS=1 sdre_phase "release ctest" ctest --test-dir "$build" --output-on-failure -j"$(nproc)"
# The C++ package as a user links it (find_package on the build tree and after an install,
# add_subdirectory), and the Python package installed into a fresh virtual environment.
sdre_phase "consumer" "$root/tests/consumer/run.sh" "$build" "$root" "$build/consumer"
sdre_phase "venv" "$root/python/tests/venv_install.sh" "$build" "$build/venv"
