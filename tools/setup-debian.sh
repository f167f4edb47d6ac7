#!/usr/bin/env bash
# Installs every Debian 12 package the project builds, tests and plots with.
# Run as root (or with sudo). Safe to run again: apt-get skips what is installed. Recommended
# packages are installed too, as on the machines the project is built and measured on.
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq \
  cmake ninja-build g++ pkg-config git \
  libembree-dev embree-tools \
  libopenimageio-dev openimageio-tools libopenexr-dev libpng-dev \
  libtinyobjloader-dev libtbb-dev libcli11-dev nlohmann-json3-dev \
  libgtest-dev libbenchmark-dev \
  libsleef-dev libhwy-dev libboost-dev libpugixml-dev zlib1g-dev \
  libopenmpi-dev openmpi-bin \
  chromium \
  python3 python3-matplotlib python3-numpy \
  clang clang-tidy libclang-rt-14-dev >/dev/null
# Node.js + npm drive the page test's headless Chromium; keep a Node.js that is already installed.
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  $SUDO apt-get install -y -qq nodejs npm >/dev/null
fi
# The page test drives the system Chromium through playwright-core from npm (no browser download).
if [ -f "$(dirname "$0")/../tests/report/package-lock.json" ]; then
  (cd "$(dirname "$0")/../tests/report" && npm ci --no-audit --no-fund --loglevel=error >/dev/null)
fi
echo "setup-debian: all packages installed"
