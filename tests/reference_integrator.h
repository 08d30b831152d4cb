#pragma once
// A reference implementation of the optical model the renderer implements,
// written independently of src/render and kept deliberately slow and simple:
// physical values in doubles (no quantization, no lookup tables), trilinear
// interpolation computed from the voxels at every sample, gradients by
// central differences of that trilinear field at the sample itself, no
// macrocells, no normals cache, and a step that can be a fraction of the
// renderer's.
//
// The model (see the renderer's documentation):
//  * the ray of pixel (x, y) is that of image point (x + 0.5, y + 0.5) of a
//    pinhole camera with a vertical field of view and a VTK window centre;
//  * samples lie at world distances t = t0 + j * step from the eye, j >= 0,
//    up to where the ray leaves the box of voxel centres [0, dims-1] (index
//    space), t0 being where it enters it (0 with the eye inside);
//  * dvr: a TF opacity a per unit distance u becomes 1 - (1 - a)^(step/u) over
//    one step, composited front to back;
//  * dvr-shaded: the sample's colour is lit (ambient + diffuse) and gets a
//    specular term, both weighted by the sample's opacity;
//  * iso: every threshold crossing between two samples, placed by linear
//    interpolation, lit with the surface colour and composited with its
//    opacity; several crossings between two samples in distance order;
//  * mip: the largest sample value, shown in the TF colour, opacity 1.
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <thread>
#include <vector>

#include <glm/glm.hpp>

#include "vol2/camera.h"
#include "vol2/image.h"
#include "vol2/render_options.h"
#include "vol2/renderer.h"
#include "vol2/volume.h"

namespace vol2::ref {

struct PixelRay {
  glm::dvec3 origin;
  glm::dvec3 direction;  // unit
};

// The pinhole camera from Camera's fields alone (not Camera::ray): the image
// window on the plane at unit distance spans tan(viewAngle/2) * (aspect, 1)
// about its centre, which windowCenter shifts in units of the half-size.
inline PixelRay imagePointRay(const Camera& c, double x, double y, int width, int height) {
  glm::dvec3 f = glm::normalize(c.focalPoint - c.position);
  glm::dvec3 r = glm::normalize(glm::cross(f, c.viewUp));
  glm::dvec3 u = glm::cross(r, f);
  double halfH = std::tan(c.viewAngle * M_PI / 360.0);
  double halfW = halfH * double(width) / double(height);
  double sx = (2.0 * x / width - 1.0 + c.windowCenter.x) * halfW;
  double sy = (1.0 - 2.0 * y / height + c.windowCenter.y) * halfH;
  return {c.position, glm::normalize(f + sx * r + sy * u)};
}

// The volume's physical values, trilinearly interpolated, in doubles.
class Field {
 public:
  explicit Field(const Volume& v) : dims_(v.dims), values_(v.voxelCount()) {
    for (std::size_t i = 0; i < values_.size(); ++i) values_[i] = v.value(i);
    glm::dmat3 a(v.indexToWorld());
    worldToIndex_ = v.worldToIndex();
    gradientToWorld_ = glm::transpose(glm::inverse(a));
    minSpacing_ = std::min({v.spacing.x, v.spacing.y, v.spacing.z});
  }

  glm::ivec3 dims() const { return dims_; }
  double minSpacing() const { return minSpacing_; }
  const glm::dmat4& worldToIndex() const { return worldToIndex_; }

  double voxel(int i, int j, int k) const {
    return values_[(std::size_t(k) * dims_.y + j) * dims_.x + i];
  }

  // Trilinear interpolation at index position p (clamped into the box).
  double at(glm::dvec3 p) const {
    glm::dvec3 hi = glm::dvec3(dims_ - 1);
    p = glm::clamp(p, glm::dvec3(0), hi);
    int i0[3], i1[3];
    double f[3];
    for (int a = 0; a < 3; ++a) {
      i0[a] = std::min(int(std::floor(p[a])), dims_[a] - 1);
      i1[a] = std::min(i0[a] + 1, dims_[a] - 1);
      f[a] = p[a] - i0[a];
    }
    double sum = 0;
    for (int c = 0; c < 8; ++c) {
      int ix = (c & 1) ? i1[0] : i0[0], iy = (c & 2) ? i1[1] : i0[1], iz = (c & 4) ? i1[2] : i0[2];
      double w = ((c & 1) ? f[0] : 1 - f[0]) * ((c & 2) ? f[1] : 1 - f[1]) *
                 ((c & 4) ? f[2] : 1 - f[2]);
      sum += w * voxel(ix, iy, iz);
    }
    return sum;
  }

