#pragma once
// Everything a ray needs for one frame, computed once at frame start: the
// camera in index space, the transfer function baked into a lookup table with
// its opacity corrected for the step, the shading table, the macrocells that
// can contribute, and the core function's entry point.
#include <algorithm>
#include <cstdint>
#include <memory>
#include <vector>

#include <glm/glm.hpp>

#include "render/frame_geometry.h"
#include "render/ray_walk.h"
#include "render/render_field.h"
#include "render/shading_table.h"
#include "render/simd.h"
#include "render/transfer_tables.h"
#include "render/trilinear.h"
#include "vol2/camera.h"
#include "vol2/render_options.h"
#include "vol2/renderer.h"

namespace vol2 {

class PreparedFrame;
struct CoreEntry;

using CastFunction = RaySegment (*)(const PreparedFrame&, const RayWalk&, RenderStats&);
using PacketCastFunction = void (*)(const PreparedFrame&, const double* x, const double* y, int n, RaySegment* out,
                                    RenderStats&);
using PacketWalksFunction = void (*)(const PreparedFrame&, const RayWalk* walks, int n, RaySegment* out,
                                     RenderStats&);

struct IsoLevel {
  float code;        // threshold in code units
  glm::vec3 color;
  float opacity;
};

class PreparedFrame {
 public:
  static constexpr int kLutSize = 4096;

  PreparedFrame(const RenderField& field, const Camera& camera, const RenderOptions& options);

  ~PreparedFrame();
  // The ray through image point (x, y) (as pixelRays.ray) in index space,
  // clipped to the volume and the slab.
  RayWalk walk(double x, double y) const;
  // walk(x[i], y[i]) for i < n, into out[i]: the same walks, quicker together
  void walks(const double* x, const double* y, int n, RayWalk* out) const;
  // The ray through image point (x, y), with the geometry it hits.
  RaySegment cast(double x, double y, RenderStats& stats) const { return cast(x, y, walk(x, y), stats); }
  // ... along its walk w (walk(x, y))
  RaySegment cast(double x, double y, RayWalk w, RenderStats& stats) const {
    ++stats.rays;
    if (!geometry) return castFn(*this, w, stats);
    RayHits hits;
    geometry->collect(pixelRays.ray(x, y), x, y, w, hits);
    if (hits.count > 0) w.hits = &hits;
    return castFn(*this, w, stats);
  }

  // The rays through image points (x[i], y[i]), i < n, into out[i]: as cast()
  // one by one, or as a batch through the packet kernel (rays whose pixels
  // lie close together are quickest). A packet costs the same however few of
  // its lanes are rays: fewer rays than half the lanes are cast one by one
  // (the vector kernel then takes a ray's samples a group at a time).
  void castMany(const double* x, const double* y, int n, RaySegment* out, RenderStats& stats) const {
    if (packetCast && n >= (packetLanes + 1) / 2) {
      if (!geometry) return packetCast(*this, x, y, n, out, stats);
      return castManyBeside(x, y, n, out, stats);
    }
    // one by one, their walks made a packet's worth at a time (the walks in
    // lanes cost a packet's however few rays they are given)
    RayWalk w[simd::kPacketLanes];
    for (int i = 0; i < n; i += simd::kPacketLanes) {
      const int m = std::min(simd::kPacketLanes, n - i);
      walks(x + i, y + i, m, w);
      for (int j = 0; j < m; ++j) out[i + j] = cast(x[i + j], y[i + j], w[j], stats);
    }
  }

