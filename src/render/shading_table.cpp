#include "render/shading_table.h"

#include <algorithm>
#include <cmath>

#include "render/normal_code.h"

namespace vol2 {

void Lighting::add(glm::vec3 dir, float i) {
  dirs.push_back(dir);
  halfway.push_back(glm::normalize(dir + viewDir));
  intensity.push_back(i);
}

// c^s for c in [0, 1]: by squaring where s is a whole number (the usual
// shininess, and a headlight's table is made again for every view of a drag:
// 65k powers per frame), else std::pow.
static float power(float c, float s) {
  if (s >= 1 && s <= 1024 && s == std::floor(s)) {
    float r = 1;
    for (unsigned e = unsigned(s);; c *= c) {
      if (e & 1) r *= c;
      if (!(e >>= 1)) return r;
    }
  }
  // pow(0, s) is 0 for s > 0: no call for the half of the sphere facing away
  return c > 0 || !(s > 0) ? std::pow(c, s) : 0.0f;
}

glm::vec2 Lighting::at(glm::vec3 n) const {
  if (glm::dot(n, viewDir) < 0) n = -n;  // two-sided: light the face we see
  glm::vec2 out(0);
  for (std::size_t i = 0; i < dirs.size(); ++i) {
    out.x += intensity[i] * std::max(0.0f, glm::dot(n, dirs[i]));
    out.y += intensity[i] * power(std::max(0.0f, glm::dot(n, halfway[i])), shininess);
  }
  return out;
}

// The unit normal of every code, decoded once for the process.
static const std::vector<glm::vec3>& directions() {
  static const std::vector<glm::vec3> all = [] {
    std::vector<glm::vec3> d(normal_code::kCount);
    for (int code = 0; code < normal_code::kCount; ++code) d[std::size_t(code)] = normal_code::decode(std::uint16_t(code));
    return d;
  }();
  return all;
}

ShadingTable ShadingTable::build(const Lighting& lighting) {
  // A voxel without gradient (homogeneous material) has no surface to light:
  // it shows its colour as if facing the light, so that the inside of a
  // uniform region does not speckle dark next to lit boundary voxels.
  std::vector<glm::vec2> light(0x10000, kNoGradientLight);
  const std::vector<glm::vec3>& n = directions();
  float top = 0;
  for (std::size_t code = 0; code < n.size(); ++code) light[code] = lighting.at(n[code]);
  for (glm::vec2 l : light) top = std::max({top, l.x, l.y});
  ShadingTable t;
  t.scale = top / 65535.0f;
  const float toFraction = top > 0 ? 65535.0f / top : 0.0f;
  auto fraction = [&](float v) { return std::uint32_t(std::max(0.0f, v * toFraction + 0.5f)); };
  t.packed.resize(light.size());
  for (std::size_t i = 0; i < light.size(); ++i) t.packed[i] = fraction(light[i].x) | fraction(light[i].y) << 16;
  return t;
}

}  // namespace vol2
