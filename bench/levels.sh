#!/usr/bin/env bash
# The paper's Plate 1 trade-off: frames/s and PSNR per refinement level
# (16, 8, 4, 2, 1 pixels; sampled on its own, or adaptively by full or partial
# subdivision from where a viewer starts the level) at 512x512 through the
# pipeline, on the generated 256^3
# phantom and two real data sets: table in bench/levels.md, plot and the
# level images side by side in docs/img/.
#   bash bench/levels.sh [FRAMES]
set -euo pipefail
cd "$(dirname "$0")/.."
frames=${1:-5}
data=../shared/data
bash scripts/build.sh
/usr/bin/python3 -c 'import matplotlib' 2>/dev/null ||
  { export DEBIAN_FRONTEND=noninteractive; apt-get install -y -qq python3-matplotlib >/dev/null; }
out=$(mktemp -d)
load=$(cut -d' ' -f1 /proc/loadavg)
run() {  # name file mode [options...]
  local name=$1 file=$2 mode=$3
  shift 3
  mkdir -p "$out/$name"
  ./build/vol2 bench "$file" --levels --mode "$mode" --size 512x512 --frames "$frames" --refine 16:1 \
    --threshold 0.02 --frames-out "$out/$name" "$@" | sed "s/^{/{\"name\":\"$name\",/" >> "$out/levels.jsonl"
}
tf='0:0,0,0,0;40:0,0,0,0;51:0.5,0.5,0.6,0.01;70:1,0.4,0.2,0.15;110:1,0.9,0.4,0.6;140:1,1,1,0;220:1,1,1,0;255:1,1,1,0.03'
run phantom shepp-logan:256 dvr-shaded --tf "$tf"
run headsq "$data/ct_head_headsq/headsq.nrrd" iso --iso 1200:bone
run mrhead "$data/mr_head_metaimage/HeadMRVolume.mhd" dvr-shaded
/usr/bin/python3 bench/plot_levels.py "$out/levels.jsonl" "$out" docs/img bench/levels.md \
  "$(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), load $load at start, $(date -u +%F)"
echo "wrote bench/levels.md and docs/img/plate1_*.png"
