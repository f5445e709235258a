#!/usr/bin/env bash
# Installs DICRaster's build and test dependencies on Debian 12 (bookworm).
#
# Idempotent: when every package below is already installed (per dpkg-query) apt is not touched at
# all; otherwise it runs `apt-get update` once and installs only what is missing. Must run as root
# (or through sudo, which is used when available). Python dependencies come from Debian only.
#
# ONE VTK: ParaView 5.11's VTK 9.2 (paraview-dev). Never install libvtk9-dev next to it: it
# conflicts with python3-paraview and would give CMake two VTKs to choose from.
set -euo pipefail

export DEBIAN_FRONTEND=noninteractive

PACKAGES=(
  # toolchain
  build-essential cmake ninja-build pkg-config
  # ParaView 5.11 (its VTK 9.2, Python wrapping, server manager, Qt client) and what its CMake
  # package configuration looks for when a plugin is built against it
  paraview paraview-dev python3-paraview python3-dev
  # ParaView is built with OpenMPI; its CMake package needs the MPI headers (not pulled in by
  # paraview-dev)
  libopenmpi-dev python3-mpi4py
  # third-party libraries ParaView's VTK package configuration looks for (for the VTK modules used
  # here) whose -dev packages paraview-dev does not pull in
  libdouble-conversion-dev liblz4-dev libutfcpp-dev libexpat1-dev liblzma-dev zlib1g-dev
  libavcodec-dev libavformat-dev libavutil-dev libswscale-dev libswresample-dev
  qtbase5-dev qttools5-dev libqt5svg5-dev qtxmlpatterns5-dev-tools libqt5x11extras5-dev
  # Core
  libeigen3-dev libtbb-dev libhwy-dev
  # tests, benchmarks, examples
  libopencv-dev libgtest-dev libbenchmark-dev
  python3-pytest python3-numpy
  # `make accuracy-report`'s plots (Testing/Bench/accuracy_report.py)
  python3-matplotlib
  # the dicraster command line's progress bar; an independent image decoder in the Python tests
  python3-tqdm python3-pil
  # headless GUI tests
  xvfb xauth
  # `make validate`: `python3 -m venv` (with ensurepip) for the venv it installs pyvale into
  python3-venv
  # `make fuzz`: clang with libFuzzer and its sanitizer runtimes (libclang-rt-14-dev is only
  # recommended by libclang-common-14-dev, and --no-install-recommends would skip it)
  clang libclang-rt-14-dev
)

log() { printf '[install-deps] %s\n' "$*"; }

missing=()
for pkg in "${PACKAGES[@]}"; do
  status=$(dpkg-query -W -f='${db:Status-Status}' "$pkg" 2>/dev/null || true)
  if [[ "$status" != "installed" ]]; then
    missing+=("$pkg")
  fi
done

if [[ ${#missing[@]} -eq 0 ]]; then
  log "all ${#PACKAGES[@]} packages already installed; skipping apt"
  exit 0
fi

if [[ $(id -u) -eq 0 ]]; then
  SUDO=()
elif command -v sudo >/dev/null 2>&1; then
  SUDO=(sudo -E)
else
  log "missing packages: ${missing[*]}"
  log "error: not root and sudo is not available; run this script as root" >&2
  exit 1
fi

log "missing packages: ${missing[*]}"
log "running: apt-get update"
"${SUDO[@]}" apt-get update
log "running: apt-get install -y --no-install-recommends ${missing[*]}"
if ! "${SUDO[@]}" apt-get install -y --no-install-recommends "${missing[@]}"; then
  log "install without recommends failed; retrying with recommends"
  "${SUDO[@]}" apt-get install -y "${missing[@]}"
fi
log "done"
