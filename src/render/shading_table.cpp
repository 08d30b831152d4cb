#include "render/shading_table.h"

#include <algorithm>
#include <cmath>

#include "render/normal_code.h"
#include "render/simd.h"

namespace vol2 {

void Lighting::add(glm::vec3 dir, float i) {
  dirs.push_back(dir);
  halfway.push_back(glm::normalize(dir + viewDir));
  intensity.push_back(i);
}

// Whether c^s is taken by squaring: s a whole number (the usual shininess),
// here and in the vector kernels, which take no other.
static bool raisedBySquaring(float s) { return s >= 0 && s <= 1024 && s == std::floor(s); }

// c^s for c in [0, 1]: by squaring where s is a whole number (c^0 = 1, as
// std::pow), else std::pow.
static float power(float c, float s) {
  if (raisedBySquaring(s)) {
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

// The unit normal of every code, decoded once for the process, as three
// arrays padded to a whole number of vector groups.
struct Directions {
  static constexpr int kPadded = simd::wholeGroups(normal_code::kCount);
  std::vector<float> x, y, z;
  Directions() : x(kPadded, 0.0f), y(kPadded, 0.0f), z(kPadded, 0.0f) {
    for (int code = 0; code < normal_code::kCount; ++code) {
      const glm::vec3 n = normal_code::decode(std::uint16_t(code));
      x[std::size_t(code)] = n.x, y[std::size_t(code)] = n.y, z[std::size_t(code)] = n.z;
    }
  }
  glm::vec3 operator[](std::size_t code) const { return {x[code], y[code], z[code]}; }
};
static const Directions& directions() {
  static const Directions all;
  return all;
}

// lighting.at(n) for the directions n of codes [first, first + count), count
// at most kChunk: in lanes where the kernels can (the same numbers), else one
// by one. In chunks, so that building a table allocates nothing but the table.
class DirectionLight {
 public:
  static constexpr int kChunk = 1024;  // a multiple of the widest lanes
  DirectionLight(const DirectionLight&) = delete;  // data_ points into lights_
  DirectionLight(const Lighting& lighting, const simd::Kernels* lanes) : lighting_(lighting) {
    const float s = lighting.shininess;
    if (!lanes || !raisedBySquaring(s)) return;
    light_ = lanes->light;
    for (std::size_t i = 0; i < lighting.dirs.size(); ++i) {
      const glm::vec3 d = lighting.dirs[i], h = lighting.halfway[i];
      lights_.insert(lights_.end(), {d.x, d.y, d.z, h.x, h.y, h.z, lighting.intensity[i]});
    }
    const glm::vec3 v = lighting.viewDir;
    data_ = {{v.x, v.y, v.z}, lights_.data(), int(lighting.dirs.size()), unsigned(s)};
  }
  void operator()(int first, int count, float* diffuse, float* specular) const {
    const Directions& n = directions();
    if (light_) {  // a whole number of groups: the directions are padded, the chunk is whole groups
      const std::size_t at = std::size_t(first);
      light_(data_, &n.x[at], &n.y[at], &n.z[at], simd::wholeGroups(count), diffuse, specular);
      return;
    }
    for (int i = 0; i < count; ++i) {
      const glm::vec2 l = lighting_.at(n[std::size_t(first + i)]);
      diffuse[i] = l.x, specular[i] = l.y;
    }
  }

 private:
  const Lighting& lighting_;
  simd::LightFn light_ = nullptr;
  std::vector<float> lights_;
  simd::LightingData data_{};
};

ShadingTable ShadingTable::build(const Lighting& lighting, const simd::Kernels* lanes) {
  // A voxel without gradient (homogeneous material) has no surface to light:
  // it shows its colour as if facing the light, so that the inside of a
  // uniform region does not speckle dark next to lit boundary voxels.
  const DirectionLight light(lighting, lanes);
  constexpr int kChunk = DirectionLight::kChunk;
  alignas(64) float diffuse[kChunk], specular[kChunk];
  // the brightest light first (the unit of the fractions), then the fractions:
  // lighting every direction twice costs less than keeping all of them
  float top = std::max(kNoGradientLight.x, kNoGradientLight.y);
  for (int first = 0; first < normal_code::kCount; first += kChunk) {
    const int count = std::min(kChunk, normal_code::kCount - first);
    light(first, count, diffuse, specular);
    for (int i = 0; i < count; ++i) top = std::max(top, std::max(diffuse[i], specular[i]));
  }
  ShadingTable t;
  t.scale = top / 65535.0f;
  const float toFraction = top > 0 ? 65535.0f / top : 0.0f;
  auto fraction = [&](float v) { return std::uint32_t(std::max(0.0f, v * toFraction + 0.5f)); };
  auto pack = [&](glm::vec2 l) { return fraction(l.x) | fraction(l.y) << 16; };
  t.packed.assign(0x10000, pack(kNoGradientLight));
  for (int first = 0; first < normal_code::kCount; first += kChunk) {
    const int count = std::min(kChunk, normal_code::kCount - first);
    light(first, count, diffuse, specular);
    for (int i = 0; i < count; ++i) t.packed[std::size_t(first + i)] = pack({diffuse[i], specular[i]});
  }
  return t;
}

}  // namespace vol2
