#pragma once
// The ray marching loop shared by every core function. It walks the ray
// through the macrocell grid cell by cell (3-D DDA): a cell that cannot
// contribute is passed over in one jump (its sample positions are counted as
// skipped), the samples of a useful cell are taken back to back with no
// further checks. Where a vector kernel runs the mode and the ray hits no
// geometry, the kernel judges the cells as it goes and the walk only passes
// over the cells between its calls (marchInKernel). Sample positions do not
// depend on skipping.
#include <algorithm>
#include <cmath>
#include <limits>

#include "render/prepared_frame.h"
#include "render/simd.h"
#include "render/trilinear.h"

namespace vol2 {

template <class T> const T* codesOf(const RenderField& f);
template <> inline const std::uint8_t* codesOf<std::uint8_t>(const RenderField& f) { return f.codes8(); }
template <> inline const std::uint16_t* codesOf<std::uint16_t>(const RenderField& f) { return f.codes16(); }

// Incremental traversal of the macrocell grid along a ray (Amanatides & Woo),
// keeping the cell's index into the grid and, per axis, how many cells are
// left before the ray leaves the grid.
struct CellWalk {
  float tNext[3], tDelta[3];  // t - t0 (world) of the next boundary per axis; t per cell
  std::ptrdiff_t stride[3];   // index change of a step along each axis
  int left[3];                // steps left inside the grid along each axis
  std::size_t index;          // Macrocells::index of the current cell

