#pragma once
// Light per normal direction, and the table of it that shaded modes read:
// diffuse and specular for every normal code as two 16-bit fractions of the
// brightest (low half diffuse), so that one 4-byte read fetches both and the
// table takes half the cache of two floats. Building it lights all 65k
// directions, in vector lanes where the CPU has them (a moving headlight
// needs a new table for every view of a drag); ShadingTables builds it once
// for every caster of a renderer that renders the same view, and keeps it
// while view and lights stay (the refinement levels of a view that does not
// move).
#include <cstdint>
#include <memory>
#include <vector>

#include <glm/glm.hpp>

#include "render/keep_last.h"
#include "render/simd.h"

namespace vol2 {

// The lights of a frame in world space, for Blinn-Phong on a unit normal.
struct Lighting {
  Lighting() = default;
  Lighting(glm::vec3 viewDir, float shininess) : viewDir(viewDir), shininess(shininess) {}

  glm::vec3 viewDir{0};  // towards the eye, unit
  float shininess = 0;
  std::vector<glm::vec3> dirs;     // towards each light, unit
  std::vector<glm::vec3> halfway;  // normalize(dir + viewDir), per light
  std::vector<float> intensity;
  bool operator==(const Lighting&) const = default;

  void add(glm::vec3 dir, float intensity);  // dir: unit
  // diffuse and specular light of a world-space unit normal, two-sided
  glm::vec2 at(glm::vec3 normal) const;
};

struct ShadingTable {
  static constexpr glm::vec2 kNoGradientLight{1.0f, 0.0f};  // full diffuse, no highlight
  std::vector<std::uint32_t> packed;  // per normal code (0x10000)
  float scale = 0;                    // a fraction's unit: the brightest light / 65535
  // the light of each direction in lanes where `lanes` is given (and the
  // shininess a whole number): the same table, sooner
  static ShadingTable build(const Lighting& lighting, const simd::Kernels* lanes = simd::kernels());
};

class ShadingTables {
 public:
  std::shared_ptr<const ShadingTable> get(const Lighting& lighting) {
    return last_.get(lighting, [&] { return ShadingTable::build(lighting); });
  }

 private:
  KeepLast<Lighting, ShadingTable> last_;
};

}  // namespace vol2
