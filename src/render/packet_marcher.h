#pragma once
// Rays marched as a batch through a packet kernel, one per lane (simd.h), for
// the modes that have one; a ray through geometry a piece between its hits
// at a time. Each ray is clipped to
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

// A batch's rays and their accumulators, for up to Capacity rays (0: any
// number, kept per thread so that a frame's many batches reuse it).
template <std::size_t Capacity>
struct PacketBatch {
  template <class T>
  using Array = std::conditional_t<Capacity == 0, std::vector<T>, std::array<T, Capacity>>;
  Array<float> ox, oy, oz, dx, dy, dz, t0, start;
  Array<int> first, last;
  Array<float> r, g, b, a, transmittance, depth, max;  // the kernel goes on from its mode's

  // Room for n rays in whole packets, each ray's accumulators at `initial`:
  // lanes past n hold empty rays (no samples, at a position the kernel can
  // compute), as a kernel that fills every lane at once reads them.
  void prepare(int n, const simd::Accum& initial) {
    const int size = std::max(simd::kPacketLanes, simd::wholeGroups(n));
    if constexpr (Capacity == 0) {
      for (auto* v : {&ox, &oy, &oz, &dx, &dy, &dz, &t0, &start, &r, &g, &b, &a, &transmittance, &depth, &max})
        v->resize(std::size_t(size));
      first.resize(std::size_t(size)), last.resize(std::size_t(size));
    }
    for (int j = 0; j < size; ++j) setAccum(j, initial);
    for (int j = n; j < size; ++j) ox[j] = oy[j] = oz[j] = dx[j] = dy[j] = dz[j] = t0[j] = 0, first[j] = 0, last[j] = -1;
  }
  void setAccum(int j, const simd::Accum& x) {
    r[j] = x.rgba[0], g[j] = x.rgba[1], b[j] = x.rgba[2], a[j] = x.rgba[3];
    transmittance[j] = x.transmittance, depth[j] = x.depth, max[j] = x.max;
  }
  simd::Accum accum(int j) const { return {{r[j], g[j], b[j], a[j]}, depth[j], max[j], transmittance[j]}; }
};

// Ray j of the batch takes its walk's samples, clipped to the frame's active cells.
template <class Batch>
void loadRay(const PreparedFrame& f, const RayWalk& w, int j, RenderStats& stats, Batch& B) {
  int k = w.first, last = w.last;
  B.start[j] = k <= last ? w.distance(k) : std::numeric_limits<float>::infinity();
  if (f.options.emptySpaceSkipping && k <= last) f.clipToActive(w, k, last, stats);
  B.ox[j] = w.origin.x, B.oy[j] = w.origin.y, B.oz[j] = w.origin.z;
  B.dx[j] = w.direction.x, B.dy[j] = w.direction.y, B.dz[j] = w.direction.z;
  B.t0[j] = w.t0, B.first[j] = k, B.last[j] = last;
}

// The packet kernel over the batch's n rays, from the accumulators they
// hold, a packet (the frame's lanes) at a time in the batch's order: rays
// given next to each other should lie close together. A thread casts
// neighbouring packets one after another (a tile's blocks, a round's rays in
// Z order), so each packet takes the maximum guess the one before it left.
template <class Batch>
void runBatch(const PreparedFrame& f, int n, RenderStats& stats, Batch& B) {
  thread_local float maximumGuess = -1;
  for (int i = 0; i < n; i += f.packetLanes) {
    const simd::PacketRays P{std::min(f.packetLanes, n - i), &B.ox[i], &B.oy[i], &B.oz[i], &B.dx[i], &B.dy[i],
                             &B.dz[i], &B.t0[i], &B.first[i], &B.last[i], f.step};
    simd::PacketAccum a{&B.r[i], &B.g[i], &B.b[i], &B.a[i], &B.transmittance[i], &B.depth[i], &B.max[i],
                        0, 0, 0, maximumGuess};
    f.packetRun(f.simdFrame, P, a);
    maximumGuess = a.maximumGuess;
    stats.samples += a.samples;
    stats.samplesSkipped += a.skipped;
    stats.raysTerminatedEarly += a.done;
  }
}

