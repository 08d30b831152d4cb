#include "vol2/volume.h"

#include <algorithm>
#include <cstring>
#include <limits>
#include <type_traits>

#include "vol2/error.h"

namespace vol2 {

const char* voxelTypeName(VoxelType t) {
  switch (t) {
    case VoxelType::UInt8: return "uint8";
    case VoxelType::Int16: return "int16";
    case VoxelType::UInt16: return "uint16";
    case VoxelType::Float32: return "float32";
  }
  return "?";
}

std::size_t voxelTypeSize(VoxelType t) {
  switch (t) {
    case VoxelType::UInt8: return 1;
    case VoxelType::Int16:
    case VoxelType::UInt16: return 2;
    case VoxelType::Float32: return 4;
  }
  return 0;
}

Volume Volume::allocate(glm::ivec3 dims, VoxelType type) {
  Volume v;
  v.dims = dims;
  v.type = type;
  v.data.resize(v.voxelCount() * voxelTypeSize(type));
  return v;
}

double Volume::stored(std::size_t i) const {
  switch (type) {
    case VoxelType::UInt8: return voxels<std::uint8_t>()[i];
    case VoxelType::Int16: return voxels<std::int16_t>()[i];
    case VoxelType::UInt16: return voxels<std::uint16_t>()[i];
    case VoxelType::Float32: return voxels<float>()[i];
  }
  return 0;
}

template <class T>
static std::array<double, 2> minMax(const T* p, std::size_t n) {
  if (n == 0) return {0, 0};
  if constexpr (std::is_integral_v<T>) {  // a loop the compiler puts in vector lanes (minmax_element's is not)
    T lo = p[0], hi = p[0];
    for (std::size_t i = 1; i < n; ++i) lo = std::min(lo, p[i]), hi = std::max(hi, p[i]);
    return {double(lo), double(hi)};
  } else {  // as minmax_element orders NaNs
    auto [lo, hi] = std::minmax_element(p, p + n);
    return {double(*lo), double(*hi)};
  }
}

std::array<double, 2> Volume::storedRange() const {
  if (whole) return whole->storedRange;
  std::size_t n = voxelCount();
  switch (type) {
    case VoxelType::UInt8: return minMax(voxels<std::uint8_t>(), n);
    case VoxelType::Int16: return minMax(voxels<std::int16_t>(), n);
    case VoxelType::UInt16: return minMax(voxels<std::uint16_t>(), n);
    case VoxelType::Float32: return minMax(voxels<float>(), n);
  }
  return {0, 0};
}

std::array<double, 2> Volume::range() const {
  auto [lo, hi] = storedRange();
  double a = valueOffset + valueScale * lo, b = valueOffset + valueScale * hi;
  return {std::min(a, b), std::max(a, b)};
}

glm::dmat4 Volume::indexToWorld() const {
  glm::dmat4 m(1.0);
  for (int c = 0; c < 3; ++c) m[c] = glm::dvec4(direction[c] * spacing[c], 0.0);
  m[3] = glm::dvec4(origin, 1.0);
  return m;
}

void Volume::setIndexToWorld(const glm::dmat3& m, const glm::dvec3& o) {
  // Gram-Schmidt from the last axis down: the spacing of axis c is the
  // distance between index planes measured perpendicular to the axes after it.
  glm::dvec3 q[3];
  for (int c = 2; c >= 0; --c) {
    glm::dvec3 v = m[c];
    for (int d = c + 1; d < 3; ++d) v -= glm::dot(v, q[d]) * q[d];
    double len = glm::length(v);
    if (!(len > 0) || !std::isfinite(len))
      throw InputError(source.empty() ? "volume" : source, "degenerate voxel axes (zero or infinite spacing)");
    q[c] = v / len;
    spacing[c] = len;
  }
  for (int c = 0; c < 3; ++c) direction[c] = m[c] / spacing[c];
  origin = o;
}

std::array<glm::dvec3, 2> Volume::worldBounds() const {
  glm::dmat4 m = indexToWorld();
  glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-lo);
  for (int corner = 0; corner < 8; ++corner) {
    glm::dvec3 p((corner & 1) ? dims.x - 1 : 0, (corner & 2) ? dims.y - 1 : 0,
                 (corner & 4) ? dims.z - 1 : 0);
    glm::dvec3 w = glm::dvec3(m * glm::dvec4(p, 1.0));
    lo = glm::min(lo, w);
    hi = glm::max(hi, w);
  }
  return {lo, hi};
}

glm::dvec3 Volume::worldCenter() const {
  glm::dvec3 c = (glm::dvec3(dims) - 1.0) * 0.5;
  return glm::dvec3(indexToWorld() * glm::dvec4(c, 1.0));
}

}  // namespace vol2
