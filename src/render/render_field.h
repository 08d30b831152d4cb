#pragma once
// The renderer's own form of a volume, built once: values quantized to 8 or 16
// bit codes in a bricked layout, a quantized normal per voxel, and a macrocell
// grid of per-cell min/max codes for empty-space skipping.
#include <algorithm>
#include <cstdint>
#include <memory>
#include <variant>
#include <vector>

#include <glm/glm.hpp>

#include "render/mesh_faces.h"
#include "render/shading_table.h"
#include "render/transfer_tables.h"
#include "vol2/renderer.h"
#include "vol2/volume.h"

namespace vol2 {

// Bricks of kBrick^3 voxels, each stored contiguously, make a ray's eight
// voxel reads and its neighbours' land in few cache lines whatever the view.
// Each brick row along x has one more slot, an apron repeating the next
// voxel along x (the next brick's first, or the row's last voxel again past
// the end), so that a voxel's +x neighbour is always the next address: one
// two-voxel read gets both x corners of a trilinear sample (simd.h).
// The address of voxel (x,y,z) is offX[x] + offY[y] + offZ[z]. The tables
// are indexed by the full volume's voxel index, so that a slab that stores
// only the box [first, last] is addressed exactly like the whole volume
// (indices outside the box map to its nearest face); each table has one extra
// entry repeating the last voxel so that the +1 neighbour of the last voxel
// is itself (trilinear reads never leave the volume).
struct BrickLayout {
  static constexpr int kBrick = 8;
  static constexpr int kRow = kBrick + 1;  // slots of a brick row: its voxels and the apron
  glm::ivec3 dims{0};         // of the full volume
  glm::ivec3 first{0}, last{0};  // the stored box, inclusive
  std::vector<std::uint32_t> offX, offY, offZ;
  glm::ivec3 brickStride{0};  // address step from one brick to the next along each axis
  glm::ivec3 voxelStride{0};  // address step from one voxel to the next inside a brick
  std::size_t size = 0;  // addresses in use, including aprons and brick padding

  BrickLayout(glm::ivec3 dims, glm::ivec3 first, glm::ivec3 last);
  BrickLayout() = default;
  std::size_t address(int x, int y, int z) const { return std::size_t(offX[x]) + offY[y] + offZ[z]; }
  // The slot after voxel x of a row that is not x+1's own: the apron of
  // x's brick, or the padding after the row's last voxel (x == last.x).
  bool apronAfter(int x) const { return x == last.x || (x - first.x) % kBrick == kBrick - 1; }
  // The stored voxels of a row (row: offY[y] + offZ[z]) as runs of
  // consecutive addresses, a brick's part of the row each: run(x, address,
  // n) for voxels x .. x+n-1 at address .. address+n-1.
  template <class Run>
  void forEachRun(std::size_t row, Run&& run) const {
    for (int x = first.x; x <= last.x;) {
      const int n = std::min(kBrick - (x - first.x) % kBrick, last.x - x + 1);
      run(x, offX[std::size_t(x)] + row, n);
      x += n;
    }
  }
};

// The macrocell grid: cells of kCell^3 voxels; a cell's min/max covers every
// voxel a trilinear sample inside it can read (its voxels plus the next plane).
struct Macrocells {
  static constexpr int kCell = 8;
  glm::ivec3 cells{0};
  std::vector<std::uint16_t> lo, hi;
  std::size_t index(int cx, int cy, int cz) const {
    return (std::size_t(cz) * cells.y + cy) * cells.x + cx;
  }
  // the cell holding voxel-space point p (inside [0, dims-1])
  glm::ivec3 cellOf(glm::vec3 p) const { return glm::min(glm::ivec3(p / float(kCell)), cells - 1); }
  std::size_t indexOf(glm::vec3 p) const {
    const glm::ivec3 c = cellOf(p);
    return index(c.x, c.y, c.z);
  }
};

class RenderField {
 public:
  RenderField(const Volume& volume, const Slab& slab);

  // world -> index of the volume it was built from (which it does not keep)
  const glm::dmat4& worldToIndex() const { return worldToIndex_; }
  std::size_t voxelCount() const { return voxelCount_; }
  bool wide() const { return !codes16_.empty(); }  // 16-bit codes
  const std::uint8_t* codes8() const { return codes8_.data(); }
  const std::uint16_t* codes16() const { return codes16_.data(); }
  const std::uint16_t* normals() const { return normals_.data(); }
  // the shading table of the latest lights, the tables of the latest
  // transfer function and the faces of the latest meshes, shared by the
  // frames that render with them
  ShadingTables& shadingTables() const { return shadingTables_; }
  TransferTablesCache& transferTables() const { return transferTables_; }
  MeshFacesCache& meshFaces() const { return meshFaces_; }
  const BrickLayout& layout() const { return layout_; }
  const Macrocells& cells() const { return cells_; }
  const Slab& slab() const { return slab_; }
  // The whole volume's box of voxel centres in this field's index space: its
  // own [0, dims-1], or, for the part of a volume an MPI rank holds, the
  // whole's (where every rank's rays start their samples).
  const glm::dvec3& wholeLo() const { return wholeLo_; }
  const glm::dvec3& wholeHi() const { return wholeHi_; }

  // code <-> physical value
  double maxCode() const { return maxCode_; }
  double physical(double code) const { return codeOffset_ + codeScale_ * code; }
  double code(double physical) const { return (physical - codeOffset_) / codeScale_; }

  // index-space linear part of index -> world, and its inverse transpose (for gradients)
  const glm::dmat3& indexToWorld() const { return indexToWorld_; }
  const glm::dmat3& gradientToWorld() const { return gradientToWorld_; }
  double minSpacing() const;

  std::size_t bytes() const;

 private:
  // f(the codes), of whichever width this field holds
  template <class F> void withCodes(F&& f) { wide() ? f(codes16_) : f(codes8_); }
  template <class T> void quantize(const Volume& v, std::vector<T>& out);
  void buildNormals();
  template <class T> void buildNormals(const std::vector<T>& codes);
  template <class T> void fillAprons(std::vector<T>& slots) const;
  void buildMacrocells();
  template <class T> void buildMacrocells(const std::vector<T>& codes);

  glm::dmat4 worldToIndex_;
  glm::dvec3 spacing_;
  std::size_t voxelCount_;
  Slab slab_;
  glm::dvec3 wholeLo_{0}, wholeHi_{0};
  BrickLayout layout_;
  std::vector<std::uint8_t> codes8_;
  std::vector<std::uint16_t> codes16_;
  std::vector<std::uint16_t> normals_;
  Macrocells cells_;
  double codeOffset_ = 0, codeScale_ = 1, maxCode_ = 255;
  glm::dmat3 indexToWorld_{1.0}, gradientToWorld_{1.0};
  mutable ShadingTables shadingTables_;  // caches, safe across threads
  mutable TransferTablesCache transferTables_;
  mutable MeshFacesCache meshFaces_;
};

}  // namespace vol2
