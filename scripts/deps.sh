#!/usr/bin/env bash
# Installs the Debian packages sdre needs to build, test and benchmark, when they are missing.
# Runs as root (CI, the development machines); otherwise it prints what to install and fails.
# Extra package names given as arguments are checked and installed too (scripts/fuzz.sh: clang).
set -euo pipefail
packages=(cmake make g++ pkg-config libeigen3-dev libfmt-dev nlohmann-json3-dev libcli11-dev
          libgtest-dev libgmock-dev libbenchmark-dev libtomlplusplus-dev libmuparser-dev libssl-dev gnuplot-nox
          libslicot-dev liblapack-dev libblas-dev gfortran python3 python3-numpy python3-mpmath
          libopenmpi-dev openmpi-bin pybind11-dev python3-dev python3-pytest python3-matplotlib python3-venv ccache "$@")
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
if [ "$(id -u)" -ne 0 ]; then
  echo "sdre: missing Debian packages: ${missing[*]}" >&2
  echo "sdre: install them with: sudo apt-get install ${missing[*]}" >&2
  exit 1
fi
echo "sdre: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
