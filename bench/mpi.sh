#!/usr/bin/env bash
# The pipeline over MPI against the same pipeline in one process: frames/s
# against the number of ranks on the generated 256^3 and 512^3 phantoms, and
# the paper's Fig. 4 (every stage by-passed: what the message passing itself
# sustains) over MPI and in process. Table in bench/mpi.md.
#   bash bench/mpi.sh [FRAMES]
set -euo pipefail
cd "$(dirname "$0")/.."
frames=${1:-5}
bash scripts/build.sh
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
out=$(mktemp -d)
load=$(cut -d' ' -f1 /proc/loadavg)
for n in 256 512; do
  ./build/vol2 bench shepp-logan:$n --modes dvr --size 512x512 --frames "$frames" --path pipeline |
    sed "s/^{/{\"volume\":$n,/" >> "$out/frames.jsonl"
  for ranks in 2 3 4 5; do
    mpirun -q --oversubscribe -np $ranks ./build/vol2 bench shepp-logan:$n --modes dvr --size 512x512 \
      --frames "$frames" --path pipeline | sed "s/^{/{\"volume\":$n,/" >> "$out/frames.jsonl"
  done
done
./build/vol2 bench shepp-logan:128 --mode dvr --size 512x512 --frames "$frames" --bypass-tables |
  grep fig4 >> "$out/fig4.jsonl"
mpirun -q --oversubscribe -np 5 ./build/vol2 bench shepp-logan:128 --mode dvr --size 512x512 --frames "$frames" \
  --bypass-tables | grep fig4 >> "$out/fig4.jsonl"
/usr/bin/python3 - "$out" "$(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), load $load at start, $(date -u +%F)" > bench/mpi.md <<'PY'
import json, sys
out, machine = sys.argv[1], sys.argv[2]
rows = lambda f: [json.loads(l) for l in open(f"{out}/{f}") if l.strip()]
print("# The pipeline over MPI\n")
print(f"Made by `bash bench/mpi.sh` on {machine}. The machine has 2 cores, so every MPI run here is")
print("**oversubscribed** (`mpirun --oversubscribe`): the ranks share the two cores with each other, and")
print("these numbers show the cost of the transport, not the speed-up a cluster gives. 1 rank is the")
print("pipeline on threads of one process. dvr, 512x512, median over an orbit.\n")
print("| volume | ranks | casters | frames/s | ms |")
print("|---|---:|---:|---:|---:|")
for r in rows("frames.jsonl"):
    print(f"| {r['volume']}^3 | {r['ranks']} | {r['shape']['casters']} | {r['fps']:.2f} | {r['ms_median']:.0f} |")
print("\nThe paper's Fig. 4 (every stage by-passed: messages flow, nothing is computed), frames/s:\n")
print("| spacing | in process | MPI, 5 ranks | bytes per frame (in process, all nodes) |")
print("|---:|---:|---:|---:|")
f4 = rows("fig4.jsonl")
local = {r["spacing"]: r for r in f4 if r["ranks"] == 1}
remote = {r["spacing"]: r for r in f4 if r["ranks"] > 1}
for s in sorted(local):
    print(f"| {s} | {local[s]['fps']:.1f} | {remote[s]['fps']:.1f} | {local[s]['bytes_per_frame']} |")
print("\nBytes a frame, by the stage that sends them (in process, last frame of the orbit, one sample per pixel):\n")
print("| volume | front end | master | casters | compositors | resampler |")
print("|---|---:|---:|---:|---:|---:|")
for r in rows("frames.jsonl"):
    if r["ranks"] == 1:
        b = r["bytes_by_stage_last_frame"]
        print(f"| {r['volume']}^3 | {b['front_end']} | {b['master']} | {b['casters']} | {b['compositors']} | {b['resampler']} |")
PY
echo "wrote bench/mpi.md"
