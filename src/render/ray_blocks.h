#pragma once
// Rays cast so that a packet's rays (castMany) are each other's neighbours
// and read the same bricks: a grid's, a block of 4x4 positions at a time, the
// blocks row by row (the renderer's tiles, a caster's parts); scattered
// positions' in Z order (an adaptive round's).
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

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

// The Z-order (Morton) index of a position: the bits of x and y interleaved,
// so that positions close in the index lie close together.
inline std::uint32_t zOrder(std::uint32_t x, std::uint32_t y) {
  auto spread = [](std::uint32_t v) {  // bit b of the low 16 to bit 2b
    v &= 0xFFFF;
    v = (v | v << 8) & 0x00FF00FF, v = (v | v << 4) & 0x0F0F0F0F;
    v = (v | v << 2) & 0x33333333, v = (v | v << 1) & 0x55555555;
    return v;
  };
  return spread(x) | spread(y) << 1;
}

// Rays at scattered positions (x[i], y[i]), i < n (an adaptive round's, far
// apart and in no useful order), as rays through (x * spacing + 0.5,
// y * spacing + 0.5), cast in Z order so that the rays of each packet lie
// close together: castMany(px, py, n, segments) casts them, out[i] takes
// position i's segment.
template <class CastMany>
void castInZOrder(const int* x, const int* y, int n, double spacing, RaySegment* out, CastMany&& castMany) {
  const auto count = static_cast<std::size_t>(n);
  // kept per thread: a frame casts thousands of rounds
  thread_local std::vector<std::uint64_t> order;  // Z index, then position
  thread_local std::vector<double> px, py;
  thread_local std::vector<RaySegment> segments;
  order.resize(count), px.resize(count), py.resize(count), segments.resize(count);
  for (std::size_t i = 0; i < count; ++i)
    order[i] = std::uint64_t(zOrder(std::uint32_t(x[i]), std::uint32_t(y[i]))) << 32 | i;
  std::sort(order.begin(), order.end());
  for (std::size_t k = 0; k < count; ++k) {
    const auto i = std::uint32_t(order[k]);
    px[k] = x[i] * spacing + 0.5, py[k] = y[i] * spacing + 0.5;
  }
  castMany(px.data(), py.data(), n, segments.data());
  for (std::size_t k = 0; k < count; ++k) out[std::uint32_t(order[k])] = segments[k];
}

}  // namespace vol2
