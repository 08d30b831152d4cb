#pragma once
// Unit normals packed into 16 bits by the octahedral map: the sphere folded
// onto a square, 255 x 255 cells, about 0.5 degree apart. Code kZero marks a
// voxel with no gradient (homogeneous material).
#include <cmath>
#include <cstdint>

#include <glm/glm.hpp>

namespace vol2::normal_code {

constexpr int kSide = 255;
constexpr std::uint16_t kZero = 0xFFFF;
constexpr int kCount = kSide * kSide;  // codes 0 .. kCount-1 are directions

inline float signNotZero(float v) { return v < 0 ? -1.0f : 1.0f; }
// std::lround for a > -0.5 (the cell coordinates here are 0..254), inline:
// the library call took a fifth of loading a volume. Exact: a float plus 0.5
// is exact in a double, and above zero, where truncating is flooring.
inline int roundToCell(float a) { return int(double(a) + 0.5); }

inline std::uint16_t encode(glm::vec3 n) {
  float l1 = std::fabs(n.x) + std::fabs(n.y) + std::fabs(n.z);
  if (!(l1 > 0)) return kZero;
  float x = n.x / l1, y = n.y / l1;
  if (n.z < 0) {
    float fx = (1 - std::fabs(y)) * signNotZero(x), fy = (1 - std::fabs(x)) * signNotZero(y);
    x = fx, y = fy;
  }
  int u = roundToCell((x * 0.5f + 0.5f) * (kSide - 1));
  int v = roundToCell((y * 0.5f + 0.5f) * (kSide - 1));
  return std::uint16_t(u * kSide + v);
}

inline glm::vec3 decode(std::uint16_t code) {
  if (code >= kCount) return glm::vec3(0);
  float x = float(code / kSide) / (kSide - 1) * 2 - 1;
  float y = float(code % kSide) / (kSide - 1) * 2 - 1;
  float z = 1 - std::fabs(x) - std::fabs(y);
  if (z < 0) {
    float fx = (1 - std::fabs(y)) * signNotZero(x), fy = (1 - std::fabs(x)) * signNotZero(y);
    x = fx, y = fy;
  }
  return glm::normalize(glm::vec3(x, y, z));
}

}  // namespace vol2::normal_code
