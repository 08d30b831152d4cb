#pragma once
// The description of one frame that the master sends to every node: camera,
// mode and appearance, sampling, the load-balancing scheme and which stages
// run as by-pass code. Every node derives the same work units and bands from
// it, so messages name units and bands by number only.
#include <cstdint>
#include <string>

#include "vol2/camera.h"
#include "vol2/pipeline.h"
#include "vol2/render_options.h"

namespace vol2 {

struct FrameSpec {
  std::uint64_t frame = 0;
  Camera camera;
  RenderOptions options;
  int spacing = 1;  // pixels between samples
  // Successive refinement: the samples of this coarser spacing (0: none) are
  // already on the compositors for this view and are not cast again.
  int reuseSpacing = 0;
  // The adaptive frame just before, of this view at this spacing, delivered
  // its squares: the samples it cast are on the compositors and not cast
  // again (the master hands out each unit's CastMask; it clears this where it
  // has not every one).
  std::uint8_t reuseCast = 0;
  // Partial updating: only the samples of this phase (of 1, 2 or 4) are renewed.
  int partialPhases = 1, partialPhase = 0;
  std::string filter = "bilinear";  // the resampler's kernel
  // Adaptive sampling inside squares (Subdivision as a number: 0 off, 1 full,
  // 2 partial): first every `adaptiveFrom` pixels, refined to `spacing`.
  std::uint8_t adaptive = 0;
  float threshold = kDefaultAdaptiveThreshold;
  int adaptiveFrom = 16;
  std::uint8_t surfaceCodes = 1;  // isosurfaces: compare the surface sequence codes
  Balance balance = Balance::Squares;
  std::uint8_t bypass = 0;  // Stage bits
  // The meshes (options.geometry.meshes) travel only with the first frame
  // of each generation, when they change; a later frame of it has none and
  // the casters use those they kept. 0: no meshes.
  std::uint64_t meshGeneration = 0;

  bool bypassed(Stage s) const { return (bypass & std::uint8_t(s)) != 0; }
  // Adaptive sampling with several slabs: each square is refined by a
  // compositor on the composited samples, so that all slabs sample the same
  // positions (messages SquareRound, CastPositions, RefinedPart). With one
  // slab the caster refines on its own (its segments are whole rays).
  bool refinesOnCompositors(int slabs) const {
    return adaptive != 0 && slabs > 1 && balance == Balance::Squares && !bypassed(Stage::Casters) &&
           !bypassed(Stage::Compositors);
  }
  // Adaptive squares reach the compositors finished, colour and depth per
  // sample (RefinedPart): from their refiner, or with one slab from the
  // caster that sampled them (a whole ray needs no compositing, so the rest
  // of its segment would travel for nothing). Otherwise an adaptive frame's
  // casters cast every sample (with slabs and the compositors by-passed,
  // nothing would choose the positions).
  bool deliversSquares(int slabs) const {
    return refinesOnCompositors(slabs) || (adaptive != 0 && slabs == 1 && !bypassed(Stage::Casters));
  }

  template <class A> void fields(A& a) {
    a(frame, camera.position, camera.focalPoint, camera.viewUp, camera.viewAngle, camera.windowCenter);
    RenderOptions& o = options;
    a(o.mode, o.width, o.height, o.tf.colors, o.tf.opacity, o.isos, o.lights, o.material, o.background,
      o.stepVoxels, o.opacityUnitDistance, o.precomputedNormals, o.emptySpaceSkipping,
      o.earlyTermination, o.terminationOpacity, o.simd, o.simdLanes, o.threads, o.geometry);
    a(spacing, reuseSpacing, reuseCast, partialPhases, partialPhase, filter, adaptive, threshold, adaptiveFrom,
      surfaceCodes, balance, bypass, meshGeneration);
  }
};

}  // namespace vol2
