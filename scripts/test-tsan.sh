#!/usr/bin/env bash
# The whole test suite under ThreadSanitizer (CMake preset "tsan", build directory build-tsan/):
# tests/sim/threads_test.cpp runs every shipped scenario on two threads at once.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/deps.sh"
cd "$root"
cmake --preset tsan >/dev/null
cmake --build --preset tsan -j"$(nproc)"
ctest --preset tsan -j"$(nproc)"
