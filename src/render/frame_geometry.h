#pragma once
// The geometry of one frame as the ray casters use it (paper §5): triangles
// with their flat-shaded colours and screen bounding boxes, and the cut plane
// with its colour map. Ray setup intersects a ray with it once, so that the
// marching loop only merges the hits, by distance, with its samples.
#include <cstdint>
#include <memory>
#include <vector>

#include <glm/glm.hpp>

#include "render/mesh_faces.h"
#include "render/ray_walk.h"
#include "vol2/camera.h"
#include "vol2/geometry.h"

namespace vol2 {

class PreparedFrame;

// One hit of a ray with geometry, composited after the samples in front of
// sample `k` and before sample k.
struct GeometryHit {
  float t;             // world distance from the eye
  int k;               // the first sample behind it
  glm::vec4 rgba;      // premultiplied
  std::uint32_t code;  // surface code, for adaptive sampling
};

struct RayHits {
  static constexpr int kMax = 16;  // nearest first; what lies behind more is dropped
  int count = 0;
  GeometryHit hit[kMax];
  const GeometryHit* begin() const { return hit; }
  const GeometryHit* end() const { return hit + count; }
};

class FrameGeometry {
 public:
  // Surface codes (4 bits, isosurfaces use 1..13): a ray that hits geometry
  // differs from its neighbour that does not, so adaptive sampling refines
  // along triangle edges and the cut plane's outline as along isosurfaces.
  static constexpr std::uint32_t kTriangleCode = 0xF, kPlaneCode = 0xE;

  explicit FrameGeometry(const PreparedFrame& frame);

  // Whether a ray through image point (x, y) may meet any of it (else
  // collect() would leave the ray as it is, with no hits).
  bool mayHit(double x, double y) const;

  // Ray setup: intersects `ray` (world, through image point (x, y)) with the
  // triangles that can hold that point (its tile's) and the cut plane;
  // narrows `w` to the kept side of a clipping plane and to the samples in
  // front of the first opaque hit (in every slab, whoever owns that hit), and
  // fills `hits` with the hits this slab composites (those whose point lies
  // in its part along the slab axis).
  void collect(const Ray& ray, double x, double y, RayWalk& w, RayHits& hits) const;

 private:
  // Triangles by the screen tiles (kTile pixels on a side) their bounding
  // boxes meet, over the image and kBorder pixels around it (an adaptive
  // square's far edge lies past the image): a ray tests only its tile's
  // (paper §5 tests the boxes against each ray caster's screen region; a
  // tile is a finer region). A triangle whose box spans more than kWideTiles
  // tiles (with a vertex behind the eye, all) is tested by every ray, and a
  // ray outside the tiles tests every triangle.
  struct Tiles {
    static constexpr int kTile = 4, kBorder = 64, kWideTiles = 256;
    int columns = 0, rows = 0;
    std::vector<std::uint32_t> first;       // per tile, where its triangles begin; one more at the end
    std::vector<std::uint32_t> triangles;   // tile by tile, each tile's in ascending order
    std::vector<std::uint32_t> everywhere;  // ascending
  };
  void lightFaces();
  void binFaces(int width, int height);
  std::ptrdiff_t tileOf(double x, double y) const;
  bool owns(const RayWalk& w, float t) const;  // this slab composites a hit at t
  void add(RayHits& hits, const GeometryHit& h) const;
  void clipToPlane(const Ray& ray, RayWalk& w) const;
  bool planeHit(const Ray& ray, const RayWalk& w, GeometryHit& out) const;
  glm::vec3 planeColour(glm::vec3 indexPoint, const glm::dvec3& worldPoint, float t) const;

  const PreparedFrame& f_;
  std::shared_ptr<const MeshFaces> meshes_;  // null: none
  std::vector<glm::vec4> faceRgba_;          // per face, flat-shaded for this view, premultiplied
  Tiles tiles_;
  // cut plane (world): unit normal, offset (n . x for x on the plane), axes
  CutPlane cut_;
  glm::dvec3 n_{0}, u_{0}, v_{0};
  std::vector<glm::vec3> planeLut_;  // code bin -> colour
  double pixelAngle_ = 0;            // world size of a pixel at unit distance
};

}  // namespace vol2
