#!/usr/bin/env bash
# The C++ package as a new user meets it: tests/consumer/ (a program that links sdre::core only)
# built and run three ways, with io's packages hidden from CMake:
#   1. find_package(sdre) on the build tree BUILD (its export() files),
#   2. find_package(sdre) after `cmake --install BUILD --prefix PREFIX`,
#   3. add_subdirectory(sdre source) with SDRE_BUILD_IO=OFF (core only),
#   4. FetchContent_Declare(sdre SOURCE_DIR ...) + FetchContent_MakeAvailable: configured only (the
#      same add_subdirectory underneath, built in case 3).
# usage: tests/consumer/run.sh BUILD_DIR SOURCE_DIR WORK_DIR
set -euo pipefail
build=$(cd "$1" && pwd) source=$(cd "$2" && pwd) work=$3
mkdir -p "$work" && work=$(cd "$work" && pwd)
rm -rf "$work"
mkdir -p "$work"
hide=(-DCMAKE_DISABLE_FIND_PACKAGE_fmt=ON -DCMAKE_DISABLE_FIND_PACKAGE_nlohmann_json=ON
      -DCMAKE_DISABLE_FIND_PACKAGE_tomlplusplus=ON -DCMAKE_DISABLE_FIND_PACKAGE_muparser=ON
      -DCMAKE_DISABLE_FIND_PACKAGE_CLI11=ON -DCMAKE_DISABLE_FIND_PACKAGE_GTest=ON
      -DCMAKE_DISABLE_FIND_PACKAGE_benchmark=ON -DCMAKE_DISABLE_FIND_PACKAGE_OpenSSL=ON)
consumer=$source/tests/consumer
jobs=$(nproc)

echo "== 1. find_package on the build tree $build"
cmake -S "$consumer" -B "$work/tree" -DCMAKE_BUILD_TYPE=Release -Dsdre_DIR="$build" "${hide[@]}" >"$work/tree.log"
cmake --build "$work/tree" -j"$jobs" >>"$work/tree.log"
"$work/tree/consumer"

echo "== 2. find_package after cmake --install $build --prefix $work/prefix"
cmake --install "$build" --prefix "$work/prefix" >"$work/install.log"
cmake -S "$consumer" -B "$work/installed" -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$work/prefix" "${hide[@]}" \
  >"$work/installed.log"
cmake --build "$work/installed" -j"$jobs" >>"$work/installed.log"
"$work/installed/consumer"

echo "== 3. add_subdirectory($source) with SDRE_BUILD_IO=OFF"
# -O1: the point is that it configures, builds and links from source without io's packages; the
# optimized build of the same code is case 1.
cmake -S "$consumer" -B "$work/subdir" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="-O1 -DNDEBUG" \
  -DSDRE_CONSUMER_MODE=add_subdirectory -DSDRE_SOURCE_DIR="$source" "${hide[@]}" >"$work/subdir.log"
cmake --build "$work/subdir" -j"$jobs" >>"$work/subdir.log"
"$work/subdir/consumer"

echo "== 4. FetchContent (SOURCE_DIR $source): configured and generated; its build is case 3's"
cmake -S "$consumer" -B "$work/fetch" -DCMAKE_BUILD_TYPE=Release -DSDRE_CONSUMER_MODE=fetchcontent \
  -DSDRE_SOURCE_DIR="$source" "${hide[@]}" >"$work/fetch.log"
grep -q "sdre_core" "$work/fetch/Makefile" "$work/fetch/build.ninja" 2>/dev/null || {
  echo "consumer: FetchContent did not bring in the target sdre_core" >&2
  exit 1
}
echo "consumer: 4 passed, 0 failed"
