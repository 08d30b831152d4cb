// Adaptive sampling inside a sample square (paper 6.2, Fig. 8): conventional
// (full) and partial subdivision against the fully cast square, on analytic
// images whose every position is known exactly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <iostream>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>

#include "sampling/adaptive_square.h"

namespace vol2 {
namespace {

// An image over continuous pixel coordinates.
using Image = std::function<SquareSample(double px, double py)>;

const glm::vec4 kWhite{1, 1, 1, 1}, kBlack{0, 0, 0, 1}, kRed{1, 0, 0, 1}, kBlue{0, 0, 1, 1}, kClear{0, 0, 0, 0};

SquareSample sample(glm::vec4 c, std::uint32_t code = 0) { return SquareSample{c, code}; }

Image disc(double cx, double cy, double r, glm::vec4 in = kWhite, glm::vec4 out = kBlack) {
  return [=](double x, double y) {
    return sample((x - cx) * (x - cx) + (y - cy) * (y - cy) <= r * r ? in : out);
  };
}

// Square at pixel origin (ox, oy); finest position (x, y) is pixel (ox + x*step, oy + y*step).
AdaptiveSquare sampleImage(const Image& img, int side, int coarse, Subdivision mode, float threshold = 0.1f,
                           bool useSurfaces = false, int ox = 0, int oy = 0, int step = 1) {
  return sampleSquare(side, coarse, mode, threshold, useSurfaces,
                      [&](int x, int y) { return img(ox + x * step, oy + y * step); });
}

float maxChannelDiff(const SquareSample& a, const SquareSample& b) {
  float d = 0;
  for (int c = 0; c < 4; ++c) d = std::max(d, std::fabs(a.rgba[c] - b.rgba[c]));
  return d;
}

// Positions whose value differs from the reference by more than tol in some channel.
int countFar(const AdaptiveSquare& a, const AdaptiveSquare& ref, float tol) {
  int n = 0;
  for (std::size_t i = 0; i < ref.values.size(); ++i) n += maxChannelDiff(a.values[i], ref.values[i]) > tol;
  return n;
}
float maxDiff(const AdaptiveSquare& a, const AdaptiveSquare& ref) {
  float d = 0;
  for (std::size_t i = 0; i < ref.values.size(); ++i) d = std::max(d, maxChannelDiff(a.values[i], ref.values[i]));
  return d;
}
int countCast(const AdaptiveSquare& a) {
  int n = 0;
  for (auto c : a.cast) n += c;
  return n;
}

// ---------------------------------------------------------------------------
// Small cases worked out by hand pin the two rules down exactly.

TEST(AdaptiveSquare, HandWorkedHorizontalBoundaryInOneCell) {
  // 3x3 positions, white above y = 0.5, black below: the corners differ along
  // the two vertical edges only.
  Image img = [](double, double y) { return sample(y < 0.5 ? kWhite : kBlack); };
  auto full = sampleImage(img, 2, 2, Subdivision::Full);
  auto part = sampleImage(img, 2, 2, Subdivision::Partial);
  EXPECT_EQ(full.raysCast, 9);  // 4 corners + 5
  // Partial: the midpoints of the two differing (vertical) edges and the centre.
  EXPECT_EQ(part.raysCast, 7);
  EXPECT_TRUE(part.wasCast(0, 1) && part.wasCast(2, 1) && part.wasCast(1, 1));
  EXPECT_FALSE(part.wasCast(1, 0) || part.wasCast(1, 2));
  auto off = sampleImage(img, 2, 2, Subdivision::Off);
  EXPECT_EQ(countFar(part, off, 0.0f), 0);
  EXPECT_EQ(countFar(full, off, 0.0f), 0);
}

TEST(AdaptiveSquare, HandWorkedVerticalLineTwoLevels) {
  // 5x5 positions, white left of x = 1.5.
  // Full: 9 at the first level; at the second the two left cells subdivide
  // (5 + 4, one midpoint shared): 18.
  // Partial: first level the top and bottom edge midpoints and the centre (7);
  // second level, in the left half, the midpoints of the three horizontal
  // half-edges (one of them between a cast centre and a filled edge midpoint)
  // and the two left cells' centres, which are white and so disagree with the
  // filled (black) interior midpoints (2,1) and (2,3) beside them: those two
  // are cast too (14). Only a sample can tell that the boundary does not bend
  // across the edge between (2,0) and (2,2).
  Image img = [](double x, double) { return sample(x < 1.5 ? kWhite : kBlack); };
  auto off = sampleImage(img, 4, 4, Subdivision::Off);
  auto full = sampleImage(img, 4, 4, Subdivision::Full);
  auto part = sampleImage(img, 4, 4, Subdivision::Partial);
  EXPECT_EQ(off.raysCast, 25);
  EXPECT_EQ(full.raysCast, 18);
  EXPECT_EQ(part.raysCast, 14);
  for (auto [x, y] : {std::pair{1, 0}, {1, 1}, {1, 2}, {1, 3}, {1, 4}, {2, 0}, {2, 1}, {2, 2}, {2, 3}, {2, 4}})
    EXPECT_TRUE(part.wasCast(x, y)) << x << "," << y;
  for (auto [x, y] : {std::pair{0, 2}, {4, 2}, {3, 1}, {3, 3}, {0, 1}})
    EXPECT_FALSE(part.wasCast(x, y)) << x << "," << y;
  EXPECT_EQ(countFar(part, off, 0.0f), 0);
  EXPECT_EQ(countFar(full, off, 0.0f), 0);
}

TEST(AdaptiveSquare, HandWorkedDiagonalOnlyDifference) {
  // A ramp along the diagonal: each edge's ends are within the threshold,
  // the two diagonals are not. Full casts its five; partial casts the centre
  // only (no edge varies, but samples within the square do).
  const float v[4] = {0.0f, 0.08f, 0.08f, 0.16f};  // (0,0) (2,0) (0,2) (2,2)
  auto cast = [&](int x, int y) {
    float c = (x + y) * 0.04f;
    if ((x == 0 || x == 2) && (y == 0 || y == 2)) c = v[(x / 2) + 2 * (y / 2)];
    return sample({c, c, c, 1.0f});
  };
  auto full = sampleSquare(2, 2, Subdivision::Full, 0.1f, false, cast);
  auto part = sampleSquare(2, 2, Subdivision::Partial, 0.1f, false, cast);
  EXPECT_EQ(full.raysCast, 9);
  EXPECT_EQ(part.raysCast, 5);
  EXPECT_TRUE(part.wasCast(1, 1));
}

TEST(AdaptiveSquare, FullRefinesOnlyCellsWithFourCastCorners) {
  // Two coarse cells side by side (x 0..4 and 4..8, y 0..4) of an 8-square
  // from a coarse step of 4. A disc covers the left cell's left corners and
  // the midpoint (4,2) of the shared edge, but none of the right cell's
  // corners. The left cell subdivides and casts (4,2) (inside); the right
  // cell's corners agree, so conventional subdivision leaves it alone even
  // though its sub-cells now have a cast corner that differs.
  Image img = disc(1.5, 2.0, 2.6);
  auto full = sampleImage(img, 8, 4, Subdivision::Full);
  ASSERT_TRUE(full.wasCast(4, 2));
  EXPECT_EQ(full.at(4, 2).rgba, kWhite);
  for (int y = 0; y <= 4; ++y)
    for (int x = 5; x <= 7; ++x) EXPECT_FALSE(full.wasCast(x, y)) << x << "," << y;
  // Partial: the edge's two (outside) ends agree, but the left cell's cast
  // centre (2,2) is inside and disagrees with the filled (4,2), which is
  // therefore cast, and the bulge across the edge is found.
  auto part = sampleImage(img, 8, 4, Subdivision::Partial);
  ASSERT_TRUE(part.wasCast(4, 2));
  EXPECT_EQ(part.at(4, 2).rgba, kWhite);
}

// ---------------------------------------------------------------------------
// Fig. 8: a curve boundary crossing one square, three levels of subdivision
// from the four corners (a 9x9 grid at the finest step).

TEST(AdaptiveSquare, Figure8CurveBoundary) {
  // A disc around a point just outside the top-left corner: its boundary
  // enters through the top edge and leaves through the left edge, bulging
  // across the square as the curve of Fig. 8 does.
  Image img = disc(-2.0, -1.0, 7.5);
  auto off = sampleImage(img, 8, 8, Subdivision::Off);
  auto full = sampleImage(img, 8, 8, Subdivision::Full);
  auto part = sampleImage(img, 8, 8, Subdivision::Partial);
  ::testing::Test::RecordProperty("off_rays", off.raysCast);
  ::testing::Test::RecordProperty("full_rays", full.raysCast);
  ::testing::Test::RecordProperty("partial_rays", part.raysCast);
  std::cout << "Fig. 8 case (9x9 positions): off " << off.raysCast << ", full " << full.raysCast << ", partial "
            << part.raysCast << "\n";
  // Measured: full 47, partial 27, a ratio of 0.57, as the paper's 51 vs 29
  // (0.57); the absolute counts depend on where the curve runs.
  EXPECT_GT(full.raysCast, 4 + 5);  // the curve triggers more than one level
  EXPECT_LT(part.raysCast, full.raysCast);
  EXPECT_LT(part.raysCast, full.raysCast * 2 / 3);
  // Both still give the image the fully cast square gives.
  EXPECT_EQ(countFar(full, off, 0.5f), 0);
  EXPECT_EQ(countFar(part, off, 0.5f), 0);
}

TEST(AdaptiveSquare, Figure8PartialCheaperForEveryCurvePlacement) {
  // Sweep the disc over centres and radii whose boundary crosses the 8-square.
  int cases = 0;
  for (double cx : {-3.0, -1.25, 0.5, 2.0})
    for (double cy : {-2.5, -0.75, 1.0})
      for (double r : {4.3, 6.1, 7.7, 9.2}) {
        Image img = disc(cx, cy, r);
        auto full = sampleImage(img, 8, 8, Subdivision::Full);
        auto part = sampleImage(img, 8, 8, Subdivision::Partial);
        auto off = sampleImage(img, 8, 8, Subdivision::Off);
        if (full.raysCast == 4) continue;  // the corners missed the curve
        ++cases;
        EXPECT_LT(part.raysCast, full.raysCast) << cx << " " << cy << " " << r;
        EXPECT_LE(countFar(part, off, 0.5f), 1) << cx << " " << cy << " " << r;
      }
  EXPECT_GE(cases, 30);
}

// ---------------------------------------------------------------------------
// What the first lattice decides (why the viewer's schedule samples a frame
// from four times its spacing, refinement.h adaptiveStart): a vertical
// stripe at least as wide as the lattice's step holds a lattice column
// wherever it lies, so its edges are found and the square ends as the fully
// cast one; a narrower stripe between two columns is never seen.

Image stripe(double x0, double width) {
  return [=](double x, double) { return sample(x >= x0 && x < x0 + width ? kWhite : kBlack); };
}

TEST(AdaptiveSquare, AStripeAsWideAsTheFirstLatticeIsNeverMissed) {
  for (Subdivision mode : {Subdivision::Full, Subdivision::Partial})
    for (int coarse : {4, 16})
      for (int x0 = 1; x0 + coarse <= 63; ++x0) {
        Image img = stripe(x0, coarse);
        EXPECT_EQ(countFar(sampleImage(img, 64, coarse, mode), sampleImage(img, 64, 64, Subdivision::Off), 0.5f), 0)
            << "coarse " << coarse << ", stripe at " << x0;
      }
  // four pixels wide, between the 16-lattice's columns 0 and 16: lost from
  // 16, found from 4
  Image narrow = stripe(6, 4);
  auto ref = sampleImage(narrow, 64, 64, Subdivision::Off);
  for (Subdivision mode : {Subdivision::Full, Subdivision::Partial}) {
    EXPECT_EQ(countFar(sampleImage(narrow, 64, 16, mode), ref, 0.5f), 4 * 65) << "the whole stripe missed";
    EXPECT_EQ(countFar(sampleImage(narrow, 64, 4, mode), ref, 0.5f), 0);
  }
}

// ---------------------------------------------------------------------------
// Analytic images at the paper's sizes: a 64-pixel square (65x65 positions)
// from one ray per 16x16 pixels down to every pixel, and the same square from
// 16x16 down to 4x4 pixels (side 16, coarse 4 in finest-step units).

struct NamedImage {
  std::string name;
  Image image;
  bool boundary;  // has an edge the subdivision must follow
};

std::vector<NamedImage> analyticImages() {
  Image twoDiscs = [](double x, double y) {
    auto inside = [&](double cx, double cy, double r) { return (x - cx) * (x - cx) + (y - cy) * (y - cy) <= r * r; };
    if (inside(42.0, 36.5, 17.0)) return sample(kBlue);  // drawn over the red one
    if (inside(24.5, 27.0, 18.0)) return sample(kRed);
    return sample(kClear);
  };
  Image diagonal = [](double x, double y) { return sample(x + 0.6 * y < 50.3 ? kWhite : kBlack); };
  // Varies by 0.08 at most, below the 0.1 threshold.
  Image gentle = [](double x, double y) {
    float v = float(0.3 + 0.04 * std::sin(x / 9.0) * std::cos(y / 13.0));
    return sample({v, v * 0.5f, 1.0f - v, 1.0f});
  };
  Image constant = [](double, double) { return sample({0.2f, 0.4f, 0.6f, 0.8f}, 0x3); };
  return {{"disc", disc(30.5, 27.25, 21.0), true},
          {"two_discs", twoDiscs, true},
          {"diagonal_edge", diagonal, true},
          {"gentle_gradient", gentle, false},
          {"constant", constant, false}};
}

void checkImages(int side, int coarse, int step) {
  const int positions = (side + 1) * (side + 1);
  const int coarseLattice = (side / coarse + 1) * (side / coarse + 1);
  for (const auto& [name, img, boundary] : analyticImages()) {
    SCOPED_TRACE(name);
    auto off = sampleImage(img, side, coarse, Subdivision::Off, 0.1f, false, 0, 0, step);
    auto full = sampleImage(img, side, coarse, Subdivision::Full, 0.1f, false, 0, 0, step);
    auto part = sampleImage(img, side, coarse, Subdivision::Partial, 0.1f, false, 0, 0, step);
    std::cout << "side " << side << " coarse " << coarse << " " << name << ": off " << off.raysCast << ", full "
              << full.raysCast << ", partial " << part.raysCast << "; positions off by > 0.5: full "
              << countFar(full, off, 0.5f) << ", partial " << countFar(part, off, 0.5f) << "\n";
    ::testing::Test::RecordProperty(name + "_" + std::to_string(side) + "_full", full.raysCast);
    ::testing::Test::RecordProperty(name + "_" + std::to_string(side) + "_partial", part.raysCast);
    EXPECT_EQ(off.raysCast, positions);
    EXPECT_EQ(countCast(off), positions);
    if (boundary) {
      EXPECT_GT(full.raysCast, coarseLattice);
      EXPECT_LT(part.raysCast, full.raysCast);
      EXPECT_LT(full.raysCast, off.raysCast);
      // The boundaries are large against the coarse step, so the coarse
      // lattice sees them and both methods follow them to the finest step.
      EXPECT_EQ(countFar(full, off, 0.5f), 0);
      EXPECT_EQ(countFar(part, off, 0.5f), 0);
    } else {
      // Nothing differs by more than the threshold: only the coarse lattice.
      EXPECT_EQ(full.raysCast, coarseLattice);
      EXPECT_EQ(part.raysCast, coarseLattice);
      EXPECT_LE(maxDiff(full, off), 0.1f);
      EXPECT_LE(maxDiff(part, off), 0.1f);
    }
  }
}

TEST(AdaptiveSquare, AnalyticImagesEveryPixelFrom16) { checkImages(64, 16, 1); }
TEST(AdaptiveSquare, AnalyticImagesEvery4thPixelFrom16) { checkImages(16, 4, 4); }

// ---------------------------------------------------------------------------
// Peaks (partial subdivision): a faint ridge that crests on a lattice line
// between neighbours it exceeds by less than the threshold each, but by more
// together, is refined down to every pixel; a step of the same height, level
// on one side, is not (a boundary keeps partial subdivision's economy).

Image ridge(bool vertical, double at, float height, double halfWidth = 1.0) {
  return [=](double x, double y) {
    const double d = std::fabs((vertical ? x : y) - at);
    const float v = 0.5f + (d <= halfWidth ? height : 0.0f);
    return sample({v, v, v, 1.0f});
  };
}

TEST(AdaptiveSquare, APeakBelowTheThresholdOnEachSideIsRefined) {
  // threshold 0.1: the crest's column (x = 8, the 4-lattice's middle) lies
  // 0.08 above each of its lattice neighbours (x = 4 and 12), less than the
  // threshold, and 0.16 above them together
  for (bool vertical : {true, false})
    for (float height : {0.08f, -0.08f}) {  // a ridge or a trough
      Image img = ridge(vertical, 8.0, height);
      auto off = sampleImage(img, 16, 4, Subdivision::Off);
      auto part = sampleImage(img, 16, 4, Subdivision::Partial, 0.1f);
      EXPECT_EQ(maxDiff(part, off), 0.0f) << vertical << " " << height;
      // found level by level: the midpoints beside the crest at 4, then at 2
      for (int t = 0; t <= 16; t += 4)
        for (int along : {6, 7, 9, 10})
          EXPECT_TRUE(vertical ? part.wasCast(along, t) : part.wasCast(t, along)) << along << " " << t;
      EXPECT_LT(part.raysCast, off.raysCast / 2);  // only around the crest
    }
  // a step of 0.08 (then level) at the same column: each edge's ends differ
  // by 0.08 at most and no sample peaks, so only the lattice is cast
  Image step = [](double x, double) {
    const float v = x >= 7 ? 0.58f : 0.5f;
    return sample({v, v, v, 1.0f});
  };
  EXPECT_EQ(sampleImage(step, 16, 4, Subdivision::Partial, 0.1f).raysCast, 25);
  // and a crest of 0.04 a side (0.08 together) is not a peak at 0.1
  EXPECT_EQ(sampleImage(ridge(true, 8.0, 0.04f), 16, 4, Subdivision::Partial, 0.1f).raysCast, 25);
}

TEST(AdaptiveSquare, ConstantImageCastsOnlyTheCoarseCorners) {
  Image img = [](double, double) { return sample({0.5f, 0.5f, 0.5f, 1.0f}, 0x7); };
  for (auto mode : {Subdivision::Full, Subdivision::Partial}) {
    auto one = sampleImage(img, 64, 64, mode, 0.0f, true);
    EXPECT_EQ(one.raysCast, 4);
    EXPECT_TRUE(one.wasCast(0, 0) && one.wasCast(64, 0) && one.wasCast(0, 64) && one.wasCast(64, 64));
    auto sixteen = sampleImage(img, 64, 16, mode, 0.0f, true);
    EXPECT_EQ(sixteen.raysCast, 25);
    for (const auto& v : sixteen.values) {
      EXPECT_EQ(v.rgba, glm::vec4(0.5f, 0.5f, 0.5f, 1.0f));
      EXPECT_EQ(v.surfaces, 0x7u);
    }
  }
}

TEST(AdaptiveSquare, CoarseStepOneCastsEverything) {
  Image img = disc(3.0, 3.0, 2.0);
  for (auto mode : {Subdivision::Full, Subdivision::Partial}) {
    auto sq = sampleImage(img, 8, 1, mode);
    EXPECT_EQ(sq.raysCast, 81);
  }
}

// ---------------------------------------------------------------------------
// Isosurface codes: same colour, different sequence of surfaces crossed.

Image nestedSurfaces() {
  return [](double x, double y) {
    double d2 = (x - 31.3) * (x - 31.3) + (y - 33.6) * (y - 33.6);
    if (d2 <= 13.0 * 13.0) return sample(kWhite, 0x21);  // crossed the outer, then the inner surface
    if (d2 <= 26.0 * 26.0) return sample(kWhite, 0x1);
    return sample(kBlack, 0);
  };
}

int wrongCodes(const AdaptiveSquare& a, const AdaptiveSquare& ref) {
  int n = 0;
  for (std::size_t i = 0; i < ref.values.size(); ++i) n += a.values[i].surfaces != ref.values[i].surfaces;
  return n;
}

// Neighbouring (4-connected) pairs whose codes differ in the reference, and
// how many of them have both / neither of their positions cast.
struct CodeChanges {
  int pairs = 0, bothCast = 0, neitherCast = 0;
};
CodeChanges codeChanges(const AdaptiveSquare& a, const AdaptiveSquare& ref) {
  CodeChanges c;
  const int n = ref.side;
  for (int y = 0; y <= n; ++y)
    for (int x = 0; x <= n; ++x)
      for (auto [dx, dy] : {std::pair{1, 0}, {0, 1}}) {
        int u = x + dx, v = y + dy;
        if (u > n || v > n || ref.at(x, y).surfaces == ref.at(u, v).surfaces) continue;
        ++c.pairs;
        c.bothCast += a.wasCast(x, y) && a.wasCast(u, v);
        c.neitherCast += !a.wasCast(x, y) && !a.wasCast(u, v);
      }
  return c;
}

TEST(AdaptiveSquare, SurfaceCodesRefineAlongContoursOfEqualColour) {
  Image img = nestedSurfaces();
  auto off = sampleImage(img, 64, 16, Subdivision::Off, 0.1f, true);
  for (auto mode : {Subdivision::Full, Subdivision::Partial}) {
    const char* name = mode == Subdivision::Full ? "full" : "partial";
    SCOPED_TRACE(name);
    auto with = sampleImage(img, 64, 16, mode, 0.1f, true);
    auto without = sampleImage(img, 64, 16, mode, 0.1f, false);
    auto cw = codeChanges(with, off), cwo = codeChanges(without, off);
    std::cout << name << ": with codes " << with.raysCast << " rays, " << wrongCodes(with, off)
              << " wrong codes; without " << without.raysCast << " rays, " << wrongCodes(without, off)
              << " wrong codes; code-change pairs " << cw.pairs << ", both cast " << cw.bothCast << "\n";
    ::testing::Test::RecordProperty(std::string(name) + "_rays_with_codes", with.raysCast);
    ::testing::Test::RecordProperty(std::string(name) + "_rays_without_codes", without.raysCast);
    // With the codes compared, every position carries the right code, colour too.
    EXPECT_EQ(wrongCodes(with, off), 0);
    EXPECT_EQ(countFar(with, off, 0.5f), 0);
    ASSERT_GT(cw.pairs, 100);
    EXPECT_EQ(cw.neitherCast, 0);
    if (mode == Subdivision::Full)
      EXPECT_EQ(cw.bothCast, cw.pairs);  // both sides of every code change cast
    // Partial casts between differing samples only: along a contour it casts
    // at least one side of every change, and the other side takes its code
    // from the nearest cast sample on its own side (wrong codes above: 0).
    // Without the codes the inner contour is invisible (equal colour): many
    // positions carry the wrong code and whole stretches of the contour have
    // no ray on either side.
    EXPECT_GT(wrongCodes(without, off), 100);
    EXPECT_GT(cwo.neitherCast, 20);
    EXPECT_LT(without.raysCast, with.raysCast);
    EXPECT_EQ(countFar(without, off, 0.5f), 0);  // the colour alone is still right
  }
}

TEST(AdaptiveSquare, FilledCodeComesFromACastNeighbour) {
  // Corners with codes 1, 1, 1, 2 and equal colours: a filled position takes
  // the code its ends share, else the first cast end's.
  AdaptiveSquare sq;
  sq.side = 2;
  sq.values.assign(9, sample(kWhite, 1));
  sq.cast.assign(9, 0);
  for (int i : {0, 2, 6, 8}) sq.cast[std::size_t(i)] = 1;
  sq.values[8].surfaces = 2;
  interpolateUncast(sq, 2);
  EXPECT_EQ(sq.at(1, 0).surfaces, 1u);
  EXPECT_EQ(sq.at(2, 1).surfaces, 1u);  // ends 1 and 2: the first cast end
  EXPECT_EQ(sq.at(1, 2).surfaces, 1u);
  EXPECT_EQ(sq.at(1, 1).surfaces, 1u);
  sq.cast[2] = 0;  // (2,0) now filled (taken as given): its code is not preferred
  sq.values[2].surfaces = 5;
  interpolateUncast(sq, 2);
  EXPECT_EQ(sq.at(2, 1).surfaces, 2u);
}

// ---------------------------------------------------------------------------
// Replicated edges: a square and its neighbour sample their shared edge alike.

void expectSameEdge(const AdaptiveSquare& a, const AdaptiveSquare& b, bool vertical) {
  const int n = a.side;
  for (int t = 0; t <= n; ++t) {
    const SquareSample& p = vertical ? a.at(n, t) : a.at(t, n);
    const SquareSample& q = vertical ? b.at(0, t) : b.at(t, 0);
    EXPECT_EQ(p.rgba, q.rgba) << "at " << t;
    EXPECT_EQ(p.surfaces, q.surfaces) << "at " << t;
    EXPECT_EQ(vertical ? a.wasCast(n, t) : a.wasCast(t, n), vertical ? b.wasCast(0, t) : b.wasCast(t, 0)) << t;
  }
}

TEST(AdaptiveSquare, ReplicatedEdgesHaveNoSeams) {
  Image crossing = disc(67.0, 30.5, 20.0);            // crosses the left/right shared edge x = 64
  Image crossingDown = disc(30.5, 66.25, 21.0);       // crosses the top/bottom shared edge y = 64
  Image diagonal = [](double x, double y) { return sample(x + 0.6 * y < 80.3 ? kWhite : kBlack); };
  Image codes = [](double x, double y) {               // equal colour, codes only
    return sample(kWhite, (x - 62) * (x - 62) + (y - 60) * (y - 60) < 400 ? 0x21u : 0x1u);
  };
  Image faintRidge = [](double x, double y) {          // a peak, not a difference, crossing both shared edges
    const float v = std::fabs(x - 0.9 * y - 8.0) <= 1.5 ? 0.58f : 0.5f;
    return sample({v, v, v, 1.0f});
  };
  Image ridgeOnTheEdge = ridge(true, 64.0, 0.08f);    // along the shared column itself
  for (auto mode : {Subdivision::Off, Subdivision::Partial})
    for (const Image& img : {crossing, crossingDown, diagonal, codes, faintRidge, ridgeOnTheEdge}) {
      auto left = sampleImage(img, 64, 16, mode, 0.1f, true, 0, 0);
      auto right = sampleImage(img, 64, 16, mode, 0.1f, true, 64, 0);
      auto below = sampleImage(img, 64, 16, mode, 0.1f, true, 0, 64);
      expectSameEdge(left, right, true);
      expectSameEdge(left, below, false);
    }
  // The partial rule casts an edge midpoint from the edge's own two ends,
  // which both squares see; the boundary here does reach the shared edges.
  auto left = sampleImage(crossing, 64, 16, Subdivision::Partial, 0.1f, true, 0, 0);
  int castOnEdge = 0;
  for (int t = 0; t <= 64; ++t) castOnEdge += left.wasCast(64, t);
  EXPECT_GT(castOnEdge, 5 + 4);
}

// ---------------------------------------------------------------------------
// Rows and columns alike: both rules are stated for edges, lines and cells
// without a preferred axis, so the transposed image is sampled as the
// transpose. Values in 1/256 steps keep every mean of the fills exact,
// whatever the order of its terms, so the squares agree bit for bit.

float inSteps(double v) { return float(std::round(std::clamp(v, 0.0, 1.0) * 256.0) / 256.0); }

Image transposed(const Image& img) {
  return [img](double x, double y) { return img(y, x); };
}

TEST(AdaptiveSquare, RowsAndColumnsAreDecidedAlike) {
  // a texture of crests and slopes in every direction, a faint line (through
  // the lattice positions (16, 0) and (32, 40)) and an off-centre disc with a
  // code, none of them symmetric about the diagonal
  Image texture = [](double x, double y) {
    const double v = 0.5 + 0.2 * std::sin(x / 3.1 + 0.7) * std::cos(y / 4.3) + 0.15 * std::sin((x + 2 * y) / 5.7);
    return sample({inSteps(v), inSteps(v * v), inSteps(1.0 - v), 1.0f});
  };
  Image faintLine = [](double x, double y) {
    const float v = std::fabs(x - 0.4 * y - 16.0) <= 1.0 ? inSteps(0.58) : 0.5f;
    return sample({v, v, v, 1.0f});
  };
  Image codedDisc = [](double x, double y) {
    const bool in = (x - 41) * (x - 41) + (y - 23.5) * (y - 23.5) <= 15 * 15;
    return sample(in ? glm::vec4(inSteps(0.3 + x / 256.0), 0.5f, 0.5f, 1.0f) : kBlack, in ? 0x2u : 0x1u);
  };
  const struct {
    Image image;
    bool edges;  // refined by its edges, not only by the peak rule (which full subdivision has not)
  } images[] = {{texture, true}, {faintLine, false}, {codedDisc, true}};
  for (auto mode : {Subdivision::Full, Subdivision::Partial})
    for (int coarse : {16, 4})
      for (const auto& [img, edges] : images) {
        const auto a = sampleImage(img, 64, coarse, mode, 0.1f, true);
        const auto t = sampleImage(transposed(img), 64, coarse, mode, 0.1f, true);
        if (edges || mode == Subdivision::Partial)  // something was refined
          EXPECT_GT(a.raysCast, (64 / coarse + 1) * (64 / coarse + 1));
        int unlike = 0;
        for (int y = 0; y <= 64; ++y)
          for (int x = 0; x <= 64; ++x)
            unlike += a.wasCast(x, y) != t.wasCast(y, x) || a.at(x, y).rgba != t.at(y, x).rgba ||
                      a.at(x, y).surfaces != t.at(y, x).surfaces;
        EXPECT_EQ(unlike, 0) << "mode " << int(mode) << ", coarse " << coarse;
      }
}

TEST(AdaptiveSquare, FullSubdivisionCanDisagreeOnASharedEdge) {
  // Conventional subdivision decides an edge midpoint from the cell beside
  // it: a disc that touches a corner of the left square's cell and bulges
  // across the shared edge between two outside corners makes the left square
  // cast (and find it inside) what the right square fills as outside. This is
  // the T-junction seam that the partial rule, deciding per edge, avoids.
  Image img = disc(50.0, 24.0, 15.0);
  auto left = sampleImage(img, 64, 16, Subdivision::Full, 0.1f, false, 0, 0);
  auto right = sampleImage(img, 64, 16, Subdivision::Full, 0.1f, false, 64, 0);
  int differ = 0;
  for (int t = 0; t <= 64; ++t) differ += maxChannelDiff(left.at(64, t), right.at(0, t)) > 0.5f;
  EXPECT_GT(differ, 0);
  auto pl = sampleImage(img, 64, 16, Subdivision::Partial, 0.1f, false, 0, 0);
  auto pr = sampleImage(img, 64, 16, Subdivision::Partial, 0.1f, false, 64, 0);
  expectSameEdge(pl, pr, true);
}

// ---------------------------------------------------------------------------
// Interpolation of the uncast positions.

// Dyadic coefficients: every mean taken on the way is exact in float.
SquareSample bilinear(int x, int y) {
  auto f = [&](double a, double b, double c, double d) { return float(a + b * x + c * y + d * x * y); };
  return sample({f(0.25, 1.0 / 64, -1.0 / 128, 1.0 / 1024), f(0.5, -1.0 / 32, 1.0 / 64, 0.0),
                 f(0.0, 0.0, 0.0, 1.0 / 256), f(1.0, 1.0 / 16, 1.0 / 16, -1.0 / 512)});
}

TEST(AdaptiveSquare, InterpolateUncastReproducesABilinearFunction) {
  std::mt19937 rng(7);
  for (int coarse : {16, 4, 2}) {
    AdaptiveSquare sq;
    sq.side = 16;
    sq.values.assign(17 * 17, sample({99, 99, 99, 99}, 9));
    sq.cast.assign(17 * 17, 0);
    for (int y = 0; y <= 16; y += coarse)
      for (int x = 0; x <= 16; x += coarse) {
        sq.values[std::size_t(sq.index(x, y))] = bilinear(x, y);
        sq.cast[std::size_t(sq.index(x, y))] = 1;
      }
    // Some extra cast positions (as refinement leaves them) on the same function.
    for (int k = 0; k < 20; ++k) {
      int x = int(rng() % 17), y = int(rng() % 17);
      sq.values[std::size_t(sq.index(x, y))] = bilinear(x, y);
      sq.cast[std::size_t(sq.index(x, y))] = 1;
    }
    interpolateUncast(sq, coarse);
    for (int y = 0; y <= 16; ++y)
      for (int x = 0; x <= 16; ++x) {
        EXPECT_EQ(sq.at(x, y).rgba, bilinear(x, y).rgba) << "coarse " << coarse << " at " << x << "," << y;
        EXPECT_EQ(sq.at(x, y).surfaces, 0u);
      }
  }
}

TEST(AdaptiveSquare, InterpolationMatchesTheCellsBilinearInterpolant) {
  // Corners of a cell that are not a bilinear function of anything nicer: the
  // filled interior is still the bilinear interpolant of the four corners.
  AdaptiveSquare sq;
  sq.side = 8;
  sq.values.assign(81, SquareSample{});
  sq.cast.assign(81, 0);
  const glm::vec4 c00{0.0f, 1.0f, 0.5f, 0.25f}, c10{1.0f, 0.0f, 0.75f, 0.5f}, c01{0.5f, 0.5f, 0.0f, 1.0f},
      c11{0.25f, 0.75f, 1.0f, 0.0f};
  sq.values[0].rgba = c00, sq.values[8].rgba = c10, sq.values[72].rgba = c01, sq.values[80].rgba = c11;
  for (int i : {0, 8, 72, 80}) sq.cast[std::size_t(i)] = 1;
  interpolateUncast(sq, 8);
  for (int y = 0; y <= 8; ++y)
    for (int x = 0; x <= 8; ++x) {
      float u = x / 8.0f, v = y / 8.0f;
      glm::vec4 want = (1 - v) * ((1 - u) * c00 + u * c10) + v * ((1 - u) * c01 + u * c11);
      for (int c = 0; c < 4; ++c) EXPECT_NEAR(sq.at(x, y).rgba[c], want[c], 1e-6f) << x << "," << y;
    }
}

TEST(AdaptiveSquare, SampledBilinearImageBelowThresholdIsExact) {
  // A bilinear image whose coarse corners all lie within the threshold: no
  // refinement, and the filled square equals the fully cast one.
  auto cast = [](int x, int y) { return bilinear(x, y); };
  auto off = sampleSquare(16, 16, Subdivision::Off, 10.0f, false, cast);
  for (auto mode : {Subdivision::Full, Subdivision::Partial}) {
    auto sq = sampleSquare(16, 16, mode, 10.0f, false, cast);
    EXPECT_EQ(sq.raysCast, 4);
    EXPECT_EQ(maxDiff(sq, off), 0.0f);
  }
}

TEST(AdaptiveSquare, InterpolateUncastRedoesWhatSampleSquareFilled) {
  // The resampler can fill a square assembled elsewhere: from the same cast
  // samples it gets the same values.
  for (auto mode : {Subdivision::Full, Subdivision::Partial}) {
    auto sq = sampleImage(nestedSurfaces(), 64, 16, mode, 0.1f, true);
    AdaptiveSquare copy = sq;
    for (std::size_t i = 0; i < copy.values.size(); ++i)
      if (!copy.cast[i]) copy.values[i] = sample({-1, -1, -1, -1}, 0xdead);
    interpolateUncast(copy, 16);
    for (std::size_t i = 0; i < sq.values.size(); ++i) {
      EXPECT_EQ(copy.values[i].rgba, sq.values[i].rgba) << i;
      EXPECT_EQ(copy.values[i].surfaces, sq.values[i].surfaces) << i;
    }
  }
}

// ---------------------------------------------------------------------------
// Bookkeeping.

TEST(AdaptiveSquare, EachPositionCastOnceAndCounted) {
  for (const auto& [name, img, boundary] : analyticImages())
    for (auto mode : {Subdivision::Off, Subdivision::Full, Subdivision::Partial}) {
      SCOPED_TRACE(name);
      std::set<std::pair<int, int>> seen;
      int calls = 0;
      bool repeated = false, outside = false;
      auto sq = sampleSquare(64, 16, mode, 0.1f, true, [&](int x, int y) {
        ++calls;
        repeated = repeated || !seen.insert({x, y}).second;
        outside = outside || x < 0 || y < 0 || x > 64 || y > 64;
        return img(x, y);
      });
      EXPECT_FALSE(repeated);
      EXPECT_FALSE(outside);
      EXPECT_EQ(sq.raysCast, calls);
      EXPECT_EQ(countCast(sq), calls);
      for (auto [x, y] : seen) {
        EXPECT_TRUE(sq.wasCast(x, y));
        EXPECT_EQ(sq.at(x, y).rgba, img(x, y).rgba);  // a cast value is never overwritten
      }
      for (int y = 0; y <= 64; y += 16)
        for (int x = 0; x <= 64; x += 16) EXPECT_TRUE(sq.wasCast(x, y));
    }
}

TEST(AdaptiveSquare, SamplesDifferByThresholdOrCode) {
  SquareSample a = sample({0.5f, 0.5f, 0.5f, 0.5f}, 1), b = a;
  b.rgba.a = 0.59f;
  EXPECT_FALSE(samplesDiffer(a, b, 0.1f, true));
  b.rgba.a = 0.61f;
  EXPECT_TRUE(samplesDiffer(a, b, 0.1f, false));
  b = a;
  b.surfaces = 0x21;
  EXPECT_TRUE(samplesDiffer(a, b, 0.1f, true));
  EXPECT_FALSE(samplesDiffer(a, b, 0.1f, false));
}

// Against the rule written out channel by channel: every channel counts, a
// difference either way, and one of exactly the threshold does not.
TEST(AdaptiveSquare, SamplesDifferInAnyChannelEitherWay) {
  const float threshold = 0.125f;  // a power of two: 0.5 +- it is exact
  const float steps[] = {-0.25f, -0.125f, -0.0625f, 0.0f, 0.0625f, 0.125f, 0.25f};
  for (int channel = 0; channel < 4; ++channel)
    for (float step : steps) {
      const SquareSample a = sample({0.5f, 0.5f, 0.5f, 0.5f}, 0);
      SquareSample b = a;
      b.rgba[channel] += step;
      const bool expected = std::fabs(a.rgba[channel] - b.rgba[channel]) > threshold;
      EXPECT_EQ(samplesDiffer(a, b, threshold, false), expected) << "channel " << channel << ", step " << step;
      EXPECT_EQ(samplesDiffer(b, a, threshold, false), expected) << "channel " << channel << ", step " << step;
    }
}

TEST(AdaptiveSquare, RejectsBadSteps) {
  auto cast = [](int, int) { return SquareSample{}; };
  EXPECT_THROW(sampleSquare(0, 1, Subdivision::Full, 0.1f, false, cast), std::invalid_argument);
  EXPECT_THROW(sampleSquare(48, 16, Subdivision::Full, 0.1f, false, cast), std::invalid_argument);
  EXPECT_THROW(sampleSquare(64, 12, Subdivision::Partial, 0.1f, false, cast), std::invalid_argument);
  EXPECT_THROW(sampleSquare(16, 32, Subdivision::Partial, 0.1f, false, cast), std::invalid_argument);
  EXPECT_THROW(sampleSquare(16, 4, Subdivision::Partial, 0.1f, false, {}), std::invalid_argument);
  AdaptiveSquare sq;
  sq.side = 4;
  EXPECT_THROW(interpolateUncast(sq, 4), std::invalid_argument);  // no storage
}

}  // namespace
}  // namespace vol2
