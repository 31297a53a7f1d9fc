#!/usr/bin/env bash
# Sets up sphmap on a fresh Debian 12 machine: packages (as root), configure, build.
# Usage: scripts/setup.sh [build-dir]     (default: build)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
if [ "$(id -u)" = 0 ]; then
  bash scripts/install-deps.sh
else
  echo "setup: not root, skipping the package install (run scripts/install-deps.sh as root once)" >&2
fi
cmake -S . -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build "$BUILD" -j"$(nproc)"
echo "setup: built $BUILD/bin/sphmap, $BUILD/bin/sphmap-view, the tests and the benchmarks"
