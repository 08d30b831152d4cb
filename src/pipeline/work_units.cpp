#include "pipeline/work_units.h"

#include <algorithm>
#include <numeric>

#include "pipeline/cast_mask.h"

namespace vol2 {

SampleGrid SampleGrid::of(const FrameSpec& spec) {
  return {spec.options.width, spec.options.height, std::max(1, spec.spacing)};
}

SampleRect SampleRect::intersect(const SampleRect& o) const {
  return {std::max(x0, o.x0), std::max(y0, o.y0), std::min(x1, o.x1), std::min(y1, o.y1)};
}

// whether this frame casts sample (i, j) (see castSlots)
static bool castsSample(const FrameSpec& spec, int i, int j) {
  const int s = std::max(1, spec.spacing), r = spec.reuseSpacing;
  if (r > s && (i * s) % r == 0 && (j * s) % r == 0) return false;
  switch (spec.partialPhases) {
    case 2: return (i + j) % 2 == spec.partialPhase;
    case 4: return (i % 2) + 2 * (j % 2) == spec.partialPhase;
    default: return true;
  }
}

// castsSample everywhere: no coarser level reused, no partial updating
static bool castsEverySample(const FrameSpec& spec) {
  return spec.reuseSpacing <= std::max(1, spec.spacing) && spec.partialPhases != 2 && spec.partialPhases != 4;
}

int castSlots(const FrameSpec& spec, const SampleRect& rect, std::vector<int>& slot, const CastMask* castBefore) {
  const int n = rect.empty() ? 0 : rect.count();
  slot.resize(std::size_t(n));
  if (!castBefore && castsEverySample(spec)) {  // a full frame: in order, without asking for each of its 262144 samples
    std::iota(slot.begin(), slot.end(), 0);
    return n;
  }
  int casts = 0;
  auto k = slot.begin();
  for (int y = rect.y0; y < rect.y1; ++y)
    for (int x = rect.x0; x < rect.x1; ++x)
      *k++ = castsSample(spec, x, y) && !(castBefore && castBefore->has(x, y)) ? casts++ : -1;
  return casts;
}

// the first sample whose pixel coordinate is at least `pixel`
static int firstSampleAt(int pixel, int spacing) { return (pixel + spacing - 1) / spacing; }

std::vector<SampleRect> workUnits(const FrameSpec& spec) {
  SampleGrid g = SampleGrid::of(spec);
  std::vector<SampleRect> units;
  if (spec.balance == Balance::Rows) {
    for (int j = 0; j < g.rows(); ++j) units.push_back({0, j, g.columns(), j + 1});
    return units;
  }
  for (int py = 0; py < g.height; py += kSquarePixels)
    for (int px = 0; px < g.width; px += kSquarePixels) {
      SampleRect r{firstSampleAt(px, g.spacing), firstSampleAt(py, g.spacing),
                   std::min(firstSampleAt(px + kSquarePixels, g.spacing), g.columns()),
                   std::min(firstSampleAt(py + kSquarePixels, g.spacing), g.rows())};
      if (!r.empty()) units.push_back(r);
    }
  return units;
}

SampleRect bandRect(const SampleGrid& g, int band, int bands) {
  int top = int(long(g.height) * band / bands), bottom = int(long(g.height) * (band + 1) / bands);
  return {0, firstSampleAt(top, g.spacing), g.columns(),
          std::min(firstSampleAt(bottom, g.spacing), g.rows())};
}

SquareSampling squareSampling(const FrameSpec& spec) {
  SquareSampling q;
  const int s = std::max(1, spec.spacing);
  q.side = std::max(1, kSquarePixels / s);
  q.coarse = std::clamp(spec.adaptiveFrom / s, 1, q.side);
  q.mode = spec.adaptive == 1 ? Subdivision::Full : spec.adaptive == 2 ? Subdivision::Partial : Subdivision::Off;
  q.threshold = spec.threshold;
  q.surfaces = spec.surfaceCodes;  // isosurfaces and geometry (codes are 0 otherwise)
  return q;
}

int bandOfRow(const SampleGrid& g, int row, int bands) {
  for (int b = 0; b < bands; ++b)
    if (row < bandRect(g, b, bands).y1) return b;
  return bands - 1;
}

}  // namespace vol2