  // World-space gradient at index position p: central differences of the
  // trilinear field over +-delta index units (one-sided where the box ends),
  // taken to the world by the inverse transpose of index -> world.
  glm::dvec3 worldGradient(glm::dvec3 p, double delta) const {
    glm::dvec3 g;
    glm::dvec3 hi = glm::dvec3(dims_ - 1);
    for (int a = 0; a < 3; ++a) {
      glm::dvec3 lo = p, up = p;
      lo[a] = std::max(p[a] - delta, 0.0);
      up[a] = std::min(p[a] + delta, hi[a]);
      double span = up[a] - lo[a], a1 = at(up), a0 = at(lo);
      // trilinear weights that do not sum to exactly one must not make a
      // gradient out of a uniform field
      double diff = std::abs(a1 - a0) <= 1e-12 * std::max(std::abs(a1), std::abs(a0)) ? 0.0 : a1 - a0;
      g[a] = span > 0 ? diff / span : 0.0;
    }
    return gradientToWorld_ * g;
  }

 private:
  glm::ivec3 dims_;
  std::vector<double> values_;
  glm::dmat4 worldToIndex_;
  glm::dmat3 gradientToWorld_;
  double minSpacing_;
};

struct Settings {
  int refine = 8;               // reference step = renderer's step / refine
  double gradientDelta = 0.25;  // index units, for the central differences
  // If set, the exact world-space gradient at a world point (an analytic
  // volume's), used instead of central differences.
  std::function<glm::dvec3(glm::dvec3)> analyticGradient;
  int threads = 0;  // 0: one per core
};

// Diffuse and specular light for a world gradient, from the camera alone.
struct Lighting {
  std::vector<glm::dvec3> dirs;
  std::vector<double> intensity;
  glm::dvec3 view;  // towards the viewer (at infinity)
  double shininess;

