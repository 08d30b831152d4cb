#include "sampling/adaptive_square.h"

#include <algorithm>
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
// The sums, minima and maxima without branches on the samples (a fill is
// made for most positions of a square, and which way a branch on them goes
// is not predictable); only codes that disagree take a branch. Inlined into
// fillLevel's loops, which make one for most positions of every square.
template <int N>
[[gnu::always_inline]] inline void fillFrom(SquareSample* values, const std::uint8_t* cast, int target,
                                            const int (&from)[N]) {
  const SquareSample* v[N];
  for (int i = 0; i < N; ++i) v[i] = &values[from[i]];
  __m128 sum = channels(v[0]->rgba);  // 0 + the first, as a sum from zero would be
  float start = v[0]->start, depth = v[0]->depth, value = v[0]->value;
  bool same = true;
  for (int i = 1; i < N; ++i) {
    sum = _mm_add_ps(sum, channels(v[i]->rgba));
    start = std::min(start, v[i]->start), depth = std::min(depth, v[i]->depth), value = std::max(value, v[i]->value);
    same &= v[i]->surfaces == v[0]->surfaces;
  }
  // the code they share; where they disagree, the first cast one's, else the first's
  std::uint32_t surfaces = v[0]->surfaces;
  if (!same) [[unlikely]]
    for (int i = N - 1; i >= 0; --i)
      if (cast[from[i]]) surfaces = v[i]->surfaces;
  SquareSample& out = values[target];
  _mm_storeu_ps(&out.rgba.x, _mm_mul_ps(sum, _mm_set1_ps(1.0f / float(N))));
  out.surfaces = surfaces;
  out.start = start, out.depth = depth, out.value = value;
}

// Fill the uncast positions that first appear at step s/2: midpoints of the
// s-lattice's edges and centres of its cells. Edge midpoints first, since
// nothing at this level reads them; centres use only the s-lattice corners.
// (The square's arrays through local pointers, as in Decisions.)
void fillLevel(AdaptiveSquare& sq, int s) {
  const int n = sq.side, row = n + 1, h = s / 2, down = s * row;
  SquareSample* v = sq.values.data();
  const std::uint8_t* cast = sq.cast.data();
  for (int y = 0; y <= n; y += s)
    for (int i = y * row, end = i + n; i < end; i += s)
      if (!cast[i + h]) fillFrom(v, cast, i + h, {i, i + s});
  for (int y = 0; y < n; y += s)
    for (int i = y * row, end = i + n; i <= end; i += s)
      if (!cast[i + h * row]) fillFrom(v, cast, i + h * row, {i, i + down});
  for (int y = 0; y < n; y += s)
    for (int i = y * row, end = i + n; i < end; i += s)
      if (const int c = i + h * row + h; !cast[c]) fillFrom(v, cast, c, {i, i + s, i + down, i + down + s});
}

}  // namespace

// The decisions of both subdivision rules on one square's values. Positions
// chosen are collected as wanted (cast later, all of a round at once): within
// a round a decision reads only positions cast in earlier rounds, so the
// result does not depend on when the rays are actually cast.
class Decisions {
 public:
  // The square's size and arrays are copied in: a store to a byte array
  // (isWanted) may alias anything, and the compiler would read them again
  // from the square after each.
  Decisions(AdaptiveSquare& sq, std::vector<int>& wanted, std::vector<std::uint8_t>& isWanted, float threshold,
            bool useSurfaces)
      : n_(sq.side), row_(sq.side + 1), values_(sq.values.data()), cast_(sq.cast.data()), wanted_(wanted),
        isWanted_(isWanted.data()), threshold_(threshold), useSurfaces_(useSurfaces) {}

  void want(int x, int y) {
    const int i = index(x, y);
    if (cast_[i] || isWanted_[i]) return;
    isWanted_[i] = 1;
    wanted_.push_back(i);
  }

