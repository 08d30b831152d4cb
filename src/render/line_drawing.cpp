#include "render/line_drawing.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vol2 {

namespace {

constexpr float kFar = std::numeric_limits<float>::infinity();

// The length of [c - 0.5, c + 0.5] (a pixel's box about c) inside [lo, hi].
double boxOverlap(double c, double lo, double hi) {
  return std::clamp(std::min(c + 0.5, hi) - std::max(c - 0.5, lo), 0.0, 1.0);
}

bool finite(const glm::dvec3& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }

// Liang-Barsky: narrows [s0, s1] to the part of p + s d inside [lo, hi] on one axis.
bool clipAxis(double p, double d, double lo, double hi, double& s0, double& s1) {
  if (d == 0) return p >= lo && p <= hi;
  double a = (lo - p) / d, b = (hi - p) / d;
  if (a > b) std::swap(a, b);
  s0 = std::max(s0, a);
  s1 = std::min(s1, b);
  return s0 <= s1;
}

class LineRaster {
 public:
  LineRaster(std::span<glm::vec4> rgba, std::span<float> depth, int width, int height, const Camera& camera)
      : rgba_(rgba), depth_(depth), w_(width), h_(height), camera_(camera) {
    const std::size_t n = std::size_t(width) * height;
    setCoverage_.assign(n, 0.0f);
    setDepth_.assign(n, kFar);
    lines_.assign(n, glm::vec4(0));
    linesDepth_.assign(n, kFar);
  }

  void drawSet(const LineSet& set) {
    const double half = 0.5 * double(set.width);
    if (!(half > 0) || !std::isfinite(half)) return;
    for (const glm::uvec2& s : set.segments) {
      if (s.x >= set.points.size() || s.y >= set.points.size()) continue;
      glm::dvec3 a(set.points[s.x]), b(set.points[s.y]);
      if (finite(a) && finite(b)) segment(a, b, half);
    }
    mergeSet(set.color);
  }

  // The lines over the image; their depth where they are at least half opaque.
  void finish() {
    for (std::size_t i : linesTouched_) {
      const glm::vec4 l = lines_[i];
      rgba_[i] = l + (1.0f - l.a) * rgba_[i];
      if (l.a >= 0.5f) depth_[i] = std::min(depth_[i], linesDepth_[i]);
    }
  }

 private:
  // Clip a-b to the space in front of the eye and to the image (with a margin
  // wider than the line), then rasterize what is left.
  void segment(glm::dvec3 a, glm::dvec3 b, double half) {
    const glm::dvec3 f = camera_.forward();
    double za = glm::dot(a - camera_.position, f), zb = glm::dot(b - camera_.position, f);
    // near the eye plane a point projects arbitrarily far; a relative margin
    // keeps the projection finite and the part it removes invisible
    const double zNear = 1e-6 * std::max(std::abs(za), std::abs(zb));
    if (!(zNear > 0) || (za < zNear && zb < zNear)) return;
    if (za < zNear) a += (zNear - za) / (zb - za) * (b - a);
    if (zb < zNear) b += (zNear - zb) / (za - zb) * (a - b);
    glm::dvec3 pa = camera_.project(a, w_, h_), pb = camera_.project(b, w_, h_);
    const double margin = half + 2;
    double s0 = 0, s1 = 1;
    const glm::dvec2 d(pb.x - pa.x, pb.y - pa.y);
    if (!clipAxis(pa.x, d.x, -margin, w_ + margin, s0, s1) || !clipAxis(pa.y, d.y, -margin, h_ + margin, s0, s1))
      return;
    if (s0 > 0 || s1 < 1) {
      // screen fraction s lies at fraction s za / (s za + (1 - s) zb) of a-b
      auto at = [&](double s) { return a + (s * pa.z / (s * pa.z + (1 - s) * pb.z)) * (b - a); };
      glm::dvec3 a2 = at(s0), b2 = at(s1);
      a = a2, b = b2;
      pa = camera_.project(a, w_, h_), pb = camera_.project(b, w_, h_);
    }
    rasterize(a, b, pa, pb, half);
  }

