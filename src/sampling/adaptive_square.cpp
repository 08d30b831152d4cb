#include "sampling/adaptive_square.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace vol2 {

namespace {

bool powerOfTwo(int v) { return v > 0 && (v & (v - 1)) == 0; }

void checkSteps(int side, int coarse) {
  if (!powerOfTwo(side))
    throw std::invalid_argument("adaptive square: side must be a power of two, got " + std::to_string(side));
  if (!powerOfTwo(coarse) || coarse > side)
    throw std::invalid_argument("adaptive square: coarse step must be a power of two <= side (" +
                                std::to_string(side) + "), got " + std::to_string(coarse));
}

// The value and code for a filled position from the positions it lies
// between (two ends of an edge or four corners of a cell, row-major order).
template <int N>
void fillFrom(AdaptiveSquare& sq, int target, const int (&from)[N]) {
  glm::vec4 sum{0.0f};
  for (int i : from) sum += sq.values[std::size_t(i)].rgba;
  SquareSample& out = sq.values[std::size_t(target)];
  out.rgba = sum * (1.0f / float(N));
  bool same = true;
  for (int i : from) same = same && sq.values[std::size_t(i)].surfaces == sq.values[std::size_t(from[0])].surfaces;
  int pick = from[0];
  if (!same)
    for (int i : from)
      if (sq.cast[std::size_t(i)]) {
        pick = i;
        break;
      }
  out.surfaces = sq.values[std::size_t(pick)].surfaces;
  out.start = out.depth = std::numeric_limits<float>::infinity();
  out.value = -1;
  for (int i : from) {
    const SquareSample& v = sq.values[std::size_t(i)];
    out.start = std::min(out.start, v.start);
    out.depth = std::min(out.depth, v.depth);
    out.value = std::max(out.value, v.value);
  }
}

// Fill the uncast positions that first appear at step s/2: midpoints of the
// s-lattice's edges and centres of its cells. Edge midpoints first, since
// nothing at this level reads them; centres use only the s-lattice corners.
void fillLevel(AdaptiveSquare& sq, int s) {
  const int n = sq.side, h = s / 2;
  for (int y = 0; y <= n; y += s)
    for (int x = 0; x < n; x += s) {
      int m = sq.index(x + h, y);
      if (!sq.cast[std::size_t(m)]) fillFrom(sq, m, {sq.index(x, y), sq.index(x + s, y)});
    }
  for (int y = 0; y < n; y += s)
    for (int x = 0; x <= n; x += s) {
      int m = sq.index(x, y + h);
      if (!sq.cast[std::size_t(m)]) fillFrom(sq, m, {sq.index(x, y), sq.index(x, y + s)});
    }
  for (int y = 0; y < n; y += s)
    for (int x = 0; x < n; x += s) {
      int c = sq.index(x + h, y + h);
      if (!sq.cast[std::size_t(c)])
        fillFrom(sq, c, {sq.index(x, y), sq.index(x + s, y), sq.index(x, y + s), sq.index(x + s, y + s)});
    }
}

class Sampler {
 public:
  Sampler(AdaptiveSquare& sq, float threshold, bool useSurfaces,
          const std::function<SquareSample(int, int)>& cast)
      : sq_(sq), threshold_(threshold), useSurfaces_(useSurfaces), castFn_(cast) {}

  // Memoized: a position shared by several cells or edges is cast once.
  void take(int x, int y) {
    std::size_t i = std::size_t(sq_.index(x, y));
    if (sq_.cast[i]) return;
    sq_.values[i] = castFn_(x, y);
    sq_.cast[i] = 1;
    ++sq_.raysCast;
  }

  bool isCast(int i) const { return sq_.cast[std::size_t(i)] != 0; }
  bool differ(int a, int b) const {
    return samplesDiffer(sq_.values[std::size_t(a)], sq_.values[std::size_t(b)], threshold_, useSurfaces_);
  }
  // Partial subdivision's pair test (see refinePartial).
  bool varies(int a, int b) const { return (isCast(a) || isCast(b)) && differ(a, b); }

  // Conventional subdivision at step s: a cell whose four corners were cast
  // and differ (any of the six pairs) gets all five new samples. Below the
  // coarse level only the sub-cells of subdivided cells have four cast
  // corners (a centre is cast only by its own cell), so this is the usual
  // recursion, level by level.
  void refineFull(int s) {
    const int n = sq_.side, h = s / 2;
    for (int y = 0; y < n; y += s)
      for (int x = 0; x < n; x += s) {
        const int c[4] = {sq_.index(x, y), sq_.index(x + s, y), sq_.index(x, y + s), sq_.index(x + s, y + s)};
        if (!(isCast(c[0]) && isCast(c[1]) && isCast(c[2]) && isCast(c[3]))) continue;
        if (!anyPair(c, [&](int a, int b) { return differ(a, b); })) continue;
        take(x + h, y);
        take(x, y + h);
        take(x + s, y + h);
        take(x + h, y + s);
        take(x + h, y + h);
      }
  }

