#pragma once
// Rays marched as a packet, one per lane of a packet kernel (simd.h): for the
// modes that have one, on rays without geometry. Each ray is clipped to the
// frame's active cells as marchSamples clips it; within that range the kernel
// passes over empty space lane by lane. The samples it passes over or takes
// in empty cells add nothing, so the image is the one marchRay makes, bit for
// bit; only which samples are counted as taken and which as passed over differ.
#include <algorithm>
#include <bit>
#include <limits>

#include "render/prepared_frame.h"

namespace vol2 {

template <class Core>
void marchPacket(const PreparedFrame& f, const double* x, const double* y, int n, RaySegment* out,
                 RenderStats& stats) {
  simd::PacketRays P;
  float start[simd::kPacketLanes];
  for (int j = n; j < f.packetLanes; ++j) {  // no ray: no samples, at a position the kernel can compute
    P.ox[j] = P.oy[j] = P.oz[j] = P.dx[j] = P.dy[j] = P.dz[j] = P.t0[j] = 0;
    P.first[j] = 0, P.last[j] = -1;
  }
  RayWalk walks[simd::kPacketLanes];
  f.walks(x, y, n, walks);
  for (int j = 0; j < n; ++j) {
    const RayWalk& w = walks[j];
    int k = w.first, last = w.last;
    start[j] = k <= last ? w.distance(k) : std::numeric_limits<float>::infinity();
    if (f.options.emptySpaceSkipping && k <= last) f.clipToActive(w, k, last, stats);
    P.ox[j] = w.origin.x, P.oy[j] = w.origin.y, P.oz[j] = w.origin.z;
    P.dx[j] = w.direction.x, P.dy[j] = w.direction.y, P.dz[j] = w.direction.z;
    P.t0[j] = w.t0, P.first[j] = k, P.last[j] = last;
  }
  P.step = f.step;
  simd::PacketAccum a{};
  f.packetRun(f.simdFrame, P, a);
  stats.rays += std::uint64_t(n);
  stats.samples += a.samples;
  stats.samplesSkipped += a.skipped;
  stats.raysTerminatedEarly += std::uint64_t(std::popcount(a.done));
  for (int j = 0; j < n; ++j) {
    typename Core::State s{};
    Core::fromAccum(s, simd::Accum{{a.r[j], a.g[j], a.b[j], a.a[j]}, a.depth[j], a.max[j], a.transmittance[j]});
    out[j] = Core::finish(f, s);
    out[j].start = start[j];
  }
}

}  // namespace vol2
