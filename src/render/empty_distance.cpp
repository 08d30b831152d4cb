#include "render/empty_distance.h"

#include <algorithm>

namespace vol2 {

// Two raster passes over the 26-neighbourhood (forward: the neighbours
// already visited; backward: the others), each cell one more than its
// nearest neighbour: the exact chessboard distance (Rosenfeld and Pfaltz).
// On a grid with a border of far cells, so that no neighbour needs a bounds
// test; a row takes its nine neighbours in the plane before and three in the
// row before at once (independent of the row, so in vector lanes), then its
// own neighbour along x in one sweep.
std::vector<std::uint8_t> emptyDistance(const std::vector<std::uint8_t>& active, glm::ivec3 cells, int pad) {
  const int w = cells.x + 2, h = cells.y + 2, depth = cells.z + 2;
  auto at = [&](int x, int y, int z) { return (std::size_t(z) * h + y) * w + x; };
  std::vector<std::uint8_t> d(std::size_t(w) * h * depth, kFarEmptyDistance);
  for (int z = 0; z < cells.z; ++z)
    for (int y = 0; y < cells.y; ++y)
      for (int x = 0; x < cells.x; ++x)
        if (active[(std::size_t(z) * cells.y + y) * cells.x + x]) d[at(x + 1, y + 1, z + 1)] = 0;
  std::vector<std::uint8_t> nearest(static_cast<std::size_t>(w));
  auto pass = [&](int sign) {  // sign 1: forward, -1: backward
    for (int i = 0; i < cells.z; ++i)
      for (int j = 0; j < cells.y; ++j) {
        const int z = sign > 0 ? 1 + i : cells.z - i, y = sign > 0 ? 1 + j : cells.y - j;
        std::uint8_t* row = &d[at(0, y, z)];
        const std::uint8_t* before[4] = {&d[at(0, y - 1, z - sign)], &d[at(0, y, z - sign)],
                                         &d[at(0, y + 1, z - sign)], &d[at(0, y - sign, z)]};
        for (int x = 1; x <= cells.x; ++x) {
          std::uint8_t m = kFarEmptyDistance;
          for (const std::uint8_t* r : before) m = std::min({m, r[x - 1], r[x], r[x + 1]});
          nearest[std::size_t(x)] = m;
        }
        for (int x = 1; x <= cells.x; ++x)  // values stay <= kFarEmptyDistance, so + 1 fits a byte
          row[x] = std::min(row[x], std::uint8_t(nearest[std::size_t(x)] + 1));
        if (sign > 0)
          for (int x = 1; x <= cells.x; ++x) row[x] = std::min(row[x], std::uint8_t(row[x - 1] + 1));
        else
          for (int x = cells.x; x >= 1; --x) row[x] = std::min(row[x], std::uint8_t(row[x + 1] + 1));
      }
  };
  pass(1);
  pass(-1);
  std::vector<std::uint8_t> out(std::size_t(cells.x) * cells.y * cells.z + std::size_t(pad), 0);
  std::size_t i = 0;
  for (int z = 1; z <= cells.z; ++z)
    for (int y = 1; y <= cells.y; ++y)
      for (int x = 1; x <= cells.x; ++x) out[i++] = d[at(x, y, z)];
  return out;
}

}  // namespace vol2
