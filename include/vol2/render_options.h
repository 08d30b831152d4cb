#pragma once
// What to render: mode, appearance and the switches of each speed-up.
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "vol2/geometry.h"
#include "vol2/transfer_function.h"

namespace vol2 {

struct IsoSurface {
  double value = 0;  // physical value
  glm::vec3 color{1, 1, 1};
  float opacity = 1;
  bool operator==(const IsoSurface&) const = default;
};

// A directional light, given in camera coordinates (x right, y up, z towards
// the viewer): (0,0,1) is a headlight.
struct Light {
  glm::dvec3 direction{0, 0, 1};
  float intensity = 1;
};

struct Material {
  float ambient = 0.2f, diffuse = 0.7f, specular = 0.3f, shininess = 20.0f;
};

struct RenderOptions {
  std::string mode = "dvr";  // a registered core function: iso, dvr, dvr-shaded, mip
  int width = 512, height = 512;
  TransferFunction tf;               // dvr, dvr-shaded, mip (colour of the maximum)
  std::vector<IsoSurface> isos;      // iso
  std::vector<Light> lights{Light{}};
  Material material;
  glm::vec3 background{0, 0, 0};
  Geometry geometry;  // triangles, lines and a cut plane mixed into the image

  // Sampling along a ray, in units of the smallest voxel spacing.
  double stepVoxels = 0.5;
  // Distance over which a TF opacity holds (world units); 0: the smallest spacing.
  double opacityUnitDistance = 0;

  // Speed-ups, each switchable so that its effect can be measured.
  bool precomputedNormals = true;   // quantized per-voxel normals + shading table
  bool emptySpaceSkipping = true;   // macrocell min/max grid
  bool earlyTermination = true;
  // Runs of samples in vector lanes where the CPU has them (the same image
  // bit for bit; off: the scalar loop): simdLanes 16 (AVX-512), 8 (AVX2),
  // or 0, the widest the CPU has.
  bool simd = true;
  int simdLanes = 0;
  // High enough that slabs, each stopping on its own opacity, agree with the
  // whole ray to within 1/255 (each drops at most 1 - terminationOpacity).
  float terminationOpacity = 0.998f;

  int threads = 0;  // 0: one per core
};

}  // namespace vol2
