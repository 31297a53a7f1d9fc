#!/usr/bin/env bash
# Installs the Debian packages sphmap builds and tests with (run as root on Debian 12).
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends \
  build-essential cmake ninja-build pkg-config \
  libopenimageio-dev openimageio-tools libopenexr-dev libopencolorio-dev libopencv-dev \
  libtbb-dev libcli11-dev nlohmann-json3-dev libglm-dev libglfw3-dev libtinyobjloader-dev \
  libgtest-dev libgmock-dev libbenchmark-dev \
  libgl1-mesa-dev libgl1-mesa-dri libegl-mesa0 mesa-utils xvfb xauth \
  python3-dev python3-numpy python3-pytest pybind11-dev \
  >/dev/null
# Node and npm: test_chain reads the KTX2 files back with ktx-parse from npm (tests/ktx/). NodeSource's
# nodejs bundles npm; Debian's nodejs needs the npm package beside it.
command -v npm >/dev/null 2>&1 || apt-get install -y -qq --no-install-recommends nodejs npm >/dev/null
