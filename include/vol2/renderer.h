#pragma once
// The ray casting renderer: built once per volume (normals, macrocells), then
// asked for frames.
#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "vol2/camera.h"
#include "vol2/image.h"
#include "vol2/render_options.h"
#include "vol2/volume.h"

namespace vol2 {

struct RenderStats {
  std::uint64_t rays = 0;
  std::uint64_t samples = 0;          // trilinear samples taken
  std::uint64_t samplesSkipped = 0;   // sample positions passed over by empty-space skipping
  std::uint64_t raysTerminatedEarly = 0;
  double seconds = 0;                 // wall time of the frame
  double prepareSeconds = 0;          // per-frame tables (LUT, shading, cell activity)

  RenderStats& operator+=(const RenderStats& o);
  std::string toJson() const;
};

// What one ray yields over the part of the volume it crossed: premultiplied
// colour and opacity, the depth of its first surface (world distance from the
// eye; infinity if none) and, for isosurfaces, the ordered sequence of surfaces
// crossed packed 4 bits each (1-based surface index), oldest in the low bits.
// A segment may be the part of a ray inside one slab: `start` is the world
// distance of its first sample (infinity if it has none), which orders a
// ray's segments front to back; `value` is the largest code seen (MIP).
struct RaySegment {
  glm::vec4 rgba{0};
  float depth = std::numeric_limits<float>::infinity();
  std::uint32_t surfaces = 0;
  float start = std::numeric_limits<float>::infinity();
  float value = -1;
};

// The part of a volume that one group of ray casters renders (object-space
// partitioning, paper §4): it owns the ray samples whose index coordinate
// along `axis` lies in [begin, end) — the last slab also owns `end` — and
// keeps those voxels plus the ghost layer that interpolation and normals read.
// Slabs are cut along z, the slowest axis in memory, so that a slab is one
// contiguous run of a file.
struct Slab {
  static constexpr int kGhost = 2;
  int axis = 2;
  int begin = 0;
  int end = -1;  // -1: the last voxel
  bool isLast(const glm::ivec3& dims) const { return end < 0 || end >= dims[axis] - 1; }
  // The index planes along `axis` that its renderer reads: its own and the
  // ghost layer, [first, last] (what an MPI rank reads of the file).
  std::array<int, 2> storedPlanes(const glm::ivec3& dims) const {
    const int n = dims[axis] - 1;
    return {std::max(0, begin - kGhost), std::min(n, (isLast(dims) ? n : end) + kGhost)};
  }
  // `count` slabs of nearly equal thickness, boundaries on macrocell planes where possible
  static std::vector<Slab> split(const glm::ivec3& dims, int count, int axis = 2);
};

// How the segments of one ray, from several slabs, combine into its sample.
enum class Compositing { Over, Maximum };

// A segment that starts nowhere (an interpolated one may not be): it adds
// nothing to its ray, and compositeSegments passes it over, as it does
// RaySegment{}.
inline bool isEmpty(const RaySegment& s) {
  return s.start == std::numeric_limits<float>::infinity() && s.rgba.a == 0 && s.value < 0;
}

// Combine one ray's segments, sorted front to back by `start`, into the value
// that a single-slab renderer would have given (up to rounding and early
// termination).
// Sorts `segments` in place. (Inline: compositors call it for every sample.)
inline RaySegment compositeSegments(std::span<RaySegment> segments, Compositing rule) {
  // a handful of slabs, mostly in order already: insertion sort
  for (std::size_t i = 1; i < segments.size(); ++i)
    for (std::size_t j = i; j > 0 && segments[j].start < segments[j - 1].start; --j)
      std::swap(segments[j], segments[j - 1]);
  RaySegment out;
  int crossings = 0;
  for (const RaySegment& s : segments) {
    if (isEmpty(s)) continue;
    out.start = std::min(out.start, s.start);
    if (rule == Compositing::Maximum) {
      if (s.value > out.value) out.rgba = s.rgba, out.depth = s.depth, out.value = s.value;
      continue;
    }
    out.rgba += (1.0f - out.rgba.a) * s.rgba;
    out.depth = std::min(out.depth, s.depth);
    // append this segment's surface sequence after the ones in front
    for (std::uint32_t code = s.surfaces; code != 0 && crossings < 8; code >>= 4, ++crossings)
      out.surfaces |= (code & 0xF) << (4 * crossings);
  }
  return out;
}

// Throws InputError for options no renderer can use (unknown mode, bad step).
void validate(const RenderOptions& options);

class RenderField;  // the renderer's own copy of the data (src/render)
class PreparedFrame;

// Per-frame state: camera, baked tables. Casting rays through it is thread-safe.
class Frame {
 public:
  Frame(std::shared_ptr<const PreparedFrame> p);
  ~Frame();
  // Cast the ray through image point (x, y) (pixels, as Camera::ray) across
  // the renderer's slab (the whole volume unless it was given one), with the
  // geometry it hits (it tests the triangles whose screen box holds the point).
  RaySegment cast(double x, double y, RenderStats& stats) const;
  // The rays through image points (x[i], y[i]), i < n, into out[i]: the
  // segments cast() gives one by one. Where the mode has packet kernels,
  // points that follow each other are cast together, one ray per vector
  // lane: neighbouring points (blocks of 4x4 pixels) are quickest.
  void castMany(const double* x, const double* y, int n, RaySegment* out, RenderStats& stats) const;
  const RenderOptions& options() const;
  const Camera& camera() const;
  Compositing compositing() const;  // of this frame's mode

 private:
  std::shared_ptr<const PreparedFrame> p_;
};

class Renderer {
 public:
  // The renderer keeps its own copy of what it needs of `volume` (which may
  // go away after this). With a slab, it keeps and casts only that part.
  explicit Renderer(const Volume& volume, const Slab& slab = {});
  ~Renderer();
  Renderer(Renderer&&) noexcept;
  Renderer& operator=(Renderer&&) noexcept;

  Frame prepare(const Camera& camera, const RenderOptions& options) const;
  // One full frame, one ray per pixel, on `options.threads` threads.
  Image render(const Camera& camera, const RenderOptions& options,
               RenderStats* stats = nullptr) const;

  // Bytes the renderer holds per voxel (values, normals, macrocells)
  double bytesPerVoxel() const;
  std::size_t bytes() const;

  static std::vector<std::string> modes();  // registered core functions
  static Compositing compositingOf(const std::string& mode);

 private:
  std::unique_ptr<RenderField> field_;
};

}  // namespace vol2
