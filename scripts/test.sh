#!/usr/bin/env bash
# Sets up (packages as root, configure, build) and runs the whole test suite.
# Usage: scripts/test.sh [build-dir]       (default: build)
# Long stress runs: SPHMAP_LONG_TESTS=1 scripts/test.sh
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
bash scripts/setup.sh "$BUILD"
ctest --test-dir "$BUILD" --output-on-failure -j2 --timeout 900
