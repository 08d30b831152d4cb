// The orders rays are cast in (render/ray_blocks.h): whatever the order, each
// position gets its own ray's segment; the rays given together lie close.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <vector>

#include "render/ray_blocks.h"

namespace vol2 {
namespace {

// A segment that says which ray made it: its image point in rgba.xy.
RaySegment rayAt(double px, double py) {
  RaySegment s;
  s.rgba = glm::vec4(float(px), float(py), 0, 1);
  return s;
}

// Each aligned block of 2^k x 2^k positions takes 4^k consecutive Z indices,
// so consecutive indices (a packet's rays) lie within the smallest block
// holding them; the indices of a 64x64 square are 0 .. 4095, each once; the
// bits of x and y interleave up to 16 bits each (grids of any image size).
TEST(RayBlocks, ZOrderKeepsEachAlignedBlockTogether) {
  std::set<std::uint32_t> seen;
  for (std::uint32_t y = 0; y < 64; ++y)
    for (std::uint32_t x = 0; x < 64; ++x) {
      const std::uint32_t z = zOrder(x, y);
      EXPECT_LT(z, 4096u);
      seen.insert(z);
      for (int k = 1; k <= 6; ++k) {  // the block of side 2^k holding (x, y)
        const std::uint32_t side = 1u << k, first = zOrder(x & ~(side - 1), y & ~(side - 1));
        EXPECT_GE(z, first);
        EXPECT_LT(z, first + side * side) << x << "," << y << " block " << side;
      }
    }
  EXPECT_EQ(seen.size(), 4096u);
  for (int b = 0; b < 16; ++b) {  // bit b of x goes to bit 2b, of y to bit 2b + 1
    EXPECT_EQ(zOrder(1u << b, 0), 1u << (2 * b)) << b;
    EXPECT_EQ(zOrder(0, 1u << b), 1u << (2 * b + 1)) << b;
  }
  EXPECT_EQ(zOrder(0xFFFF, 0xFFFF), 0xFFFFFFFFu);
}

// Scattered positions (an adaptive round's, repeats among them) are cast in
// one call, in Z order, and each gets back its own ray's segment.
TEST(RayBlocks, ScatteredPositionsGetTheirOwnRaysCastInZOrder) {
  std::mt19937 random(3);
  std::uniform_int_distribution<int> at(0, 255);
  for (int n : {0, 1, 17, 300}) {
    const auto count = static_cast<std::size_t>(n);
    std::vector<int> x(count), y(count);
    for (std::size_t i = 0; i < count; ++i) x[i] = at(random), y[i] = at(random) / 2;
    const double spacing = 4;
    std::vector<RaySegment> out(count);
    int calls = 0;
    castInZOrder(x.data(), y.data(), n, spacing, out.data(), [&](const double* px, const double* py, int m, RaySegment* s) {
      ++calls;
      ASSERT_EQ(m, n);
      for (int k = 0; k < m; ++k) {
        s[k] = rayAt(px[k], py[k]);
        if (k > 0) {
          auto z = [&](int j) { return zOrder(std::uint32_t(px[j] / spacing), std::uint32_t(py[j] / spacing)); };
          EXPECT_LE(z(k - 1), z(k)) << "ray " << k << " of " << m;
        }
      }
    });
    EXPECT_EQ(calls, 1);
    for (std::size_t i = 0; i < count; ++i) {
      EXPECT_EQ(out[i].rgba.x, float(x[i] * spacing + 0.5)) << i;
      EXPECT_EQ(out[i].rgba.y, float(y[i] * spacing + 0.5)) << i;
    }
  }
}

// A grid's positions go a 4x4 block at a time (at most 16 rays, all within
// the block), every position whose slot is not negative once, to its slot.
TEST(RayBlocks, GridPositionsGoInBlocksOfNeighboursToTheirSlots) {
  const int x0 = 3, y0 = 5, x1 = 14, y1 = 12, width = x1 - x0;  // blocks cut by the rect's edges
  auto slotOf = [&](int x, int y) -> std::ptrdiff_t { return (x + y) % 5 == 0 ? -1 : (y - y0) * width + (x - x0); };
  std::vector<RaySegment> got(std::size_t(width * (y1 - y0)), rayAt(-1, -1));
  int rays = 0;
  castInBlocks(
      x0, y0, x1, y1, 2.0, slotOf,
      [&](const double* px, const double* py, int n, RaySegment* s) {
        ASSERT_LE(n, 16);
        const auto [xl, xh] = std::minmax_element(px, px + n);
        const auto [yl, yh] = std::minmax_element(py, py + n);
        EXPECT_LT(*xh - *xl, 4 * 2.0);
        EXPECT_LT(*yh - *yl, 4 * 2.0);
        for (int k = 0; k < n; ++k) s[k] = rayAt(px[k], py[k]), ++rays;
      },
      [&](std::ptrdiff_t slot, const RaySegment& s) { got[std::size_t(slot)] = s; });
  int expected = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      const std::ptrdiff_t slot = slotOf(x, y);
      if (slot < 0) continue;
      ++expected;
      EXPECT_EQ(got[std::size_t(slot)].rgba.x, float(x * 2.0 + 0.5));
      EXPECT_EQ(got[std::size_t(slot)].rgba.y, float(y * 2.0 + 0.5));
    }
  EXPECT_EQ(rays, expected);
}

}  // namespace
}  // namespace vol2
