#include "pipeline/volume_part.h"

#include <cstring>

#include "vol2/error.h"

namespace vol2 {

Slab slabInPart(const Volume& v, const Slab& slab) {
  if (!v.whole) return slab;
  const int first = v.whole->zBegin, last = first + v.dims.z - 1;
  auto [needFirst, needLast] = slab.storedPlanes(v.whole->dims);
  if (!v.hasVoxels() || needFirst < first || needLast > last)
    throw InputError(v.source, "this rank holds z-slices " + std::to_string(first) + ".." + std::to_string(last) +
                                   ", its slab needs " + std::to_string(needFirst) + ".." + std::to_string(needLast));
  Slab local = slab;
  local.begin -= first;
  if (local.end >= 0) local.end -= first;
  return local;
}

msg::VolumeUpdate updateFor(const Volume& whole, const Slab& slab) {
  auto [first, last] = slab.storedPlanes(whole.dims);
  msg::VolumeUpdate u;
  u.dims = {whole.dims.x, whole.dims.y, last - first + 1};
  u.wholeDims = whole.dims;
  u.zBegin = first;
  u.type = whole.type;
  u.spacing = whole.spacing, u.direction = whole.direction;
  u.origin = whole.origin + whole.direction[2] * (double(first) * whole.spacing.z);
  u.valueScale = whole.valueScale, u.valueOffset = whole.valueOffset;
  auto [lo, hi] = whole.storedRange();
  u.storedLo = lo, u.storedHi = hi;
  u.source = whole.source;
  const std::size_t slice = std::size_t(whole.dims.x) * whole.dims.y * voxelTypeSize(whole.type);
  u.voxels.resize(slice * std::size_t(u.dims.z));
  std::memcpy(u.voxels.data(), whole.data.data() + slice * std::size_t(first), u.voxels.size());
  return u;
}

Volume partOf(const msg::VolumeUpdate& u) {
  Volume v = Volume::allocate(u.dims, u.type);
  if (u.voxels.size() != v.data.size()) throw std::runtime_error("volume update: voxel count does not match");
  std::memcpy(v.data.data(), u.voxels.data(), v.data.size());
  v.spacing = u.spacing, v.origin = u.origin, v.direction = u.direction;
  v.valueScale = u.valueScale, v.valueOffset = u.valueOffset;
  v.source = u.source;
  v.whole = Volume::Whole{u.wholeDims, u.zBegin, {u.storedLo, u.storedHi}};
  return v;
}

}  // namespace vol2
