#!/usr/bin/env bash
# The whole test suite under AddressSanitizer and UndefinedBehaviorSanitizer, built with clang at
# -O1 together with the libFuzzer targets (CMake preset "sanitize", build directory
# build-sanitize/; scripts/fuzz.sh fuzzes from the same tree). clang at -O1 compiles this code
# about twice as fast as gcc at -O2 with the same sanitizers, which keeps CI within its time.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
# shellcheck source=scripts/ccache_env.sh
. "$root/scripts/ccache_env.sh"
# shellcheck source=scripts/phase.sh
. "$root/scripts/phase.sh"
# clang, its runtime libraries (libclang_rt.fuzzer-x86_64.a is in libclang-rt-14-dev) and lld.
"$root/scripts/deps.sh" clang libclang-rt-14-dev lld-14
cd "$root"
cmake --preset sanitize >/dev/null
sdre_phase "sanitizer build" cmake --build --preset sanitize -j"$(nproc)"
sdre_phase "sanitizer ctest" ctest --preset sanitize -j"$(nproc)"