  CellWalk(const RayWalk& w, glm::vec3 start, const Macrocells& grid) {
    constexpr float c = float(Macrocells::kCell);
    const glm::ivec3 cells = grid.cells;
    const glm::ivec3 cell = grid.cellOf(start);
    const std::ptrdiff_t axisStride[3] = {1, cells.x, std::ptrdiff_t(cells.x) * cells.y};
    index = grid.index(cell.x, cell.y, cell.z);
    for (int a = 0; a < 3; ++a) {
      float d = w.direction[a];
      if (d > 0) {
        stride[a] = axisStride[a], left[a] = cells[a] - 1 - cell[a], tDelta[a] = c / d;
        tNext[a] = (float(cell[a] + 1) * c - w.origin[a]) / d - w.t0;
      } else if (d < 0) {
        stride[a] = -axisStride[a], left[a] = cell[a], tDelta[a] = -c / d;
        tNext[a] = (float(cell[a]) * c - w.origin[a]) / d - w.t0;
      } else {
        stride[a] = 0, left[a] = std::numeric_limits<int>::max();
        tDelta[a] = tNext[a] = std::numeric_limits<float>::infinity();
      }
    }
  }
  float exitT() const { return std::min(tNext[0], std::min(tNext[1], tNext[2])); }
  // false once the ray has left the grid. The axis is chosen by selects, not
  // a branch (which a ray's mix of axes mispredicts) nor an index (which
  // keeps the walk in memory): the walk stays in registers.
  bool advance() {
    const bool x = tNext[0] < tNext[1] && tNext[0] < tNext[2];  // else y or z, z on a tie
    const bool y = !x && tNext[1] < tNext[2], z = !x && !y;
    if ((x ? left[0] : y ? left[1] : left[2]) == 0) return false;
    left[0] -= x, left[1] -= y, left[2] -= z;
    index = std::size_t(std::ptrdiff_t(index) + (x ? stride[0] : y ? stride[1] : stride[2]));
    tNext[0] += x ? tDelta[0] : 0.0f;
    tNext[1] += y ? tDelta[1] : 0.0f;
    tNext[2] += z ? tDelta[2] : 0.0f;
    return true;
  }
};

// Samples a joined run of cells reaches before it is taken: the first run of
// a ray is short (a ray that turns opaque at once walks few cells for
// nothing), each next one twice as long up to a length that amortises a
// run's setup.
constexpr int kFirstJoinedRun = 16, kLongestJoinedRun = 64;

inline simd::RayData rayDataOf(const RayWalk& w) {
  return {w.origin.x, w.origin.y, w.origin.z, w.direction.x, w.direction.y, w.direction.z, w.step, w.t0};
}

// The first sample from k on that lies in a cell worth visiting, or past the
// grid (last + 1: none); the samples passed over count as skipped.
template <class Worth>
int firstSampleWorthVisiting(const PreparedFrame& f, const RayWalk& w, int k, int last, Worth worth,
                             RenderStats& stats) {
  const glm::vec3 maxPos = glm::vec3(f.field.layout().dims - 1);
  const glm::vec3 start = glm::clamp(w.at(k), glm::vec3(0), maxPos);
  const Macrocells& grid = f.field.cells();
  if (worth(grid.indexOf(start))) return k;  // as on most dense rays: no walk to set up
  CellWalk cw(w, start, grid);
  const float invStep = 1.0f / w.step;
  // cell after cell until one is worth it, the ray's samples end (the first
  // sample past a cell's exit, ceil(exit / step), beyond last) or it leaves
  // the grid; the sample index is worked out once, at the last exit
  float exit;
  do exit = cw.exitT();
  while (!(exit * invStep > float(last)) && cw.advance() && !worth(cw.index));
  const int end = std::clamp(int(std::ceil(exit * invStep)), k, last + 1);
  stats.samplesSkipped += std::uint64_t(end - k);
  return end;
}

// A ray without geometry where the vector kernel judges the cells itself, a
// group of samples (one per lane) at a time: a dense ray is one call, with no
// walk ahead of its samples; the walk passes over the cells between calls.
template <class Core>
RaySegment marchInKernel(const PreparedFrame& f, const RayWalk& w, int k, int last, RenderStats& stats) {
  typename Core::State s{};
  simd::Accum acc = Core::toAccum(s);
  const simd::RayData ray = rayDataOf(w);
  const std::vector<std::uint16_t>& cellHi = f.field.cells().hi;
  auto worth = [&](std::size_t ci) { return f.cellActive(ci) && Core::worthVisiting(s, cellHi[ci]); };
  const bool skipping = f.skipsCells();
  bool finished = false;
  while (k <= last && !finished) {
    if (skipping) {
      Core::fromAccum(s, acc);  // what the cells are judged by (mip: the maximum so far)
      if ((k = firstSampleWorthVisiting(f, w, k, last, worth, stats)) > last) break;
    }
    const int taken = f.simdRun(f.simdFrame, ray, k, last + 1, acc, finished);
    stats.samples += std::uint64_t(taken);
    k += taken;
  }
  Core::fromAccum(s, acc);
  if (finished) ++stats.raysTerminatedEarly;
  return Core::finish(f, s);
}

template <class Core, class T>
RaySegment marchSamples(const PreparedFrame& f, const RayWalk& w, RenderStats& stats) {
  typename Core::State s{};
  const T* codes = codesOf<T>(f.field);
  const BrickLayout& layout = f.field.layout();
  const Macrocells& grid = f.field.cells();
  const glm::vec3 maxPos = glm::vec3(layout.dims - 1);
  const bool skipping = f.skipsCells();

  // Positions come from k alone, so they do not depend on skipping. They lie
  // in [0, dims-1] up to rounding, which truncation and the repeated last
  // table entry absorb: no clamp is needed in the loop.
  auto takeSample = [&](int k, glm::vec3& p, Corners& c) {
    p = w.at(k);
    c = cornersAt(layout, p);
    ++stats.samples;
    return sampleCodes(codes, c);
  };

  // Geometry hits (ray setup found them) are merged in by distance: a hit
  // is composited once the samples in front of it are.
  const GeometryHit *hit = nullptr, *hitsEnd = nullptr;
  if (w.hits) hit = w.hits->begin(), hitsEnd = w.hits->end();
  auto compositeHitsBefore = [&](int k) {  // false: the ray is done
    for (; hit != hitsEnd && hit->k <= k; ++hit)
      if (!Core::geometry(f, s, *hit)) return false;
    return true;
  };
  auto done = [&]() {
    ++stats.raysTerminatedEarly;
    return Core::finish(f, s);
  };
  // samples [k, last] are walked; those outside it lie in no active cell
  int k = w.first, last = w.last;
  if (f.options.emptySpaceSkipping) f.clipToActive(w, k, last, stats);
  if constexpr (requires { Core::toAccum(s); }) {
    if (f.simdRun && !w.hits) return marchInKernel<Core>(f, w, k, last, stats);
  }
  if (!compositeHitsBefore(k)) return done();
  int hitK = hit != hitsEnd ? hit->k : std::numeric_limits<int>::max();

  const simd::RayData ray = rayDataOf(w);
  CellWalk cw(w, glm::clamp(w.at(std::min(k, w.last)), glm::vec3(0), maxPos), grid);
  const float invStep = 1.0f / w.step;  // a multiply per cell instead of a divide
  bool resumed = true;  // the sample before k was not taken
  int joinedRun = kFirstJoinedRun;
  auto skipped = [&](std::size_t ci) {
    return skipping && (!f.cellActive(ci) || !Core::worthVisiting(s, grid.hi[ci]));
  };
  for (bool inGrid = true; k <= last;) {
    // samples [k, end) lie in the current cell (up to the next hit); past the grid, all that remain
    int end = std::min(hitK, inGrid ? std::clamp(int(std::ceil(cw.exitT() * invStep)), k, last + 1) : last + 1);
    bool advanced = false;  // cw is already at the cell after the run
    if (end > k) {
      std::size_t ci = cw.index;
      if (inGrid && skipped(ci)) {
        if constexpr (Core::kNeedsPrevious) {
          // a crossing may lie between the last sample taken and this cell's first
          if (!resumed) {
            glm::vec3 p;
            Corners c;
            float v = takeSample(k, p, c);
            if (!Core::sample(f, s, w, k, v, c, p, stats)) return done();
            ++k;
          }
        }
        stats.samplesSkipped += std::uint64_t(std::max(0, end - k));
        resumed = true;
      } else {
        glm::vec3 p;
        Corners c;
        if constexpr (Core::kNeedsPrevious) {
          if (resumed && (k > w.first || w.previousInside)) Core::previous(f, s, takeSample(k - 1, p, c));
        }
        resumed = false;
        if constexpr (!Core::kNeedsPrevious) {
          // the cells after this one that are sampled too join its run (not
          // on a ray with geometry, whose runs end at its hits), up to a
          // run of joinedRun samples: a ray that turns opaque early would
          // otherwise walk all its cells for nothing. mip judges them by the
          // maximum the ray had when the run began: a cell it passes later
          // would have been skipped cannot change the maximum, and a long run
          // costs less than a call per cell
          while (inGrid && end <= last && end - k < joinedRun && !w.hits) {
            advanced = true;
            if (!(inGrid = cw.advance())) {
              end = last + 1;
              break;
            }
            if (skipped(cw.index)) break;
            end = std::clamp(int(std::ceil(cw.exitT() * invStep)), end, last + 1);
          }
        }
        joinedRun = std::min(2 * joinedRun, kLongestJoinedRun);
        bool ran = false;
        if constexpr (requires { Core::toAccum(s); }) {
          if (f.simdRun) {  // the same samples, a group at a time
            simd::Accum acc = Core::toAccum(s);
            bool finished = false;
            stats.samples += std::uint64_t(f.simdRun(f.simdFrame, ray, k, end, acc, finished));
            Core::fromAccum(s, acc);
            if (finished) return done();
            ran = true;
          }
        }
        if (!ran)
          for (; k < end; ++k) {
            float v = takeSample(k, p, c);
            if (!Core::sample(f, s, w, k, v, c, p, stats)) return done();
          }
      }
      k = std::max(k, end);
    }
    if (k == hitK) {  // the cell goes on behind the hit
      if (!compositeHitsBefore(k)) return done();
      hitK = hit != hitsEnd ? hit->k : std::numeric_limits<int>::max();
      continue;
    }
    if (inGrid && !advanced) inGrid = cw.advance();
  }
  if (!compositeHitsBefore(std::numeric_limits<int>::max())) return done();
  return Core::finish(f, s);
}

template <class Core, class T>
RaySegment marchRay(const PreparedFrame& f, const RayWalk& w, RenderStats& stats) {
  const bool samples = w.first <= w.last;
  if (!samples && !w.hits) return Core::finish(f, typename Core::State{});
  RaySegment segment = marchSamples<Core, T>(f, w, stats);
  // where its first sample or hit lies, which orders the slabs' segments
  segment.start = samples ? w.distance(w.first) : std::numeric_limits<float>::infinity();
  if (w.hits && w.hits->count > 0) segment.start = std::min(segment.start, w.hits->hit[0].t);
  return segment;
}

}  // namespace vol2
