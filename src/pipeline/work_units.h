#pragma once
// Image-space partitioning (paper §6.2): the sample grid of a frame, the work
// units the master hands out (sample rows, or sample squares), and the bands
// of rows the compositors own.
#include <algorithm>
#include <vector>

#include "pipeline/frame_spec.h"
#include "sampling/adaptive_square.h"
#include "vol2/renderer.h"

namespace vol2 {

struct CastMask;

// Samples sit on pixel centres every `spacing` pixels: sample (i, j) is the
// ray through pixel (i*spacing, j*spacing), so the grids of coarser levels
// are subsets of the finer ones.
struct SampleGrid {
  int width = 0, height = 0, spacing = 1;
  static SampleGrid of(const FrameSpec& spec);
  int columns() const { return (width - 1) / spacing + 1; }
  int rows() const { return (height - 1) / spacing + 1; }
};

// A rectangle of the sample grid, [x0, x1) x [y0, y1).
struct SampleRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  int count() const { return (x1 - x0) * (y1 - y0); }
  bool empty() const { return x1 <= x0 || y1 <= y0; }
  // non-empty and wholly inside o
  bool inside(const SampleRect& o) const { return !empty() && x0 >= o.x0 && y0 >= o.y0 && x1 <= o.x1 && y1 <= o.y1; }
  SampleRect intersect(const SampleRect& o) const;
  bool operator==(const SampleRect&) const = default;
  template <class A> void fields(A& a) { a(x0, y0, x1, y1); }
};

// The paper's squares are 64 pixels on a side: 80 of them tile 640x512.
constexpr int kSquarePixels = 64;

std::vector<SampleRect> workUnits(const FrameSpec& spec);

// Which samples of `rect` this frame casts, and where their segments go, in
// row-major order: slot[k] for the k-th position of the rect (row by row) is
// its index among the cast ones, or -1; returns how many are cast. A frame
// casts a sample unless a coarser level of the same view already did
// (successive refinement) or, with `castBefore` (FrameSpec::reuseCast, a
// mask over rect), the adaptive frame before did; and with partial updating
// only if it belongs to this frame's phase of a regular grid — sample
// coordinates mod 2 against the frame's phase, so every sample is renewed
// once in 2 or 4 frames with no bookkeeping (paper §6.3).
int castSlots(const FrameSpec& spec, const SampleRect& rect, std::vector<int>& slot,
              const CastMask* castBefore = nullptr);
// The sample rows of compositor `band` of `bands`: the samples whose pixel
// row lies in the band's horizontal strip of the image (fixed in pixels, so
// that a compositor keeps its part of the image from one level to the next).
SampleRect bandRect(const SampleGrid& grid, int band, int bands);
// How this frame samples a square adaptively: side and first step in samples.
struct SquareSampling {
  int side = 1, coarse = 1;
  Subdivision mode = Subdivision::Off;
  float threshold = 0;
  bool surfaces = false;  // compare surface codes (isosurfaces)
  SquareRefinement start() const { return SquareRefinement(side, coarse, mode, threshold, surfaces); }
};
SquareSampling squareSampling(const FrameSpec& spec);
inline SquareSample sampleOf(const RaySegment& r) { return {r.rgba, r.surfaces, r.start, r.depth, r.value}; }

// The band whose rows hold sample row `row`.
int bandOfRow(const SampleGrid& grid, int row, int bands);

}  // namespace vol2
