#pragma once
// How far a macrocell lies from the nearest cell that can contribute, so that
// a ray in empty space can pass over a whole block of cells at once.
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace vol2 {

constexpr std::uint8_t kFarEmptyDistance = 254;

// For each cell of a grid of `cells` (x fastest), given which are active:
// 0 for an active cell, else the chessboard distance in cells to the nearest
// active one (every cell within distance - 1 of it is inactive), at most
// kFarEmptyDistance (also where no cell is active). `pad` zeros follow the grid.
std::vector<std::uint8_t> emptyDistance(const std::vector<std::uint8_t>& active, glm::ivec3 cells, int pad);

}  // namespace vol2
