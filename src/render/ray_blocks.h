#pragma once
// Rays cast a block of 4x4 positions at a time, the blocks row by row: a
// packet's rays (castMany) are then each other's neighbours and read the
// same bricks. The renderer's tiles and a caster's parts are cast so.
#include <algorithm>
#include <cstddef>

#include "vol2/renderer.h"

namespace vol2 {

// The positions (x, y) of [x0, x1) x [y0, y1) whose slotOf(x, y) is not
// negative, as rays through (x * spacing + 0.5, y * spacing + 0.5):
// castMany(px, py, n, out) casts a block's n rays, give(slot, segment) takes
// each ray's segment.
template <class SlotOf, class CastMany, class Give>
void castInBlocks(int x0, int y0, int x1, int y1, double spacing, SlotOf&& slotOf, CastMany&& castMany,
                  Give&& give) {
  constexpr int kBlock = 4, kRays = kBlock * kBlock;
  for (int by = y0; by < y1; by += kBlock)
    for (int bx = x0; bx < x1; bx += kBlock) {
      double px[kRays], py[kRays];
      std::ptrdiff_t to[kRays];
      int n = 0;
      for (int y = by; y < std::min(by + kBlock, y1); ++y)
        for (int x = bx; x < std::min(bx + kBlock, x1); ++x)
          if (const std::ptrdiff_t slot = slotOf(x, y); slot >= 0)
            px[n] = x * spacing + 0.5, py[n] = y * spacing + 0.5, to[n++] = slot;
      RaySegment segment[kRays];
      castMany(px, py, n, segment);
      for (int i = 0; i < n; ++i) give(to[i], segment[i]);
    }
}

}  // namespace vol2
