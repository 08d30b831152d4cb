#pragma once
// A scalar volume on a regular grid, placed in the world by an affine map.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace vol2 {

enum class VoxelType { UInt8, Int16, UInt16, Float32 };

const char* voxelTypeName(VoxelType t);  // "uint8", "int16", "uint16", "float32"
std::size_t voxelTypeSize(VoxelType t);

// Voxels are stored x fastest, then y, then z. Index (i,j,k) names the voxel
// centre; the world position of a (possibly fractional) index p is
//     world = origin + direction * (p * spacing)
// `direction` holds, in its columns, the world direction of each index axis.
// For ordinary data the columns are orthonormal; a sheared grid (CT with gantry
// tilt) keeps its shear in `direction` (see Volume::setIndexToWorld).
struct Volume {
  glm::ivec3 dims{0, 0, 0};
  glm::dvec3 spacing{1, 1, 1};
  glm::dvec3 origin{0, 0, 0};
  glm::dmat3 direction{1.0};
  VoxelType type = VoxelType::UInt8;
  std::vector<std::byte> data;  // dims.x*dims.y*dims.z voxels of `type`
  // Stored values map to physical ones (HU, Gy, ...) by offset + scale * stored.
  double valueScale = 1.0;
  double valueOffset = 0.0;
  std::string source;  // where it came from, for messages

  // Set when this holds only part of a volume: the z-slices an MPI rank
  // renders (its slab and ghost layer), or none at all (rank 0 reads the
  // header only). dims, data and origin are then the part's own; this says
  // what the whole is, and the whole's stored range keeps quantization and
  // transfer functions the same on every rank.
  struct Whole {
    glm::ivec3 dims{0, 0, 0};
    int zBegin = 0;  // the whole's index of this part's first z-slice
    std::array<double, 2> storedRange{0, 0};
  };
  std::optional<Whole> whole;
  glm::ivec3 wholeDims() const { return whole ? whole->dims : dims; }
  // Its voxels are here (not a header read alone).
  bool hasVoxels() const { return data.size() == voxelCount() * voxelTypeSize(type); }

  static Volume allocate(glm::ivec3 dims, VoxelType type);

  std::size_t voxelCount() const {
    return std::size_t(dims.x) * std::size_t(dims.y) * std::size_t(dims.z);
  }
  std::size_t index(int i, int j, int k) const {
    return (std::size_t(k) * std::size_t(dims.y) + std::size_t(j)) * std::size_t(dims.x) +
           std::size_t(i);
  }
  template <class T> T* voxels() { return reinterpret_cast<T*>(data.data()); }
  template <class T> const T* voxels() const { return reinterpret_cast<const T*>(data.data()); }

  double stored(std::size_t i) const;  // stored value as a double
  double value(std::size_t i) const { return valueOffset + valueScale * stored(i); }
  std::array<double, 2> storedRange() const;  // of the whole volume
  std::array<double, 2> range() const;  // physical

  // index -> world as one 4x4 affine (column-major, glm convention)
  glm::dmat4 indexToWorld() const;
  glm::dmat4 worldToIndex() const { return glm::inverse(indexToWorld()); }
  // Set the placement from a general index->world matrix M (columns = world
  // step of one index along each axis). Spacing is taken so that each index
  // plane keeps its spacing from the axes after it (Gram-Schmidt from z down):
  // for an orthogonal M it is the column lengths and direction is a rotation;
  // for a sheared M the shear stays in `direction`.
  void setIndexToWorld(const glm::dmat3& m, const glm::dvec3& origin);
  // world-space axis-aligned bounds of the voxel-centre box
  std::array<glm::dvec3, 2> worldBounds() const;
  glm::dvec3 worldCenter() const;
};

}  // namespace vol2
