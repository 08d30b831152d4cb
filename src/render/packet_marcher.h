#pragma once
// Rays marched as a batch through a packet kernel, one per lane (simd.h): for
// the modes that have one, on rays without geometry. Each ray is clipped to
// the frame's active cells as marchSamples clips it; within that range the
// kernel passes over empty space lane by lane. The samples it passes over or
// takes in empty cells add nothing, so the image is the one marchRay makes,
// bit for bit; only which samples are counted as taken and which as passed
// over differ.
#include <algorithm>
#include <array>
#include <limits>
#include <type_traits>
#include <vector>

#include "render/prepared_frame.h"

namespace vol2 {

// A batch's rays and results, for up to Capacity rays (0: any number, kept
// per thread so that a frame's many batches reuse it).
template <std::size_t Capacity>
struct PacketBatch {
  template <class T>
  using Array = std::conditional_t<Capacity == 0, std::vector<T>, std::array<T, Capacity>>;
  Array<float> ox, oy, oz, dx, dy, dz, t0, start;
  Array<int> first, last;
  Array<float> r, g, b, a, transmittance, depth, max;  // the kernel writes its mode's, the others stay 0

  // Room for n rays, and at least a packet's worth: lanes past n hold empty
  // rays (no samples, at a position the kernel can compute), as a kernel
  // that fills every lane at once reads them.
  void prepare(int n) {
    const int size = std::max(n, simd::kPacketLanes);
    if constexpr (Capacity == 0) {
      for (auto* v : {&ox, &oy, &oz, &dx, &dy, &dz, &t0, &start, &r, &g, &b, &a, &transmittance, &depth, &max})
        v->resize(std::size_t(size));
      first.resize(std::size_t(size)), last.resize(std::size_t(size));
    }
    for (auto* v : {&r, &g, &b, &a, &transmittance, &depth, &max}) std::fill_n(v->begin(), size, 0.0f);
    for (int j = n; j < size; ++j) ox[j] = oy[j] = oz[j] = dx[j] = dy[j] = dz[j] = t0[j] = 0, first[j] = 0, last[j] = -1;
  }
};

// walksOf(i, m): the walks of the batch's rays i .. i+m-1 (m at most a packet's lanes)
template <class Core, class Batch, class WalksOf>
void marchBatch(const PreparedFrame& f, int n, WalksOf&& walksOf, RaySegment* out, RenderStats& stats, Batch& B) {
  B.prepare(n);
  for (int i = 0; i < n; i += simd::kPacketLanes) {
    const int m = std::min(simd::kPacketLanes, n - i);
    const RayWalk* walks = walksOf(i, m);
    for (int j = 0; j < m; ++j) {
      const RayWalk& w = walks[j];
      int k = w.first, last = w.last;
      B.start[i + j] = k <= last ? w.distance(k) : std::numeric_limits<float>::infinity();
      if (f.options.emptySpaceSkipping && k <= last) f.clipToActive(w, k, last, stats);
      B.ox[i + j] = w.origin.x, B.oy[i + j] = w.origin.y, B.oz[i + j] = w.origin.z;
      B.dx[i + j] = w.direction.x, B.dy[i + j] = w.direction.y, B.dz[i + j] = w.direction.z;
      B.t0[i + j] = w.t0, B.first[i + j] = k, B.last[i + j] = last;
    }
  }
  const simd::PacketRays P{n, B.ox.data(), B.oy.data(), B.oz.data(), B.dx.data(), B.dy.data(), B.dz.data(),
                           B.t0.data(), B.first.data(), B.last.data(), f.step};
  simd::PacketAccum a{B.r.data(), B.g.data(), B.b.data(), B.a.data(), B.transmittance.data(), B.depth.data(),
                      B.max.data(), 0, 0, 0};
  f.packetRun(f.simdFrame, P, a);
  stats.rays += std::uint64_t(n);
  stats.samples += a.samples;
  stats.samplesSkipped += a.skipped;
  stats.raysTerminatedEarly += a.done;
  for (int j = 0; j < n; ++j) {
    typename Core::State s{};
    Core::fromAccum(s, simd::Accum{{B.r[j], B.g[j], B.b[j], B.a[j]}, B.depth[j], B.max[j], B.transmittance[j]});
    out[j] = Core::finish(f, s);
    out[j].start = B.start[j];
  }
}

// A batch of n rays: a block of pixels' on the stack, more (an adaptive
// round's) in storage kept per thread.
template <class Core, class WalksOf>
void marchPacket(const PreparedFrame& f, int n, WalksOf&& walksOf, RaySegment* out, RenderStats& stats) {
  if (n <= simd::kPacketLanes) {
    PacketBatch<simd::kPacketLanes> block;
    return marchBatch<Core>(f, n, walksOf, out, stats, block);
  }
  thread_local PacketBatch<0> many;
  marchBatch<Core>(f, n, walksOf, out, stats, many);
}

// The rays through image points (x[i], y[i]), i < n.
template <class Core>
void marchPacketAt(const PreparedFrame& f, const double* x, const double* y, int n, RaySegment* out,
                   RenderStats& stats) {
  RayWalk walks[simd::kPacketLanes];
  marchPacket<Core>(f, n, [&](int i, int m) { return f.walks(x + i, y + i, m, walks), walks; }, out, stats);
}

// Rays whose walks are made already (narrowed by a clipping plane, say), with no geometry hits.
template <class Core>
void marchPacketWalks(const PreparedFrame& f, const RayWalk* walks, int n, RaySegment* out, RenderStats& stats) {
  marchPacket<Core>(f, n, [&](int i, int) { return walks + i; }, out, stats);
}

}  // namespace vol2
