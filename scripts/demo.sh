#!/usr/bin/env bash
# Install, build, and render the generated 256^3 Shepp-Logan head phantom.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
./build/vol2 info
# skull faint, brain fainter, the denser inner structures opaque
tf='0:0,0,0,0;40:0,0,0,0;51:0.5,0.5,0.6,0.01;70:1,0.4,0.2,0.15;110:1,0.9,0.4,0.6;140:1,1,1,0;220:1,1,1,0;255:1,1,1,0.03'
./build/vol2 render --mode dvr-shaded --step 0.25 --tf "$tf" --azimuth 30 --elevation 15 \
  -o vol2-demo.png --stats vol2-demo-stats.json
# what a user sees when they stop turning it: each refinement level, adaptively sampled
./build/vol2 render --mode dvr-shaded --step 0.25 --tf "$tf" --azimuth 30 --elevation 15 \
  --refine 16:1 --adaptive partial --quality --frames-out vol2-demo-frames -o vol2-demo-refined.png \
  --stats vol2-demo-refined.json
# cut open: the front half clipped away, the cut face textured with the phantom's values, the box outlined
./build/vol2 render --mode dvr-shaded --step 0.25 --tf "$tf" --azimuth 30 --elevation 15 \
  --box --cut-plane 0,0,0,-0.3,-1,0.25:cap -o vol2-demo-cut.png
echo "vol2: the head phantom is in vol2-demo.png (shaded DVR), cut open in vol2-demo-cut.png; its refinement levels are in vol2-demo-frames/"
echo "vol2: to turn it yourself, run ./build/vol2 serve and open the address it prints"
