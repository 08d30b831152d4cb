#!/usr/bin/env bash
# Debian 12 packages that VOL2 builds, tests and benchmarks with (run as root).
set -euo pipefail
packages=(
  build-essential cmake pkg-config
  libgtest-dev
  libglm-dev nlohmann-json3-dev libpng-dev zlib1g-dev libexpat1-dev
  libinsighttoolkit5-dev      # NRRD, MetaImage, VTK legacy, DICOM (through GDCM); brings niftilib
  libassimp-dev                    # triangle meshes (OBJ, PLY, STL)
  libturbojpeg0-dev libboost-dev   # the viewer: JPEG frames, HTTP/WebSocket (Beast)
  libopenmpi-dev openmpi-bin       # the distributed pipeline (mpirun -np N vol2 ...)
  chromium nodejs npm              # the viewer's browser test (playwright-core drives this chromium)
)
missing=()
for p in "${packages[@]}"; do
  # a node installed some other way will do for the browser test
  if [ "$p" = nodejs ] || [ "$p" = npm ]; then command -v "${p/nodejs/node}" >/dev/null && continue; fi
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# The browser test's one npm package (playwright-core, which uses the system's
# chromium and never downloads a browser), at the versions in package-lock.json.
browser_tests="$(dirname "$0")/../tests/browser"
if [ ! -d "$browser_tests/node_modules/playwright-core" ]; then
  (cd "$browser_tests" && PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --no-audit --no-fund --loglevel=error)
fi
