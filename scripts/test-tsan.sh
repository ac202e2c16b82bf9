#!/usr/bin/env bash
# The tests that run threads, under ThreadSanitizer (CMake preset "tsan", build directory
# build-tsan/, SDRE_TESTS_SUBSET=threads): every shipped scenario on two threads at once
# (tests/sim/threads_test.cpp), the sweep's workers in the library and the tool
# (tests/io/sweep_test.cpp, tests/apps/sweep_cli_test.cpp, tests/sweep/), the figures' gnuplots
# (tests/io/plot_test.cpp). The rest of the suite runs single-threaded code, under ASan + UBSan
# in scripts/test-sanitize.sh.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
# shellcheck source=scripts/ccache_env.sh
. "$root/scripts/ccache_env.sh"
# shellcheck source=scripts/phase.sh
. "$root/scripts/phase.sh"
"$root/scripts/deps.sh"
cd "$root"
cmake --preset tsan >/dev/null
sdre_phase "tsan build" cmake --build --preset tsan -j"$(nproc)"
sdre_phase "tsan ctest" ctest --preset tsan -j"$(nproc)"