  int index(int x, int y) const { return y * row_ + x; }
  bool isCast(int i) const { return cast_[i] != 0; }
  bool differ(int a, int b) const { return samplesDiffer(values_[a], values_[b], threshold_, useSurfaces_); }
  // Partial subdivision's pair test (see partialLevel).
  bool varies(int a, int b) const { return (isCast(a) || isCast(b)) && differ(a, b); }

  // Conventional subdivision at step s: a cell whose four corners were cast
  // and differ (any of the six pairs) gets all five new samples. Below the
  // coarse level only the sub-cells of subdivided cells have four cast
  // corners (a centre is cast only by its own cell), so this is the usual
  // recursion, level by level.
  void fullLevel(int s) {
    const int n = n_, h = s / 2;
    for (int y = 0; y < n; y += s)
      for (int x = 0; x < n; x += s) {
        const int c[4] = {index(x, y), index(x + s, y), index(x, y + s), index(x + s, y + s)};
        if (!(isCast(c[0]) && isCast(c[1]) && isCast(c[2]) && isCast(c[3]))) continue;
        if (!spreadExceeds(c)) continue;
        want(x + h, y);
        want(x, y + h);
        want(x + s, y + h);
        want(x + h, y + s);
        want(x + h, y + h);
      }
  }

  // Partial subdivision at step s. Every s-lattice position has a value by
  // now: cast, or filled from the coarser level. The rule:
  //   * a pair of positions VARIES when at least one of the two was cast and
  //     the two values differ (an uncast position stands in with its filled
  //     value, i.e. what the image would show there);
  //   * an edge's midpoint is cast when the edge's two ends vary;
  //   * a cell's centre is cast when any of the six pairs of its corners
  //     varies ("any samples within the square vary");
  //   * a position that PEAKS along a row or column of the s-lattice (above
  //     both its neighbours on it or below both, by more than the threshold
  //     together; it, or both of them, cast) has both edges beside it on that
  //     line split and the cells on either side of those edges their centres;
  //   * then (interiorMidpoints) an edge midpoint inside the square whose
  //     filled value disagrees with a cast centre beside it.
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
  // image; with this rule 0 (measured while developing this module).
  // Why peaks: a ridge or a highlight narrower than the lattice's step
  // crests between samples that each differ from the next by less than the
  // threshold, and the edges' rule alone draws it flat (ml256 dvr-shaded's
  // 1-pixel frame 39.4 -> 42.4 dB at about the same rays; the measurements in
  // the README's interaction section). A step between two flat sides has no
  // peak (one side of it is level), so a boundary such as Fig. 8's is
  // sampled as before.
  // An edge of the square's border is decided by the positions along its
  // line of the border alone, so two squares sharing an edge cast and fill it
  // identically (no seams), and neighbouring cells inside a square agree on
  // their shared edges.
  void partialLevel(int s) {
    const int n = n_, h = s / 2;
    for (int y = 0; y <= n; y += s)
      for (int x = 0; x < n; x += s)
        if (varies(index(x, y), index(x + s, y))) want(x + h, y);
    for (int y = 0; y < n; y += s)
      for (int x = 0; x <= n; x += s)
        if (varies(index(x, y), index(x, y + s))) want(x, y + h);
    for (int y = 0; y <= n; y += s)
      for (int x = s; x < n; x += s)
        if (peaks(index(x - s, y), index(x, y), index(x + s, y))) aroundPeak(x, y, h, 1, 0);
    for (int y = s; y < n; y += s)
      for (int x = 0; x <= n; x += s)
        if (peaks(index(x, y - s), index(x, y), index(x, y + s))) aroundPeak(x, y, h, 0, 1);
    for (int y = 0; y < n; y += s)
      for (int x = 0; x < n; x += s) {
        const int c[4] = {index(x, y), index(x + s, y), index(x, y + s), index(x + s, y + s)};
        if (cellVaries(c)) want(x + h, y + h);
      }
  }