  // Partial subdivision at step s. Every s-lattice position has a value by
  // now: cast, or filled from the coarser level. The rule:
  //   * a pair of positions VARIES when at least one of the two was cast and
  //     the two values differ (an uncast position stands in with its filled
  //     value, i.e. what the image would show there);
  //   * an edge's midpoint is cast when the edge's two ends vary;
  //   * a cell's centre is cast when any of the six pairs of its corners
  //     varies ("any samples within the square vary").
  // A pair of two filled positions is never compared: both values are
  // interpolations of coarser samples whose differences were already acted
  // on at the coarser level, and comparing them would refine uniform regions
  // on interpolation artefacts alone.
  // Why the filled value takes part (rather than comparing cast samples only):
  // when a cell straddles a boundary, its centre C is cast, while the
  // midpoint M of an edge whose two ends agree is not; if the boundary bends
  // between C and M (C differs from the filled M), the half-edge C-M must be
  // split, or the boundary there is left to interpolation. With cast-cast
  // pairs only, a disc of radius 18 in a 64-square sampled from a coarse step
  // of 16 ends with 44 positions off by more than 0.5 from the fully cast
  // image; with this rule 0, at 297 rays against Full's 569 (measured while
  // developing this module).
  // An edge's decisions depend only on the positions along that edge, so two
  // squares sharing an edge cast and fill it identically (no seams), and
  // neighbouring cells inside a square agree on their shared edges.
  void refinePartial(int s) {
    const int n = sq_.side, h = s / 2;
    for (int y = 0; y <= n; y += s)
      for (int x = 0; x < n; x += s)
        if (varies(sq_.index(x, y), sq_.index(x + s, y))) take(x + h, y);
    for (int y = 0; y < n; y += s)
      for (int x = 0; x <= n; x += s)
        if (varies(sq_.index(x, y), sq_.index(x, y + s))) take(x, y + h);
    for (int y = 0; y < n; y += s)
      for (int x = 0; x < n; x += s) {
        const int c[4] = {sq_.index(x, y), sq_.index(x + s, y), sq_.index(x, y + s), sq_.index(x + s, y + s)};
        if (anyPair(c, [&](int a, int b) { return varies(a, b); })) take(x + h, y + h);
      }
    fillLevel(sq_, s);  // the midpoints' filled values, to compare against the centres
    for (int y = h; y < n; y += s)
      for (int x = h; x < n; x += s)
        if (isCast(sq_.index(x, y))) castDisagreeingInteriorMidpoints(x, y, h);
  }

  // A cast centre tells something its cell's edges could not: a boundary
  // that enters the cell between two agreeing corners (a thin feature, or a
  // silhouette nearly tangent to the edge). Each edge midpoint of the cell
  // that is not on the square's border and whose filled value disagrees with
  // the centre is cast too, so the edge positions around it are compared at
  // the next level instead of being left to interpolation (which draws the
  // missed crossing as a streak along the edge). Border midpoints are left
  // to the edge's own rule, so that neighbouring squares still sample a
  // shared edge identically.
  void castDisagreeingInteriorMidpoints(int cx, int cy, int h) {
    const int n = sq_.side, centre = sq_.index(cx, cy);
    const int mid[4][2] = {{cx, cy - h}, {cx, cy + h}, {cx - h, cy}, {cx + h, cy}};
    for (const auto& m : mid) {
      if (m[0] <= 0 || m[0] >= n || m[1] <= 0 || m[1] >= n) continue;
      const int i = sq_.index(m[0], m[1]);
      if (!isCast(i) && differ(i, centre)) take(m[0], m[1]);
    }
  }

 private:
  template <class F>
  static bool anyPair(const int (&c)[4], F&& test) {
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j)
        if (test(c[i], c[j])) return true;
    return false;
  }

  AdaptiveSquare& sq_;
  float threshold_;
  bool useSurfaces_;
  const std::function<SquareSample(int, int)>& castFn_;
};

}  // namespace

bool samplesDiffer(const SquareSample& a, const SquareSample& b, float threshold, bool useSurfaces) {
  if (useSurfaces && a.surfaces != b.surfaces) return true;
  for (int c = 0; c < 4; ++c)
    if (std::fabs(a.rgba[c] - b.rgba[c]) > threshold) return true;
  return false;
}

AdaptiveSquare sampleSquare(int side, int coarse, Subdivision mode, float threshold, bool useSurfaces,
                            const std::function<SquareSample(int x, int y)>& cast) {
  checkSteps(side, coarse);
  if (!cast) throw std::invalid_argument("adaptive square: no cast function");
  AdaptiveSquare sq;
  sq.side = side;
  const std::size_t count = std::size_t(side + 1) * std::size_t(side + 1);
  sq.values.assign(count, SquareSample{});
  sq.cast.assign(count, 0);
  Sampler sampler(sq, threshold, useSurfaces, cast);

  const int start = mode == Subdivision::Off ? 1 : coarse;
  for (int y = 0; y <= side; y += start)
    for (int x = 0; x <= side; x += start) sampler.take(x, y);
  if (mode == Subdivision::Off) return sq;

  // Level by level: decide and cast the step-s/2 positions from the
  // s-lattice, then fill those not cast so the next level can compare them.
  for (int s = coarse; s >= 2; s /= 2) {
    if (mode == Subdivision::Full)
      sampler.refineFull(s);
    else
      sampler.refinePartial(s);
    fillLevel(sq, s);
  }
  return sq;
}

void interpolateUncast(AdaptiveSquare& square, int coarse) {
  checkSteps(square.side, coarse);
  const std::size_t count = std::size_t(square.side + 1) * std::size_t(square.side + 1);
  if (square.values.size() != count || square.cast.size() != count)
    throw std::invalid_argument("adaptive square: values and cast must hold (side+1)^2 entries");
  for (int s = coarse; s >= 2; s /= 2) fillLevel(square, s);
}

}  // namespace vol2