  Lighting(const Camera& c, const RenderOptions& o) : shininess(o.material.shininess) {
    glm::dvec3 f = glm::normalize(c.focalPoint - c.position);
    glm::dvec3 r = glm::normalize(glm::cross(f, c.viewUp));
    glm::dvec3 u = glm::cross(r, f);
    view = -f;
    for (const Light& l : o.lights) {
      glm::dvec3 d = l.direction.x * r + l.direction.y * u - l.direction.z * f;
      if (!(glm::length(d) > 0)) continue;
      dirs.push_back(glm::normalize(d));
      intensity.push_back(l.intensity);
    }
  }
  // (diffuse, specular); a zero gradient (homogeneous material, no surface)
  // shows its colour as if facing the light: full diffuse, no highlight
  glm::dvec2 at(glm::dvec3 gradient) const {
    double len = glm::length(gradient);
    if (!(len > 0)) return {1, 0};
    glm::dvec3 n = -gradient / len;
    if (glm::dot(n, view) < 0) n = -n;
    glm::dvec2 out(0);
    for (std::size_t i = 0; i < dirs.size(); ++i) {
      glm::dvec3 h = glm::normalize(dirs[i] + view);
      out.x += intensity[i] * std::max(0.0, glm::dot(n, dirs[i]));
      out.y += intensity[i] * std::pow(std::max(0.0, glm::dot(n, h)), shininess);
    }
    return out;
  }
};

struct Pixel {
  glm::dvec4 rgba{0};
  double depth = std::numeric_limits<double>::infinity();
};

// Triangles on a ray (R4), nearest first: where the ray meets each
// triangle's plane, kept when that point lies inside all three edges; flat
// lit with the face normal, premultiplied by the mesh's opacity.
struct GeometryHit {
  double t;
  glm::dvec3 rgb;  // premultiplied
  double alpha;
};
inline std::vector<GeometryHit> triangleHits(const RenderOptions& o, const Lighting& light, const PixelRay& ray) {
  std::vector<GeometryHit> hits;
  const Material& m = o.material;
  for (const TriangleMesh& mesh : o.geometry.meshes) {
    double alpha = std::clamp(double(mesh.opacity), 0.0, 1.0);
    for (const glm::uvec3& tri : mesh.triangles) {
      glm::dvec3 a(mesh.vertices[tri.x]), b(mesh.vertices[tri.y]), c(mesh.vertices[tri.z]);
      glm::dvec3 n = glm::cross(b - a, c - a);
      double facing = glm::dot(n, ray.direction);
      if (facing == 0 || !(alpha > 0)) continue;
      double t = glm::dot(n, a - ray.origin) / facing;
      if (!(t > 0)) continue;
      glm::dvec3 x = ray.origin + t * ray.direction;
      // inside: x on the same side of each edge as the triangle
      bool inside = glm::dot(glm::cross(b - a, x - a), n) >= 0 && glm::dot(glm::cross(c - b, x - b), n) >= 0 &&
                    glm::dot(glm::cross(a - c, x - c), n) >= 0;
      if (!inside) continue;
      glm::dvec2 l = light.at(n);
      glm::dvec3 rgb = glm::dvec3(mesh.color) * (m.ambient + m.diffuse * l.x) + m.specular * l.y;
      hits.push_back({t, alpha * rgb, alpha});
    }
  }
  std::sort(hits.begin(), hits.end(), [](const GeometryHit& x, const GeometryHit& y) { return x.t < y.t; });
  return hits;
}

// One ray of the model.
inline Pixel castRay(const Field& field, const Lighting& light, const RenderOptions& o,
                     const Settings& s, const PixelRay& ray) {
  Pixel px;
  const glm::dmat4 indexToWorld = glm::inverse(field.worldToIndex());
  auto gradient = [&](glm::dvec3 p) {
    if (s.analyticGradient) return s.analyticGradient(glm::dvec3(indexToWorld * glm::dvec4(p, 1.0)));
    return field.worldGradient(p, s.gradientDelta);
  };
  const glm::dvec3 io = glm::dvec3(field.worldToIndex() * glm::dvec4(ray.origin, 1.0));
  const glm::dvec3 id = glm::dmat3(field.worldToIndex()) * ray.direction;
  const double unit = o.opacityUnitDistance > 0 ? o.opacityUnitDistance : field.minSpacing();
  const double stop = o.earlyTermination ? o.terminationOpacity : 2.0;
  const Material& m = o.material;
  glm::dvec3 C(0);
  double A = 0;
  auto point = [&](double t) { return io + t * id; };
  auto composite = [&](glm::dvec3 rgbPremultiplied, double alpha, double t) {
    C += (1 - A) * rgbPremultiplied;
    A += (1 - A) * alpha;
    if (A >= 0.5 && !std::isfinite(px.depth)) px.depth = t;
  };
  auto done = [&] {
    px.rgba = glm::dvec4(C, A);
    return px;
  };
  // triangles (not in mip, which only projects a maximum) merge in by distance
  const std::vector<GeometryHit> hits = o.mode == "mip" ? std::vector<GeometryHit>{} : triangleHits(o, light, ray);
  std::size_t nextHit = 0;
  auto hitsBefore = [&](double t) {
    for (; nextHit < hits.size() && hits[nextHit].t < t && A < stop; ++nextHit)
      composite(hits[nextHit].rgb, hits[nextHit].alpha, hits[nextHit].t);
  };
  auto remainingHits = [&] {
    hitsBefore(std::numeric_limits<double>::infinity());
    return done();
  };

  // the part of the ray (t >= 0) inside the box [0, dims-1]
  double t0 = 0, t1 = std::numeric_limits<double>::infinity();
  const glm::dvec3 hi = glm::dvec3(field.dims() - 1);
  for (int a = 0; a < 3; ++a) {
    if (id[a] == 0) {
      if (io[a] < 0 || io[a] > hi[a]) return remainingHits();
      continue;
    }
    double ta = -io[a] / id[a], tb = (hi[a] - io[a]) / id[a];
    t0 = std::max(t0, std::min(ta, tb));
    t1 = std::min(t1, std::max(ta, tb));
  }
  if (t0 > t1) return remainingHits();
  const double h = o.stepVoxels * field.minSpacing() / s.refine;
  const long first = 0, last = long(std::floor((t1 - t0) / h + 1e-9));

  if (o.mode == "mip") {
    double vmax = -std::numeric_limits<double>::infinity();
    for (long j = first; j <= last; ++j) {
      double v = field.at(point(t0 + j * h));
      if (v > vmax) vmax = v, px.depth = t0 + j * h;
    }
    px.rgba = glm::dvec4(glm::dvec3(o.tf.color(vmax)), 1.0);
    return px;
  }

  if (o.mode == "iso") {
    double prev = 0;
    for (long j = first; j <= last; ++j) {
      double t = t0 + j * h, v = field.at(point(t));
      if (j > first && v != prev) {
        struct Hit { double t; int iso; };
        std::vector<Hit> hits;
        for (int i = 0; i < int(o.isos.size()); ++i) {
          double T = o.isos[i].value;
          if ((prev < T) != (v < T)) hits.push_back({t - h * (v - T) / (v - prev), i});
        }
        std::sort(hits.begin(), hits.end(), [](const Hit& a, const Hit& b) { return a.t < b.t; });
        for (const Hit& hit : hits) {
          hitsBefore(hit.t);
          if (A >= stop) return done();
          const IsoSurface& iso = o.isos[hit.iso];
          glm::dvec2 l = light.at(gradient(point(hit.t)));
          glm::dvec3 rgb = glm::dvec3(iso.color) * (m.ambient + m.diffuse * l.x) + m.specular * l.y;
          double op = std::clamp(double(iso.opacity), 0.0, 1.0);
          if (!std::isfinite(px.depth)) px.depth = hit.t;
          C += (1 - A) * op * rgb;
          A += (1 - A) * op;
          if (A >= stop) return done();
        }
      }
      prev = v;
      hitsBefore(t);
      if (A >= stop) return done();
    }
    return remainingHits();
  }

  const bool shaded = o.mode == "dvr-shaded";
  for (long j = first; j <= last; ++j) {
    double t = t0 + j * h;
    hitsBefore(t);
    if (A >= stop) break;
    glm::dvec3 p = point(t);
    double v = field.at(p);
    double a = std::clamp(double(o.tf.alpha(v)), 0.0, 1.0);
    if (a <= 0) continue;
    double alpha = a >= 1 ? 1.0 : 1.0 - std::pow(1.0 - a, h / unit);
    glm::dvec3 c(o.tf.color(v));
    glm::dvec3 rgb = alpha * c;
    if (shaded) {
      glm::dvec2 l = light.at(gradient(p));
      rgb = alpha * c * (m.ambient + m.diffuse * l.x) + alpha * m.specular * l.y;
    }
    composite(rgb, alpha, t);
    if (A >= stop) break;
  }
  return remainingHits();
}

// A whole frame of the model, one ray per pixel centre.
inline Image render(const Volume& volume, const Camera& camera, const RenderOptions& o,
                    const Settings& s = {}) {
  Field field(volume);
  Lighting light(camera, o);
  Image img(o.width, o.height);
  unsigned nt = s.threads > 0 ? unsigned(s.threads) : std::max(1u, std::thread::hardware_concurrency());
  std::vector<std::thread> pool;
  for (unsigned w = 0; w < nt; ++w)
    pool.emplace_back([&, w] {
      for (int y = int(w); y < o.height; y += int(nt))
        for (int x = 0; x < o.width; ++x) {
          Pixel p = castRay(field, light, o, s, imagePointRay(camera, x + 0.5, y + 0.5, o.width, o.height));
          img.at(x, y) = glm::vec4(p.rgba);
          img.depth[std::size_t(y) * o.width + x] = float(p.depth);
        }
    });
  for (auto& t : pool) t.join();
  return img;
}

// Largest absolute difference of any RGBA channel (of the first `channels`: 3, colour alone).
inline double maxChannelDifference(const Image& a, const Image& b, int channels = 4) {
  double m = 0;
  for (std::size_t i = 0; i < a.rgba.size(); ++i)
    for (int k = 0; k < channels; ++k) m = std::max(m, double(std::fabs(a.rgba[i][k] - b.rgba[i][k])));
  return m;
}

}  // namespace vol2::ref