  // A cast centre tells something its cell's edges could not: a boundary
  // that enters the cell between two agreeing corners (a thin feature, or a
  // silhouette nearly tangent to the edge). Each edge midpoint of the cell
  // that is not on the square's border and whose filled value disagrees with
  // the centre is cast too, so the edge positions around it are compared at
  // the next level instead of being left to interpolation (which draws the
  // missed crossing as a streak along the edge). Border midpoints are left
  // to the edge's own rule, so that neighbouring squares still sample a
  // shared edge identically. Needs the level's centres cast and its
  // midpoints filled.
  void interiorMidpoints(int s) {
    const int n = n_, h = s / 2;
    for (int cy = h; cy < n; cy += s)
      for (int cx = h; cx < n; cx += s) {
        const int centre = index(cx, cy);
        if (!isCast(centre)) continue;
        const int mid[4][2] = {{cx, cy - h}, {cx, cy + h}, {cx - h, cy}, {cx + h, cy}};
        for (const auto& m : mid) {
          if (m[0] <= 0 || m[0] >= n || m[1] <= 0 || m[1] >= n) continue;
          const int i = index(m[0], m[1]);
          if (!isCast(i) && differ(i, centre)) want(m[0], m[1]);
        }
      }
  }

 private:
  // Whether any of the six pairs of a cell's corners varies. With three or
  // four corners cast every pair has a cast one, and the spread of the four
  // says it at once; with none, no pair can.
  bool cellVaries(const int (&c)[4]) const {
    const int casts = isCast(c[0]) + isCast(c[1]) + isCast(c[2]) + isCast(c[3]);
    if (casts >= 3) return spreadExceeds(c);
    for (int i = 0; casts > 0 && i < 4; ++i)
      for (int j = i + 1; j < 4; ++j)
        if (varies(c[i], c[j])) return true;
    return false;
  }
  // The new positions around a peak at (x, y) on the line along (ux, uy)
  // (1, 0: its row; 0, 1: its column): the midpoints of the edges beside it
  // on the line, and the centres of the cells on either side of those that
  // lie within the square.
  void aroundPeak(int x, int y, int h, int ux, int uy) {
    const auto inside = [&](int i, int j) { return i >= 0 && i <= n_ && j >= 0 && j <= n_; };
    for (int side : {-h, h}) {
      const int mx = x + side * ux, my = y + side * uy;
      want(mx, my);
      for (int across : {-h, h})
        if (inside(mx + across * uy, my + across * ux)) want(mx + across * uy, my + across * ux);
    }
  }
  // Whether position b, between a and c on a lattice line, lies above both
  // or below both in some channel by more than the threshold together
  // (|2b - a - c|, its bend off the line through them); b cast, or a and c
  // (a filled b then stands for what the image would show between them).
  bool peaks(int a, int b, int c) const {
    if (!isCast(b) && !(isCast(a) && isCast(c))) return false;
    const __m128 v = channels(values_[b].rgba);
    const __m128 up = _mm_sub_ps(v, channels(values_[a].rgba)), down = _mm_sub_ps(v, channels(values_[c].rgba));
    const __m128 oneSide = _mm_cmpgt_ps(_mm_mul_ps(up, down), _mm_setzero_ps());
    const __m128 bend = _mm_andnot_ps(_mm_set1_ps(-0.0f), _mm_add_ps(up, down));
    return _mm_movemask_ps(_mm_and_ps(oneSide, _mm_cmpgt_ps(bend, _mm_set1_ps(threshold_)))) != 0;
  }
  // Whether any two of the corners differ: a channel's largest difference is
  // its maximum less its minimum (the same subtraction as that pair's, and
  // no other pair's difference rounds to more), the codes all alike or not.
  bool spreadExceeds(const int (&c)[4]) const {
    const SquareSample &a = values_[c[0]], &b = values_[c[1]], &d = values_[c[2]], &e = values_[c[3]];
    if (useSurfaces_ && !(a.surfaces == b.surfaces && a.surfaces == d.surfaces && a.surfaces == e.surfaces)) return true;
    const __m128 p = channels(a.rgba), q = channels(b.rgba), r = channels(d.rgba), t = channels(e.rgba);
    return anyChannelOver(_mm_sub_ps(_mm_max_ps(_mm_max_ps(p, q), _mm_max_ps(r, t)),
                                     _mm_min_ps(_mm_min_ps(p, q), _mm_min_ps(r, t))),
                          threshold_);
  }

