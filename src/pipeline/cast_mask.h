#pragma once
// Which samples of a rect of the sample grid a frame cast. An adaptive frame
// casts some of each square's samples and fills the rest in; the exact frame
// that ends a pause (FrameSpec::reuseCast) casts only the rest, the others
// being on the compositors already. A unit's mask travels from whoever
// sampled the square (its caster, or with slabs its refiner) to the master,
// which hands it out with the unit in the next frame; each compositor keeps
// its band's from the squares' finished parts.
#include <cstdint>
#include <vector>

#include "pipeline/work_units.h"

namespace vol2 {

struct CastMask {
  SampleRect rect;                  // empty: no mask
  std::vector<std::uint64_t> bits;  // one per sample of rect, row-major

  static CastMask over(const SampleRect& r) {
    return {r, std::vector<std::uint64_t>((std::size_t(r.empty() ? 0 : r.count()) + 63) / 64, 0)};
  }
  // as many bits as rect has samples (a message could say otherwise)
  bool whole() const { return bits.size() == over(rect).bits.size(); }
  // (x, y) in the grid, inside rect
  void set(int x, int y) {
    const std::size_t k = at(x, y);
    bits[k / 64] |= std::uint64_t(1) << (k % 64);
  }
  bool has(int x, int y) const {
    const std::size_t k = at(x, y);
    return (bits[k / 64] >> (k % 64)) & 1;
  }
  template <class A> void fields(A& a) { a(rect, bits); }

 private:
  std::size_t at(int x, int y) const {
    return std::size_t(y - rect.y0) * std::size_t(rect.x1 - rect.x0) + std::size_t(x - rect.x0);
  }
};

}  // namespace vol2
