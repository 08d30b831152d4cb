#!/usr/bin/env bash
# Debian 12 packages that VOL2 builds, tests and benchmarks with (run as root).
set -euo pipefail
packages=(
  build-essential cmake pkg-config
  libgtest-dev
  libglm-dev nlohmann-json3-dev libpng-dev zlib1g-dev libexpat1-dev
  libinsighttoolkit5-dev      # NRRD, MetaImage, VTK legacy, DICOM (through GDCM); brings niftilib
  libturbojpeg0-dev libboost-dev
  libopenmpi-dev openmpi-bin  # the distributed pipeline (mpirun -np N vol2 ...)
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