  const int n_, row_;
  const SquareSample* values_;
  const std::uint8_t* cast_;
  std::vector<int>& wanted_;
  std::uint8_t* isWanted_;
  float threshold_;
  bool useSurfaces_;
};

SquareRefinement::SquareRefinement(int side, int coarse, Subdivision mode, float threshold, bool useSurfaces)
    : mode_(mode), threshold_(threshold), useSurfaces_(useSurfaces), step_(coarse) {
  checkSteps(side, coarse);
  sq_.side = side;
  const std::size_t count = std::size_t(side + 1) * std::size_t(side + 1);
  sq_.values.assign(count, SquareSample{});
  sq_.cast.assign(count, 0);
  isWanted_.assign(count, 0);
  const int start = mode == Subdivision::Off ? 1 : coarse;
  Decisions d = decisions();
  for (int y = 0; y <= side; y += start)
    for (int x = 0; x <= side; x += start) d.want(x, y);
}

Decisions SquareRefinement::decisions() { return Decisions(sq_, wanted_, isWanted_, threshold_, useSurfaces_); }

void SquareRefinement::supply(std::span<const SquareSample> samples) {
  if (samples.size() != wanted_.size())
    throw std::invalid_argument("adaptive square: expected " + std::to_string(wanted_.size()) + " samples, got " +
                                std::to_string(samples.size()));
  for (std::size_t k = 0; k < wanted_.size(); ++k) {
    std::size_t i = std::size_t(wanted_[k]);
    sq_.values[i] = samples[k];
    sq_.cast[i] = 1;
    isWanted_[i] = 0;
  }
  sq_.raysCast += int(wanted_.size());
  wanted_.clear();
  advance();
}

// Level by level from the coarse step: decide the step-s/2 positions from the
// s-lattice (partial subdivision then adds the interior midpoints that
// disagree with the new centres), fill those not cast so that the next level
// can compare them. Rounds that want nothing are passed through.
void SquareRefinement::advance() {
  if (mode_ == Subdivision::Off) return;
  while (wanted_.empty() && step_ >= 2) {
    Decisions d = decisions();
    switch (next_) {
      case Round::Level:
        if (mode_ == Subdivision::Full) d.fullLevel(step_);
        else d.partialLevel(step_);
        next_ = mode_ == Subdivision::Partial ? Round::Midpoints : Round::Fill;
        break;
      case Round::Midpoints:
        fillLevel(sq_, step_);  // the midpoints' filled values, to compare against the centres
        d.interiorMidpoints(step_);
        next_ = Round::Fill;
        break;
      case Round::Fill:
        // partial subdivision filled the level in its midpoints round, from
        // the same s-lattice: the positions still uncast would get the same
        if (mode_ == Subdivision::Full) fillLevel(sq_, step_);
        step_ /= 2;
        next_ = Round::Level;
        break;
    }
  }
}

AdaptiveSquare sampleSquare(int side, int coarse, Subdivision mode, float threshold, bool useSurfaces,
                            const std::function<SquareSample(int x, int y)>& cast) {
  if (!cast) throw std::invalid_argument("adaptive square: no cast function");
  SquareRefinement r(side, coarse, mode, threshold, useSurfaces);
  std::vector<SquareSample> samples;
  while (!r.complete()) {
    samples.clear();
    for (int i : r.wanted()) samples.push_back(cast(i % (side + 1), i / (side + 1)));
    r.supply(samples);
  }
  return std::move(r).result();
}

void interpolateUncast(AdaptiveSquare& square, int coarse) {
  checkSteps(square.side, coarse);
  const std::size_t count = std::size_t(square.side + 1) * std::size_t(square.side + 1);
  if (square.values.size() != count || square.cast.size() != count)
    throw std::invalid_argument("adaptive square: values and cast must hold (side+1)^2 entries");
  for (int s = coarse; s >= 2; s /= 2) fillLevel(square, s);
}

}  // namespace vol2
