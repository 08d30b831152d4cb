#include "vol2/phantom.h"

#include <algorithm>
#include <cmath>
#include <thread>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

namespace vol2 {

namespace {

// One ellipsoid of the phantom: density added inside it.
struct Ellipsoid {
  double density;
  glm::dvec3 semiAxes, center;
  double phi, theta, psi;  // z-x-z Euler angles, degrees
};

// Kak & Slaney's 3-D head phantom with the higher-contrast densities used
// for display (Toft's "modified" values): skull 1.0, brain 0.2, ventricles 0.
const Ellipsoid kHead[] = {
    {1.0, {.6900, .920, .810}, {0, 0, 0}, 0, 0, 0},
    {-.8, {.6624, .874, .780}, {0, -.0184, 0}, 0, 0, 0},
    {-.2, {.1100, .310, .220}, {.22, 0, 0}, -18, 0, 10},
    {-.2, {.1600, .410, .280}, {-.22, 0, 0}, 18, 0, 10},
    {.1, {.2100, .250, .410}, {0, .35, -.15}, 0, 0, 0},
    {.1, {.0460, .046, .050}, {0, .1, .25}, 0, 0, 0},
    {.1, {.0460, .046, .050}, {0, -.1, .25}, 0, 0, 0},
    {.1, {.0460, .023, .050}, {-.08, -.605, 0}, 0, 0, 0},
    {.1, {.0230, .023, .020}, {0, -.606, 0}, 0, 0, 0},
    {.1, {.0230, .046, .020}, {.06, -.605, 0}, 0, 0, 0},
};

struct PlacedEllipsoid {
  double density;
  glm::dmat3 toLocal;  // world -> unit-sphere coordinates
  glm::dvec3 center;
};

std::vector<PlacedEllipsoid> place() {
  std::vector<PlacedEllipsoid> out;
  for (const auto& e : kHead) {
    glm::dmat4 r = glm::rotate(glm::dmat4(1.0), glm::radians(e.phi), {0, 0, 1}) *
                   glm::rotate(glm::dmat4(1.0), glm::radians(e.theta), {1, 0, 0}) *
                   glm::rotate(glm::dmat4(1.0), glm::radians(e.psi), {0, 0, 1});
    glm::dmat3 scale(1.0);
    for (int a = 0; a < 3; ++a) scale[a][a] = 1.0 / e.semiAxes[a];
    out.push_back({e.density, scale * glm::transpose(glm::dmat3(r)), e.center});
  }
  return out;
}

// Each ellipsoid's edge is a linear ramp `edge` wide (world units), centred on
// the surface, using the first-order distance g/|grad g| of g = |q|^2 - 1.
// Smooth edges make well-behaved gradients, hence normals and isosurfaces.
double density(const std::vector<PlacedEllipsoid>& es, const glm::dvec3& p, double edge) {
  double d = 0;
  for (const auto& e : es) {
    glm::dvec3 q = e.toLocal * (p - e.center);
    double g = glm::dot(q, q) - 1.0;
    double grad = 2.0 * glm::length(glm::transpose(e.toLocal) * q);
    double dist = grad > 0 ? g / grad : -1.0;
    d += e.density * std::clamp(0.5 - dist / edge, 0.0, 1.0);
  }
  return d;
}

}  // namespace

// z-slices [zFirst, zLast] of the n^3 phantom, placed as in the whole.
static Volume phantomSlices(int n, int zFirst, int zLast) {
  const int depth = zLast - zFirst + 1;
  Volume v = Volume::allocate({n, n, depth}, VoxelType::UInt8);
  v.source = "shepp-logan-" + std::to_string(n);
  v.origin = glm::dvec3(-(n - 1) * 0.5);  // centred, 1 mm voxels, identity direction
  v.origin.z += zFirst;
  const auto es = place();
  auto* out = v.voxels<std::uint8_t>();
  const double voxel = 2.0 / n;  // in phantom units
  auto slice = [&](int k) {
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        glm::dvec3 p = (2.0 * glm::dvec3(i, j, k + zFirst) + 1.0) / double(n) - 1.0;
        double d = density(es, p, 3.0 * voxel);
        out[v.index(i, j, k)] = std::uint8_t(std::clamp(d, 0.0, 1.0) * 255 + 0.5);
      }
  };
  unsigned nt = std::max(1u, std::thread::hardware_concurrency());
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < nt; ++t)
    pool.emplace_back([&, t] {
      for (int k = int(t); k < depth; k += int(nt)) slice(k);
    });
  for (auto& th : pool) th.join();
  return v;
}

Volume sheppLoganPhantom(int n) { return phantomSlices(n, 0, n - 1); }

Volume sheppLoganPhantomHeader(int n) {
  Volume v = phantomSlices(n, 0, 0);
  v.dims = {n, n, n};
  v.data.clear();
  v.whole = Volume::Whole{v.dims, 0, {0, 255}};
  return v;
}

Volume sheppLoganPhantomSlices(int n, int zFirst, int zLast) {
  zFirst = std::clamp(zFirst, 0, n - 1), zLast = std::clamp(zLast, zFirst, n - 1);
  Volume v = phantomSlices(n, zFirst, zLast);
  v.whole = Volume::Whole{{n, n, n}, zFirst, v.storedRange()};
  return v;
}

}  // namespace vol2