  int lutBin(float code) const { return int(code * lutScale + 0.5f); }
  // Can a sample inside macrocell `cell` contribute, for this frame's mode?
  bool cellActive(std::size_t cell) const { return tables_->cellActive[cell] != 0; }
  // whether rays pass over inactive cells (TransferTables::skipCells); the
  // box of the active cells clips them wherever skipping is on
  bool skipsCells() const { return options.emptySpaceSkipping && tables_->skipCells; }
  // The samples of w inside the box around this frame's active cells, one
  // voxel wider: those outside it lie in cells that are passed over, so the
  // ray need not walk there (first > last: none).
  void clipToActive(const RayWalk& w, int& first, int& last) const;
  // ... from w's own [first, last], counting the samples it clips away as passed over
  void clipToActive(const RayWalk& w, int& first, int& last, RenderStats& stats) const {
    first = w.first, last = w.last;
    clipToActive(w, first, last);
    stats.samplesSkipped += std::uint64_t(std::max(0, w.last - w.first + 1 - std::max(0, last - first + 1)));
  }

  // Diffuse and specular light at a sample: from the per-voxel normals and
  // the shading table, or (speed-up off) from the gradient computed there.
  glm::vec2 shadeFromTable(const std::uint32_t (&corner)[8], glm::vec3 f) const;
  glm::vec2 shade(const Corners& c, glm::vec3 p, RenderStats& stats) const {
    return options.precomputedNormals ? shadeFromTable(c.at, c.f) : shadeFromGradient(p, stats);
  }
  // (speed-up off) the six extra samples of the gradient are counted in stats
  glm::vec2 shadeFromGradient(glm::vec3 p, RenderStats& stats) const;

  const RenderField& field;
  Camera camera;
  PixelRays pixelRays;
  RenderOptions options;
  glm::dmat4 worldToIndex;
  float step;           // world units
  float lutScale;       // code -> LUT bin
  const glm::vec4* lut;       // premultiplied colour, opacity per step (TransferTables)
  const glm::vec3* colorLut;  // colour alone (MIP)
  Lighting lighting;
  std::shared_ptr<const ShadingTable> shading;  // shaded modes with precomputed normals; else null
  std::vector<IsoLevel> isos;
  float transmittanceFloor;  // early termination once a ray lets this little through (below 0: never)
  CastFunction castFn;
  Compositing compositing;
  std::unique_ptr<const FrameGeometry> geometry;  // triangles or a cut plane; null: none
  simd::RunFn simdRun = nullptr;  // the mode's vector kernel for runs of samples, if any and enabled
  simd::FrameData simdFrame{};
  // the mode's packet kernel, where it has one (with geometry too: a piece between hits at a time)
  simd::PacketFn packetRun = nullptr;
  PacketCastFunction packetCast = nullptr;
  PacketWalksFunction packetCastWalks = nullptr;  // the same from walks made already, their hits with them
  int packetLanes = 1;

 private:
  // castMany with geometry: every ray through the packet kernel with the hits
  // ray setup finds (its walk narrowed by a clipping plane or an opaque hit)
  void castManyBeside(const double* x, const double* y, int n, RaySegment* out, RenderStats& stats) const;
  void prepareWalks();
  void prepareTransferTables(const CoreEntry& core);  // the renderer's last, if made from the same inputs
  void bakeLut(TransferTables& t, double exponent) const;
  void markActiveCells(TransferTables& t, const CoreEntry& core) const;
  void prepareLighting(bool shaded);  // the lights, and for shaded modes the shading table
  void chooseSimd(const CoreEntry& core);
  // index space; inverse = 1 / direction
  RayWalk walk(const glm::dvec3& origin, const glm::dvec3& direction, const glm::dvec3& inverse) const;
  // pixelRays in index space, so that a ray costs no matrix product: the
  // eye, and the direction through (x, y) as forward + u right + v up with
  // u = u0 + x du, v = v0 + y dv (world length sqrt(1 + u^2 + v^2)); the
  // box of voxel centres and the step, as the walks in lanes take them
  simd::WalkData indexRays_{};
  simd::WalkFn walkRun_ = nullptr;  // walks() in lanes (whole-volume frames), if enabled
  bool partOfWhole_ = false;  // the field's box is a part of the whole volume's (MPI)
  bool slabClips_ = false;    // the slab leaves out some of the volume
  double invStep_;
  std::shared_ptr<const TransferTables> tables_;
};

}  // namespace vol2
