// The empty distance of macrocells against a brute-force search of the
// nearest active cell.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <random>

#include "render/empty_distance.h"

namespace vol2 {
namespace {

std::vector<std::uint8_t> bruteForce(const std::vector<std::uint8_t>& active, glm::ivec3 c) {
  std::vector<std::uint8_t> d(active.size());
  for (int z = 0; z < c.z; ++z)
    for (int y = 0; y < c.y; ++y)
      for (int x = 0; x < c.x; ++x) {
        int nearest = kFarEmptyDistance;
        for (int bz = 0; bz < c.z; ++bz)
          for (int by = 0; by < c.y; ++by)
            for (int bx = 0; bx < c.x; ++bx)
              if (active[(std::size_t(bz) * c.y + by) * c.x + bx])
                nearest = std::min(nearest, std::max({std::abs(bx - x), std::abs(by - y), std::abs(bz - z)}));
        d[(std::size_t(z) * c.y + y) * c.x + x] = std::uint8_t(nearest);
      }
  return d;
}

TEST(EmptyDistance, ChessboardDistanceToTheNearestActiveCell) {
  std::mt19937 random(3);
  for (glm::ivec3 cells : {glm::ivec3(9, 7, 5), glm::ivec3(1, 12, 3), glm::ivec3(16, 1, 1), glm::ivec3(6, 6, 6)})
    for (double density : {0.0, 0.01, 0.05, 0.3}) {
      std::bernoulli_distribution on(density);
      std::vector<std::uint8_t> active(std::size_t(cells.x) * cells.y * cells.z);
      for (auto& a : active) a = on(random);
      const std::vector<std::uint8_t> d = emptyDistance(active, cells, 4);
      ASSERT_EQ(d.size(), active.size() + 4);
      EXPECT_EQ(std::vector<std::uint8_t>(d.begin(), d.begin() + std::ptrdiff_t(active.size())), bruteForce(active, cells))
          << cells.x << "x" << cells.y << "x" << cells.z << " density " << density;
      EXPECT_EQ(std::count(d.end() - 4, d.end(), 0), 4) << "the padding is zeros";
    }
}

TEST(EmptyDistance, CappedFarFromAnyActiveCell) {  // and where none is active
  const glm::ivec3 cells(300, 1, 1);
  std::vector<std::uint8_t> active(300, 0);
  active[0] = 1;
  const std::vector<std::uint8_t> d = emptyDistance(active, cells, 0);
  EXPECT_EQ(d[0], 0);
  EXPECT_EQ(d[200], 200);
  EXPECT_EQ(d[299], kFarEmptyDistance);
  const std::vector<std::uint8_t> none = emptyDistance(std::vector<std::uint8_t>(24, 0), {2, 3, 4}, 0);
  EXPECT_EQ(std::count(none.begin(), none.end(), kFarEmptyDistance), 24);
}

}  // namespace
}  // namespace vol2
