#pragma once
// The ray marching loop shared by every core function. It walks the ray
// through the macrocell grid cell by cell (3-D DDA): a cell that cannot
// contribute is passed over in one jump (its sample positions are counted as
// skipped), the samples of a useful cell are taken back to back with no
// further checks. Sample positions do not depend on skipping.
#include <algorithm>
#include <cmath>
#include <limits>

#include "render/prepared_frame.h"
#include "render/trilinear.h"

namespace vol2 {

template <class T> const T* codesOf(const RenderField& f);
template <> inline const std::uint8_t* codesOf<std::uint8_t>(const RenderField& f) { return f.codes8(); }
template <> inline const std::uint16_t* codesOf<std::uint16_t>(const RenderField& f) { return f.codes16(); }

// Incremental traversal of the macrocell grid along a ray (Amanatides & Woo).
struct CellWalk {
  glm::ivec3 cell, stepSign;
  glm::vec3 tNext, tDelta;  // world t of the next boundary per axis; t per cell
  glm::ivec3 cells;

  CellWalk(const RayWalk& w, glm::vec3 start, glm::ivec3 gridCells) : cells(gridCells) {
    constexpr float c = float(Macrocells::kCell);
    cell = glm::min(glm::ivec3(start / c), cells - 1);
    for (int a = 0; a < 3; ++a) {
      float d = w.direction[a];
      if (d > 0) {
        stepSign[a] = 1, tDelta[a] = c / d;
        tNext[a] = (float(cell[a] + 1) * c - w.origin[a]) / d;
      } else if (d < 0) {
        stepSign[a] = -1, tDelta[a] = -c / d;
        tNext[a] = (float(cell[a]) * c - w.origin[a]) / d;
      } else {
        stepSign[a] = 0, tDelta[a] = tNext[a] = std::numeric_limits<float>::infinity();
      }
    }
  }
  float exitT() const { return std::min({tNext.x, tNext.y, tNext.z}); }
  // false once the ray has left the grid
  bool advance() {
    int a = tNext.x < tNext.y ? (tNext.x < tNext.z ? 0 : 2) : (tNext.y < tNext.z ? 1 : 2);
    cell[a] += stepSign[a];
    tNext[a] += tDelta[a];
    return cell[a] >= 0 && cell[a] < cells[a];
  }
};

template <class Core, class T>
RaySegment marchSamples(const PreparedFrame& f, const RayWalk& w, RenderStats& stats) {
  typename Core::State s{};
  const T* codes = codesOf<T>(f.field);
  const BrickLayout& layout = f.field.layout();
  const Macrocells& grid = f.field.cells();
  const glm::vec3 maxPos = glm::vec3(layout.dims - 1);
  const bool skipping = f.options.emptySpaceSkipping;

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
  int k = w.first;
  if (!compositeHitsBefore(k)) return done();
  int hitK = hit != hitsEnd ? hit->k : std::numeric_limits<int>::max();

  CellWalk cw(w, glm::clamp(w.at(w.first), glm::vec3(0), maxPos), grid.cells);
  const float invStep = 1.0f / w.step;  // a multiply per cell instead of a divide
  bool resumed = true;  // the sample before k was not taken
  for (bool inGrid = true; k <= w.last;) {
    // samples [k, end) lie in the current cell; past the grid, all that remain
    int cellEnd = inGrid ? std::clamp(int(std::ceil(cw.exitT() * invStep)), k, w.last + 1) : w.last + 1;
    int end = std::min(cellEnd, hitK);
    if (end > k) {
      std::size_t ci = grid.index(cw.cell.x, cw.cell.y, cw.cell.z);
      if (skipping && inGrid && (!f.cellActive(ci) || !Core::worthVisiting(s, grid.hi[ci]))) {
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
    if (inGrid) inGrid = cw.advance();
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
  segment.start = samples ? float(w.first) * w.step : std::numeric_limits<float>::infinity();
  if (w.hits && w.hits->count > 0) segment.start = std::min(segment.start, w.hits->hit[0].t);
  return segment;
}

}  // namespace vol2