// walksOf(i, m): the walks of the batch's rays i .. i+m-1 (m at most a
// packet's lanes), none with geometry hits.
template <class Core, class Batch, class WalksOf>
void marchBatch(const PreparedFrame& f, int n, WalksOf&& walksOf, RaySegment* out, RenderStats& stats, Batch& B) {
  B.prepare(n, Core::toAccum(typename Core::State{}));
  for (int i = 0; i < n; i += simd::kPacketLanes) {
    const int m = std::min(simd::kPacketLanes, n - i);
    const RayWalk* walks = walksOf(i, m);
    for (int j = 0; j < m; ++j) loadRay(f, walks[j], i + j, stats, B);
  }
  runBatch(f, n, stats, B);
  stats.rays += std::uint64_t(n);
  for (int j = 0; j < n; ++j) {
    typename Core::State s{};
    Core::fromAccum(s, B.accum(j));
    out[j] = Core::finish(f, s);
    out[j].start = B.start[j];
  }
}

// A batch of n rays: a block of pixels' on the stack, more (an adaptive
// round's, a pass's) in storage kept per thread.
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

// Rays whose walks are made already (narrowed by a clipping plane, say), some
// with geometry hits. A ray with hits is marched a piece at a time, each
// piece the samples up to its next hit: a pass takes every ray's next piece
// through the packet kernel, from the state the ray had, then composites the
// hits behind it (Core::geometry) as marchSamples does. The kernel continues
// a ray's state with its own run's float operations, so the image is
// marchRay's bit for bit.
template <class Core>
void marchPacketWalks(const PreparedFrame& f, const RayWalk* walks, int n, RaySegment* out, RenderStats& stats) {
  if (std::none_of(walks, walks + n, [](const RayWalk& w) { return w.hits; }))
    return marchPacket<Core>(f, n, [&](int i, int) { return walks + i; }, out, stats);
  struct Ray {
    typename Core::State state{};
    int k;                             // its next sample
    const GeometryHit *hit, *hitsEnd;  // the hits not composited yet
  };
  thread_local std::vector<Ray> rays;
  thread_local std::vector<int> going, pass;
  thread_local PacketBatch<0> B;
  rays.resize(std::size_t(n));
  going.clear();
  for (int i = 0; i < n; ++i) {
    const RayWalk& w = walks[i];
    rays[std::size_t(i)] = {{}, w.first, w.hits ? w.hits->begin() : nullptr, w.hits ? w.hits->end() : nullptr};
    going.push_back(i);
  }
  stats.rays += std::uint64_t(n);
  auto finish = [&](int i) {
    const RayWalk& w = walks[i];
    out[i] = Core::finish(f, rays[std::size_t(i)].state);
    out[i].start = w.first <= w.last ? w.distance(w.first) : std::numeric_limits<float>::infinity();
    if (w.hits && w.hits->count > 0) out[i].start = std::min(out[i].start, w.hits->hit[0].t);
  };
  // the hits in front of sample k (all: k past the ray's samples); false: the ray is done
  auto compositeHitsBefore = [&](Ray& r, int k) {
    for (; r.hit != r.hitsEnd && r.hit->k <= k; ++r.hit)
      if (!Core::geometry(f, r.state, *r.hit)) return false;
    return true;
  };
  while (!going.empty()) {
    pass.clear();
    for (int i : going) {
      Ray& r = rays[std::size_t(i)];
      const int last = walks[i].last;
      if (!compositeHitsBefore(r, r.k > last ? std::numeric_limits<int>::max() : r.k)) {
        ++stats.raysTerminatedEarly;
        finish(i);
      } else if (r.k > last) {
        finish(i);
      } else {
        pass.push_back(i);
      }
    }
    const int m = int(pass.size());
    if (m == 0) break;
    B.prepare(m, Core::toAccum(typename Core::State{}));
    for (int j = 0; j < m; ++j) {
      const int i = pass[std::size_t(j)];
      Ray& r = rays[std::size_t(i)];
      RayWalk piece = walks[i];
      piece.first = r.k;
      if (r.hit != r.hitsEnd) piece.last = std::min(piece.last, r.hit->k - 1);
      r.k = piece.last + 1;
      B.setAccum(j, Core::toAccum(r.state));
      loadRay(f, piece, j, stats, B);
    }
    runBatch(f, m, stats, B);
    going.clear();
    for (int j = 0; j < m; ++j) {
      const int i = pass[std::size_t(j)];
      Ray& r = rays[std::size_t(i)];
      Core::fromAccum(r.state, B.accum(j));
      if (Core::stopped(f, r.state)) finish(i);  // the kernel counted it as terminated
      else going.push_back(i);
    }
  }
}

}  // namespace vol2