  void rasterize(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& pa, const glm::dvec3& pb, double half) {
    const glm::dvec2 p0(pa.x, pa.y), delta = glm::dvec2(pb.x, pb.y) - p0;
    const double length = glm::length(delta);
    const glm::dvec2 dir = length > 1e-12 ? delta / length : glm::dvec2(1, 0);
    const glm::dvec2 normal(-dir.y, dir.x);
    const double reach = half + 0.5;  // farthest pixel centre with any coverage, across
    const double ext = half + 1;
    const int x0 = std::max(0, int(std::floor(std::min(pa.x, pb.x) - ext)));
    const int x1 = std::min(w_ - 1, int(std::floor(std::max(pa.x, pb.x) + ext)));
    const int y0 = std::max(0, int(std::floor(std::min(pa.y, pb.y) - ext)));
    const int y1 = std::min(h_ - 1, int(std::floor(std::max(pa.y, pb.y) + ext)));
    for (int y = y0; y <= y1; ++y) {
      const double yc = y + 0.5 - p0.y;
      int xa = x0, xb = x1;
      if (std::abs(normal.x) > 1e-9) {
        // pixel centres within `reach` of the line's axis on this row
        double e0 = (-reach - normal.y * yc) / normal.x, e1 = (reach - normal.y * yc) / normal.x;
        if (e0 > e1) std::swap(e0, e1);
        // (clamped as doubles: a nearly horizontal line puts them far out)
        xa = int(std::clamp(std::ceil(p0.x + e0 - 0.5), double(x0), double(x1) + 1));
        xb = int(std::clamp(std::floor(p0.x + e1 - 0.5), double(x0) - 1, double(x1)));
      }
      for (int x = xa; x <= xb; ++x) {
        const glm::dvec2 c(x + 0.5 - p0.x, yc);
        const double along = glm::dot(c, dir), across = std::abs(glm::dot(c, normal));
        const double coverage = boxOverlap(across, -half, half) * boxOverlap(along, -half, length + half);
        if (coverage <= 0) continue;
        // perspective-correct: the screen fraction s lies at fraction t of a-b
        const double s = length > 1e-12 ? std::clamp(along / length, 0.0, 1.0) : 0.0;
        const double t = s * pa.z / (s * pa.z + (1 - s) * pb.z);
        fragment(std::size_t(y) * w_ + x, coverage, float(glm::length(a + t * (b - a) - camera_.position)));
      }
    }
  }

  void fragment(std::size_t i, double coverage, float distance) {
    // behind the first surface; a fully transparent pixel hides nothing
    // whatever its depth
    if (!(distance < depth_[i]) && rgba_[i].a > 0) return;
    if (setCoverage_[i] == 0) setTouched_.push_back(i);
    setCoverage_[i] = std::max(setCoverage_[i], float(coverage));
    setDepth_[i] = std::min(setDepth_[i], distance);
  }

  // One set's fragments into the lines so far: the nearer over the farther.
  void mergeSet(const glm::vec3& color) {
    for (std::size_t i : setTouched_) {
      const float c = setCoverage_[i], d = setDepth_[i];
      const glm::vec4 frag(color * c, c);
      glm::vec4& l = lines_[i];
      if (l.a == 0 && linesDepth_[i] == kFar) linesTouched_.push_back(i);
      if (d < linesDepth_[i]) {
        l = frag + (1.0f - frag.a) * l;
        linesDepth_[i] = d;
      } else {
        l += (1.0f - l.a) * frag;
      }
      setCoverage_[i] = 0;
      setDepth_[i] = kFar;
    }
    setTouched_.clear();
  }

  std::span<glm::vec4> rgba_;
  std::span<float> depth_;
  int w_, h_;
  const Camera& camera_;
  std::vector<float> setCoverage_, setDepth_;  // the set being drawn
  std::vector<std::size_t> setTouched_;
  std::vector<glm::vec4> lines_;  // premultiplied, all sets so far
  std::vector<float> linesDepth_;
  std::vector<std::size_t> linesTouched_;
};

}  // namespace

void drawLines(std::span<glm::vec4> rgba, std::span<float> depth, int width, int height, const Camera& camera,
               const std::vector<LineSet>& lines) {
  const bool any = std::any_of(lines.begin(), lines.end(), [](const LineSet& s) { return !s.segments.empty(); });
  if (!any || width <= 0 || height <= 0) return;
  LineRaster raster(rgba, depth, width, height, camera);
  for (const LineSet& set : lines) raster.drawSet(set);
  raster.finish();
}

}  // namespace vol2
