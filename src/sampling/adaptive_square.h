#pragma once
// Adaptive sampling inside one sample square (paper section 6.2, Fig. 8).
//
// A square of side+1 by side+1 positions (the edge positions are shared with
// the neighbouring squares, so a 64-pixel square has 65x65 positions) is first
// sampled on a coarse lattice and then refined by recursive subdivision down
// to the finest step. Positions that were never cast are filled by
// interpolation, so the result is always a full grid.
//
// Off      every position of the finest grid is cast (the reference).
// Full     conventional subdivision: a cell whose four corners are cast and
//          any two of them differ gets its four edge midpoints and its centre
//          cast, and each of its four sub-cells is treated the same way.
// Partial  the paper's partial subdivision: an edge midpoint is cast only
//          where the edge's two end samples differ, the centre only where
//          samples of the cell differ; and the edges beside a sample that
//          peaks along its lattice line (the exact rule for cells with
//          interpolated corners, and why peaks, in adaptive_square.cpp).
//
// Pure: no dependency on the renderer or the pipeline; the caller supplies a
// function that casts one ray.
#include <cstdint>
#include <limits>
#include <functional>
#include <span>
#include <vector>

#include <glm/vec4.hpp>
#include <xmmintrin.h>

namespace vol2 {

enum class Subdivision { Off, Full, Partial };

struct SquareSample {
  glm::vec4 rgba{0.0f};
  // The ordered sequence of isosurfaces the ray crossed, encoded; 0 = none.
  std::uint32_t surfaces = 0;
  // What the pipeline needs to composite slabs (see RaySegment): where the
  // ray's part begins, its first surface, its largest value. A filled
  // position takes the nearest start and depth and the largest value of the
  // positions it lies between.
  float start = std::numeric_limits<float>::infinity();
  float depth = std::numeric_limits<float>::infinity();
  float value = -1;
};

struct AdaptiveSquare {
  int side = 0;                      // finest steps per side; positions per side = side + 1
  std::vector<SquareSample> values;  // (side+1)^2, row-major, every position (cast or filled)
  std::vector<std::uint8_t> cast;    // 1 where a ray was cast
  int raysCast = 0;                  // distinct positions cast (each is cast at most once)

  int index(int x, int y) const { return y * (side + 1) + x; }
  const SquareSample& at(int x, int y) const { return values[std::size_t(index(x, y))]; }
  bool wasCast(int x, int y) const { return cast[std::size_t(index(x, y))] != 0; }
};

// A sample's four channels in one SSE register (the build's x86-64-v2
// baseline): the decisions and fills of an adaptive frame's squares take
// hundreds of thousands of samples apart and together, four channels each.
inline __m128 channels(const glm::vec4& v) { return _mm_loadu_ps(&v.x); }

// Whether any RGBA channel of a difference is larger than `threshold`
// either way (|d| > threshold in each lane, one branch).
inline bool anyChannelOver(__m128 d, float threshold) {
  const __m128 magnitude = _mm_andnot_ps(_mm_set1_ps(-0.0f), d);
  return _mm_movemask_ps(_mm_cmpgt_ps(magnitude, _mm_set1_ps(threshold))) != 0;
}

// Two samples differ when any RGBA channel differs by more than `threshold`,
// or (useSurfaces) their surface codes differ. Inline: the decisions of a
// square ask it several times for each position.
inline bool samplesDiffer(const SquareSample& a, const SquareSample& b, float threshold, bool useSurfaces) {
  if (useSurfaces && a.surfaces != b.surfaces) return true;
  return anyChannelOver(_mm_sub_ps(channels(a.rgba), channels(b.rgba)), threshold);
}

class Decisions;

// Adaptive sampling of one square as rounds: the positions to cast next,
// chosen from the samples of the rounds before. For callers that cast a
// round's rays elsewhere (with slabs, every slab casts the same positions and
// a compositor composites them before the next round is chosen). The
// coarse lattice is the first round; each level takes one round (full
// subdivision) or two (partial: edges and centres, then the interior
// midpoints that disagree with the centres).
class SquareRefinement {
 public:
  // Arguments as for sampleSquare.
  SquareRefinement(int side, int coarse, Subdivision mode, float threshold, bool useSurfaces);
  // Positions to cast now, as indices into the square's values (y * (side+1) + x).
  const std::vector<int>& wanted() const { return wanted_; }
  bool complete() const { return wanted_.empty(); }
  // The samples of wanted(), in its order; then the next round is chosen.
  void supply(std::span<const SquareSample> samples);
  const AdaptiveSquare& square() const { return sq_; }  // every position filled once complete
  AdaptiveSquare result() && { return std::move(sq_); }

 private:
  enum class Round { Level, Midpoints, Fill };
  Decisions decisions();
  void advance();

  AdaptiveSquare sq_;
  Subdivision mode_;
  float threshold_;
  bool useSurfaces_;
  int step_;
  Round next_ = Round::Level;
  std::vector<int> wanted_;
  std::vector<std::uint8_t> isWanted_;
};

// `side`: square size in finest-step units, a power of two (64 for a 64-pixel
// square sampled down to every pixel, 16 for the same square down to every
// 4th pixel). `coarse`: the initial step in finest-step units, a power of two,
// 1 <= coarse <= side. cast(x, y) returns the sample at finest-step position
// (x, y), 0 <= x, y <= side; it is called at most once per position.
// (SquareRefinement's rounds, each cast as it comes.)
// Throws std::invalid_argument on a bad side or coarse, or an empty `cast`.
AdaptiveSquare sampleSquare(int side, int coarse, Subdivision mode, float threshold, bool useSurfaces,
                            const std::function<SquareSample(int x, int y)>& cast);

// Fill `values` at every position whose `cast` flag is 0, coarse to fine:
// for step s = coarse, coarse/2, ..., 2, an uncast midpoint of an edge of the
// s-lattice gets the mean of the edge's two ends, an uncast centre of an
// s-cell the mean of the cell's four corners. Within a cell that has no cast
// position inside or on its edges (other than its corners) this is exactly
// the bilinear interpolant of its corners, and a bilinear function is
// reproduced exactly. The surface code of a filled position is the code its
// ends (corners) share; where they disagree, the code of the first cast one
// (in row-major order), else of the first. Positions on the coarse lattice are
// taken as given whether cast or not. Filled values along an edge depend only
// on that edge's positions, so two squares that share an edge fill it alike.
// `square.values` and `square.cast` must hold (side+1)^2 entries; coarse as
// for sampleSquare (throws std::invalid_argument otherwise).
void interpolateUncast(AdaptiveSquare& square, int coarse);

}  // namespace vol2
