#include "render/render_field.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <glm/gtc/type_ptr.hpp>

#include "core/parallel_for.h"
#include "render/normal_code.h"
#include "render/simd.h"
#include "vol2/error.h"

namespace vol2 {

// Offsets along one axis for the full volume's indices 0..n (n repeats n-1),
// of a box storing indices [first, last].
static std::vector<std::uint32_t> brickAxis(int n, int first, int last, std::size_t voxelStride,
                                            std::size_t brickStride) {
  std::vector<std::uint32_t> off(std::size_t(n) + 1);
  for (int i = 0; i <= n; ++i) {
    int local = std::clamp(i, first, last) - first;
    off[i] = std::uint32_t((local / BrickLayout::kBrick) * brickStride +
                           (local % BrickLayout::kBrick) * voxelStride);
  }
  return off;
}

BrickLayout::BrickLayout(glm::ivec3 d, glm::ivec3 f, glm::ivec3 l) : dims(d), first(f), last(l) {
  constexpr std::size_t b = kBrick;
  glm::ivec3 bricks = (l - f + 1 + kBrick - 1) / kBrick;
  std::size_t brickSlots = kRow * b * b;
  size = brickSlots * bricks.x * bricks.y * bricks.z;
  if (size > std::numeric_limits<std::uint32_t>::max())
    throw InputError("volume", "too large for one node (more than 4 G voxels); use slabs");
  brickStride = glm::ivec3(brickSlots, brickSlots * bricks.x, brickSlots * bricks.x * bricks.y);
  voxelStride = glm::ivec3(1, kRow, kRow * b);
  offX = brickAxis(d.x, f.x, l.x, std::size_t(voxelStride.x), std::size_t(brickStride.x));
  offY = brickAxis(d.y, f.y, l.y, std::size_t(voxelStride.y), std::size_t(brickStride.y));
  offZ = brickAxis(d.z, f.z, l.z, std::size_t(voxelStride.z), std::size_t(brickStride.z));
}

// The stored box of a slab: its voxels and the ghost layer around them.
static std::array<glm::ivec3, 2> storedBox(const glm::ivec3& dims, const Slab& s) {
  glm::ivec3 first(0), last = dims - 1;
  auto [a, b] = s.storedPlanes(dims);
  first[s.axis] = a, last[s.axis] = b;
  return {first, last};
}

static const Volume& checkedForRendering(const Volume& v, const Slab& s) {
  std::string name = v.source.empty() ? "volume" : v.source;
  if (v.dims.x < 2 || v.dims.y < 2 || v.dims.z < 2)
    throw InputError(name, "needs at least 2 voxels along each axis to be rendered");
  if (!v.hasVoxels())
    throw InputError(name, "its voxels are not held here (only its header was read)");
  int n = v.dims[s.axis];
  if (s.axis < 0 || s.axis > 2 || s.begin < 0 || s.begin >= n - 1 || (!s.isLast(v.dims) && s.end <= s.begin))
    throw InputError(name, "slab outside the volume");
  return v;
}

RenderField::RenderField(const Volume& v, const Slab& slab)
    : worldToIndex_(checkedForRendering(v, slab).worldToIndex()), spacing_(v.spacing), voxelCount_(v.voxelCount()),
      slab_(slab),
      layout_(v.dims, storedBox(v.dims, slab)[0], storedBox(v.dims, slab)[1]) {
  glm::dmat4 m = v.indexToWorld();
  indexToWorld_ = glm::dmat3(m);
  wholeHi_ = glm::dvec3(v.dims - 1);
  if (v.whole) wholeLo_.z = -v.whole->zBegin, wholeHi_.z = v.whole->dims.z - 1 - v.whole->zBegin;
  gradientToWorld_ = glm::transpose(glm::inverse(indexToWorld_));
  if (v.type == VoxelType::UInt8) {
    codeOffset_ = v.valueOffset;
    codeScale_ = v.valueScale;
    maxCode_ = 255;
    quantize(v, codes8_);
  } else {
    quantize(v, codes16_);
  }
  withCodes([&](auto& codes) { fillAprons(codes); });
  buildNormals();
  fillAprons(normals_);
  buildMacrocells();
}

// out at each stored voxel = code(the voxel's index in v), row by row.
template <class T, class Code>
static void storeCodes(const BrickLayout& L, const Volume& v, std::vector<T>& out, Code code) {
  const glm::ivec3 f = L.first, l = L.last;
  parallelFor(l.z - f.z + 1, 0, [&](int dz, unsigned) {
    const int z = f.z + dz;
    for (int y = f.y; y <= l.y; ++y) {
      const std::size_t from = v.index(0, y, z);
      L.forEachRun(std::size_t(L.offY[y]) + L.offZ[z], [&](int x, std::size_t a, int n) {
        for (int k = 0; k < n; ++k) out[a + std::size_t(k)] = code(from + std::size_t(x + k));
      });
    }
  });
}

template <class T>
void RenderField::quantize(const Volume& v, std::vector<T>& out) {
  out.assign(layout_.size + simd::kGatherPad, 0);  // room for the 4-byte reads of simd.h's gathers
  if (v.type == VoxelType::UInt8) {
    const std::uint8_t* voxels = v.voxels<std::uint8_t>();
    return storeCodes(layout_, v, out, [voxels](std::size_t i) { return T(voxels[i]); });
  }
  auto [lo, hi] = v.storedRange();
  if (!std::isfinite(lo) || !std::isfinite(hi)) lo = 0, hi = 1;
  bool exact = v.type != VoxelType::Float32 && hi - lo <= 65535;
  double step = exact ? 1.0 : std::max(hi - lo, 1e-30) / 65535.0;
  codeOffset_ = v.valueOffset + v.valueScale * lo;
  codeScale_ = v.valueScale * step;
  maxCode_ = std::max(1.0, std::round((hi - lo) / step));
  // a direct read of the stored type (not Volume::stored's switch per voxel)
  auto quantized = [&, lo = lo](const auto* voxels) {
    storeCodes(layout_, v, out, [voxels, lo, step](std::size_t i) {
      double s = double(voxels[i]);
      if (!std::isfinite(s)) s = lo;
      return T(std::clamp(std::lround((s - lo) / step), 0L, 65535L));
    });
  };
  switch (v.type) {
    case VoxelType::Int16: return quantized(v.voxels<std::int16_t>());
    case VoxelType::UInt16: return quantized(v.voxels<std::uint16_t>());
    case VoxelType::Float32: return quantized(v.voxels<float>());
    case VoxelType::UInt8: break;  // above
  }
}

template <class T>
void RenderField::fillAprons(std::vector<T>& slots) const {
  const BrickLayout& L = layout_;
  const int lastOfFirst = std::min(L.first.x + BrickLayout::kBrick - 1, L.last.x);  // the first brick's apron
  parallelFor(L.last.z - L.first.z + 1, 0, [&](int dz, unsigned) {
    int z = L.first.z + dz;
    for (int y = L.first.y; y <= L.last.y; ++y) {
      const std::size_t row = std::size_t(L.offY[y]) + L.offZ[z];
      // the apronAfter positions only: each brick's last voxel, and the row's
      for (int x = lastOfFirst; x <= L.last.x; x = x == L.last.x ? x + 1 : std::min(x + BrickLayout::kBrick, L.last.x))
        slots[L.offX[x] + row + 1] = slots[L.offX[std::min(x + 1, L.last.x)] + row];
    }
  });
}

void RenderField::buildNormals() {
  normals_.assign(layout_.size + simd::kGatherPad, normal_code::kZero);
  withCodes([&](const auto& codes) { buildNormals(codes); });
}

// Central differences, one-sided at the faces of what is stored, a row at a
// time: the row and its four neighbours in y and z copied out of the bricks
// as floats (the row's y neighbours carried from one row to the next), the
// differences taken along them in x order and encoded in vector lanes where
// the CPU has them (simd.h's NormalFn: the codes normal_code::encode gives).
// This pass is most of the time a volume takes to load.
template <class T>
void RenderField::buildNormals(const std::vector<T>& codes) {
  const BrickLayout& L = layout_;
  const glm::ivec3 f = L.first, l = L.last;
  const glm::mat3 toWorld(gradientToWorld_);
  const simd::Kernels* kernels = simd::kernels();
  const simd::NormalFn encodeRow = kernels ? kernels->normals : nullptr;
  const int n = l.x - f.x + 1, padded = simd::wholeGroups(n);  // as NormalFn takes them
  // 1 / the voxels a difference spans (2, or 1 at a face): a product, the
  // quotient's exact value (a power of two), but no division
  auto across = [](int a, int b) { return b - a == 2 ? 0.5f : 1.0f; };
  parallelFor(l.z - f.z + 1, 0, [&](int dz, unsigned) {
    const std::size_t slots = std::size_t(padded);
    std::vector<float> gx(slots, 0.0f), gy = gx, gz = gx;
    std::vector<int> code(slots);
    const int z = f.z + dz, z0 = std::max(z - 1, f.z), z1 = std::min(z + 1, l.z);
    // row y's codes as floats, in x order
    auto load = [&](int y, int at, std::vector<float>& out) {
      out.resize(std::size_t(n));
      L.forEachRun(std::size_t(L.offY[y]) + L.offZ[at], [&](int x, std::size_t a, int count) {
        for (int k = 0; k < count; ++k) out[std::size_t(x - f.x + k)] = float(codes[a + k]);
      });
    };
    std::vector<float> below, here, above, front, back;
    load(f.y, z, here);
    load(std::min(f.y + 1, l.y), z, above);
    below = here;
    for (int y = f.y; y <= l.y; ++y) {
      if (y > f.y) {  // on one row: the rows around it move up with it
        std::swap(below, here), std::swap(here, above);
        load(std::min(y + 1, l.y), z, above);
      }
      load(y, z0, front);
      load(y, z1, back);
      const float ay = across(std::max(y - 1, f.y), std::min(y + 1, l.y)), az = across(z0, z1);
      gx[0] = (here[std::size_t(std::min(1, n - 1))] - here[0]) * 1.0f;  // one-sided at the faces
      for (int i = 1; i + 1 < n; ++i) gx[std::size_t(i)] = (here[std::size_t(i + 1)] - here[std::size_t(i - 1)]) * 0.5f;
      if (n > 1) gx[std::size_t(n - 1)] = (here[std::size_t(n - 1)] - here[std::size_t(n - 2)]) * 1.0f;
      for (std::size_t i = 0; i < std::size_t(n); ++i) {
        gy[i] = (above[i] - below[i]) * ay;
        gz[i] = (back[i] - front[i]) * az;
      }
      if (encodeRow) {
        encodeRow(glm::value_ptr(toWorld), gx.data(), gy.data(), gz.data(), padded, code.data());
      } else {
        for (std::size_t i = 0; i < std::size_t(n); ++i) {
          const glm::vec3 g(gx[i], gy[i], gz[i]);
          // the surface normal points away from higher values
          code[i] = g == glm::vec3(0) ? normal_code::kZero : normal_code::encode(-(toWorld * g));
        }
      }
      L.forEachRun(std::size_t(L.offY[y]) + L.offZ[z], [&](int x, std::size_t a, int count) {
        for (int k = 0; k < count; ++k) normals_[a + k] = std::uint16_t(code[std::size_t(x - f.x + k)]);
      });
    }
  });
}

void RenderField::buildMacrocells() {
  constexpr int c = Macrocells::kCell;
  const glm::ivec3 d = layout_.dims;
  cells_.cells = glm::max((d - 1 + c - 1) / c, glm::ivec3(1));
  std::size_t n = std::size_t(cells_.cells.x) * cells_.cells.y * cells_.cells.z;
  cells_.lo.assign(n, 0);
  cells_.hi.assign(n + simd::kGatherPad, 0);  // padded for the packet kernels' 4-byte gathers
  withCodes([&](const auto& codes) { buildMacrocells(codes); });
}

template <class T>
void RenderField::buildMacrocells(const std::vector<T>& codes) {
  constexpr int c = Macrocells::kCell;
  const BrickLayout& L = layout_;
  parallelFor(cells_.cells.z, 0, [&](int cz, unsigned) {
    for (int cy = 0; cy < cells_.cells.y; ++cy)
      for (int cx = 0; cx < cells_.cells.x; ++cx) {
        T vlo = std::numeric_limits<T>::max(), vhi = 0;
        // over the stored voxels: a sample of this slab reads no others
        glm::ivec3 lo = glm::max(glm::ivec3(cx, cy, cz) * c, L.first);
        glm::ivec3 hi = glm::min(glm::ivec3(cx, cy, cz) * c + c, L.last);
        for (int z = lo.z; z <= hi.z; ++z)
          for (int y = lo.y; y <= hi.y; ++y) {
            const std::size_t row = std::size_t(L.offY[y]) + L.offZ[z];
            for (int x = lo.x; x <= hi.x; ++x) {
              const T v = codes[L.offX[x] + row];
              vlo = std::min(vlo, v), vhi = std::max(vhi, v);
            }
          }
        std::size_t i = cells_.index(cx, cy, cz);
        if (vlo > vhi) vlo = vhi = 0;  // nothing stored here: never visited
        cells_.lo[i] = std::uint16_t(vlo);
        cells_.hi[i] = std::uint16_t(vhi);
      }
  });
}

double RenderField::minSpacing() const {
  const auto& s = spacing_;
  return std::min({s.x, s.y, s.z});
}

std::size_t RenderField::bytes() const {
  return codes8_.size() + 2 * codes16_.size() + 2 * normals_.size() + 4 * cells_.lo.size() +
         4 * (layout_.offX.size() + layout_.offY.size() + layout_.offZ.size());
}

}  // namespace vol2
