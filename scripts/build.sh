#!/usr/bin/env bash
# Configures and builds sdre (Release) into ${SDRE_BUILD_DIR:-build}, after installing what is missing.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
# shellcheck source=scripts/ccache_env.sh
. "$root/scripts/ccache_env.sh"
"$root/scripts/deps.sh"
build=${SDRE_BUILD_DIR:-$root/build}
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build "$build" -j"$(nproc)"
