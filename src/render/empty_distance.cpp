#include "render/empty_distance.h"

#include <algorithm>

namespace vol2 {

// Two raster passes over the 26-neighbourhood (forward: the neighbours
// already visited; backward: the others), each cell one more than its
// nearest neighbour: the exact chessboard distance (Rosenfeld and Pfaltz).
std::vector<std::uint8_t> emptyDistance(const std::vector<std::uint8_t>& active, glm::ivec3 cells, int pad) {
  constexpr int kFar = 255;
  const std::size_t n = std::size_t(cells.x) * cells.y * cells.z;
  std::vector<std::uint8_t> d(n + std::size_t(pad), 0);
  for (std::size_t i = 0; i < n; ++i) d[i] = active[i] ? 0 : kFar;
  auto at = [&](int x, int y, int z) { return (std::size_t(z) * cells.y + y) * cells.x + x; };
  auto pass = [&](int sign) {
    const int x0 = sign > 0 ? 0 : cells.x - 1, y0 = sign > 0 ? 0 : cells.y - 1, z0 = sign > 0 ? 0 : cells.z - 1;
    for (int z = z0; z >= 0 && z < cells.z; z += sign)
      for (int y = y0; y >= 0 && y < cells.y; y += sign)
        for (int x = x0; x >= 0 && x < cells.x; x += sign) {
          std::uint8_t& here = d[at(x, y, z)];
          if (here == 0) continue;
          int nearest = here;
          // the neighbours that come before (x, y, z) in this pass's order
          for (int dz = -1; dz <= 0; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
              for (int dx = -1; dx <= 1; ++dx) {
                if (dz == 0 && (dy > 0 || (dy == 0 && dx >= 0))) continue;
                const int nx = x + sign * dx, ny = y + sign * dy, nz = z + sign * dz;
                if (nx < 0 || ny < 0 || nz < 0 || nx >= cells.x || ny >= cells.y || nz >= cells.z) continue;
                nearest = std::min(nearest, d[at(nx, ny, nz)] + 1);
              }
          here = std::uint8_t(std::min(nearest, kFar));
        }
  };
  pass(1);
  pass(-1);
  return d;
}

}  // namespace vol2
