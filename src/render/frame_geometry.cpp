#include "render/frame_geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "render/prepared_frame.h"
#include "render/trilinear.h"

namespace vol2 {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// The first sample behind a hit at t: samples at exactly t lie in front.
int sampleBehind(double t, const RayWalk& w) { return w.sampleAtOrAfter(std::nextafter(t, INFINITY)); }

// PixelRays::project folded into one linear map and a divide: image x =
// (d . toX) / z + x0 with d = p - eye, z = d . forward (and y alike).
struct ScreenProjection {
  glm::dvec3 eye, forward, toX, toY;
  double x0, y0;
  explicit ScreenProjection(const PixelRays& r)
      : eye(r.eye), forward(r.forward), toX(r.right * (0.5 * r.width / r.halfW)),
        toY(r.up * (-0.5 * r.height / r.halfH)), x0((1.0 - r.cx / r.halfW) * 0.5 * r.width),
        y0((1.0 + r.cy / r.halfH) * 0.5 * r.height) {}

  // The bounding box in pixels (x0, y0, x1, y1) of the triangle a, a+e1, a+e2.
  glm::vec4 box(const MeshFaces::Face& f) const {
    const glm::vec3 v[3] = {f.a, f.a + f.e1, f.a + f.e2};
    glm::vec4 b(kInf, kInf, -kInf, -kInf);
    for (const glm::vec3& p : v) {
      const glm::dvec3 d = glm::dvec3(p) - eye;
      const double z = glm::dot(d, forward);
      // a vertex at or behind the eye: the triangle may cover any pixel
      if (!(z > 1e-9)) return glm::vec4(-kInf, -kInf, kInf, kInf);
      const double inv = 1.0 / z;
      const float x = float(glm::dot(d, toX) * inv + x0), y = float(glm::dot(d, toY) * inv + y0);
      b = glm::vec4(std::min(b.x, x), std::min(b.y, y), std::max(b.z, x), std::max(b.w, y));
    }
    // rays through the points of the box only: a margin for rounding
    return b + glm::vec4(-0.125f, -0.125f, 0.125f, 0.125f);
  }
};

// Bilinear value and gradient (per unit of plane coordinates) of a grid.
bool sampleGrid(const PlaneContours& c, glm::vec2 at, float& value, glm::vec2& gradient) {
  if (c.columns < 2 || c.rows < 2 || c.values.size() != std::size_t(c.columns) * c.rows) return false;
  glm::vec2 g = (at - c.origin) / c.step;
  if (!(g.x >= 0 && g.y >= 0 && g.x <= float(c.columns - 1) && g.y <= float(c.rows - 1))) return false;
  int i = std::min(int(g.x), c.columns - 2), j = std::min(int(g.y), c.rows - 2);
  float fx = g.x - float(i), fy = g.y - float(j);
  auto v = [&](int di, int dj) { return c.values[std::size_t(j + dj) * c.columns + (i + di)]; };
  float v00 = v(0, 0), v10 = v(1, 0), v01 = v(0, 1), v11 = v(1, 1);
  float top = v00 + (v10 - v00) * fx, bottom = v01 + (v11 - v01) * fx;
  value = top + (bottom - top) * fy;
  gradient = glm::vec2(((v10 - v00) * (1 - fy) + (v11 - v01) * fy) / c.step.x, (bottom - top) / c.step.y);
  return std::isfinite(value);
}

}  // namespace

FrameGeometry::FrameGeometry(const PreparedFrame& f) : f_(f), cut_(f.options.geometry.cut) {
  if (const std::vector<TriangleMesh>& meshes = f.options.geometry.meshes; !meshes.empty()) {
    meshes_ = f.field.meshFaces().get(meshes, [&] { return MeshFaces::of(meshes); });
    lightFaces();
    binFaces(f.options.width, f.options.height);
  }
  const double len = glm::length(cut_.normal);
  cut_.enabled = cut_.enabled && len > 0 && std::isfinite(len) && std::isfinite(glm::length(cut_.point));
  if (!cut_.enabled) return;
  n_ = cut_.normal / len;
  cut_.axes(u_, v_);
  // the colour map over the codes, like the transfer function's table; grey
  // over the stored range when none is given
  const double lo = f.field.physical(0), hi = f.field.physical(f.field.maxCode());
  planeLut_.resize(PreparedFrame::kLutSize);
  for (int b = 0; b < PreparedFrame::kLutSize; ++b) {
    double v = f.field.physical(b / double(f.lutScale));
    planeLut_[b] = cut_.colormap.colors.empty() ? glm::vec3(float(hi > lo ? (v - lo) / (hi - lo) : 1))
                                                : cut_.colormap.color(v);
  }
  pixelAngle_ = 2 * f.pixelRays.halfH / f.pixelRays.height;
}

// Flat shading: one normal, hence (directional lights) one colour per face.
void FrameGeometry::lightFaces() {
  const Material& m = f_.options.material;
  faceRgba_.resize(meshes_->faces.size());
  for (std::size_t i = 0; i < faceRgba_.size(); ++i) {
    const MeshFaces::Face& face = meshes_->faces[i];
    const glm::vec2 light = f_.lighting.at(face.normal);
    const glm::vec3 rgb = face.colour * (m.ambient + m.diffuse * light.x) + m.specular * light.y;
    faceRgba_[i] = glm::vec4(rgb * face.opacity, face.opacity);
  }
}

// The tile of image point (x, y) (its index), or -1 outside the tiles.
std::ptrdiff_t FrameGeometry::tileOf(double x, double y) const {
  const double tx = std::floor((x + Tiles::kBorder) / Tiles::kTile);
  const double ty = std::floor((y + Tiles::kBorder) / Tiles::kTile);
  if (!(tx >= 0 && ty >= 0 && tx < tiles_.columns && ty < tiles_.rows)) return -1;
  return std::ptrdiff_t(ty) * tiles_.columns + std::ptrdiff_t(tx);
}

bool FrameGeometry::mayHit(double x, double y) const {
  if (cut_.enabled || !tiles_.everywhere.empty()) return true;
  if (!meshes_ || meshes_->faces.empty()) return false;
  const std::ptrdiff_t tile = tileOf(x, y);
  return tile < 0 || tiles_.first[std::size_t(tile)] != tiles_.first[std::size_t(tile) + 1];
}

void FrameGeometry::binFaces(int width, int height) {
  constexpr int kTile = Tiles::kTile, kBorder = Tiles::kBorder;
  Tiles& t = tiles_;
  t.columns = (width + 2 * kBorder + kTile - 1) / kTile, t.rows = (height + 2 * kBorder + kTile - 1) / kTile;
  // per face the tiles [x0, x1] x [y0, y1] its screen box meets (none where
  // x0 > x1 or y0 > y1), kept for the two passes below
  thread_local std::vector<glm::ivec4> ranges;
  const std::vector<MeshFaces::Face>& faces = meshes_->faces;
  ranges.resize(faces.size());
  auto tile = [](float p, int n) {  // clamped in float first: a box may be infinite
    return int(std::floor(std::clamp((p + float(kBorder)) / float(kTile), -1.0f, float(n))));
  };
  const ScreenProjection screen(f_.pixelRays);
  for (std::size_t i = 0; i < faces.size(); ++i) {
    const glm::vec4 b = screen.box(faces[i]);
    ranges[i] = glm::ivec4(std::max(tile(b.x, t.columns), 0), std::max(tile(b.y, t.rows), 0),
                           std::min(tile(b.z, t.columns), t.columns - 1), std::min(tile(b.w, t.rows), t.rows - 1));
  }
  auto meets = [](const glm::ivec4& r) { return r.x <= r.z && r.y <= r.w; };
  auto wide = [](const glm::ivec4& r) { return std::int64_t(r.z - r.x + 1) * (r.w - r.y + 1) > Tiles::kWideTiles; };
  t.first.assign(std::size_t(t.columns) * t.rows + 1, 0);
  for (const glm::ivec4& r : ranges)
    if (meets(r) && !wide(r))
      for (int y = r.y; y <= r.w; ++y)
        for (int x = r.x; x <= r.z; ++x) ++t.first[std::size_t(y) * t.columns + x + 1];
  for (std::size_t i = 1; i < t.first.size(); ++i) t.first[i] += t.first[i - 1];
  t.triangles.resize(t.first.back());
  std::vector<std::uint32_t> next(t.first.begin(), t.first.end() - 1);
  for (std::uint32_t i = 0; i < ranges.size(); ++i) {
    const glm::ivec4& r = ranges[i];
    if (!meets(r)) continue;
    if (wide(r)) {
      t.everywhere.push_back(i);
      continue;
    }
    for (int y = r.y; y <= r.w; ++y)
      for (int x = r.x; x <= r.z; ++x) t.triangles[next[std::size_t(y) * t.columns + x]++] = i;
  }
}

bool FrameGeometry::owns(const RayWalk& w, float t) const {
  const Slab& slab = f_.field.slab();
  const bool first = slab.begin <= 0, last = slab.isLast(f_.field.layout().dims);
  if (first && last) return true;
  // by the hit's position along the slab axis, as samples are owned
  const float c = w.origin[slab.axis] + t * w.direction[slab.axis];
  return (first || c >= float(slab.begin)) && (last || c < float(slab.end));
}

void FrameGeometry::add(RayHits& hits, const GeometryHit& h) const {
  int i;
  if (hits.count < RayHits::kMax) {
    i = hits.count++;
  } else {
    if (hits.hit[RayHits::kMax - 1].t <= h.t) return;  // the farthest kept is nearer
    i = RayHits::kMax - 1;
  }
  for (; i > 0 && hits.hit[i - 1].t > h.t; --i) hits.hit[i] = hits.hit[i - 1];
  hits.hit[i] = h;
}

void FrameGeometry::collect(const Ray& ray, double x, double y, RayWalk& w, RayHits& hits) const {
  hits.count = 0;
  if (cut_.enabled && cut_.clip) clipToPlane(ray, w);
  const glm::vec3 o(ray.origin), d(ray.direction);
  const MeshFaces::Face* faces = meshes_ ? meshes_->faces.data() : nullptr;
  auto test = [&](std::uint32_t i) {  // Moller-Trumbore
    const MeshFaces::Face& tr = faces[i];
    glm::vec3 p = glm::cross(d, tr.e2);
    float det = glm::dot(tr.e1, p);
    if (det == 0) return;
    float inv = 1.0f / det;
    glm::vec3 s = o - tr.a;
    float u = glm::dot(s, p) * inv;
    if (!(u >= 0 && u <= 1)) return;
    glm::vec3 q = glm::cross(s, tr.e1);
    float v = glm::dot(d, q) * inv;
    if (!(v >= 0 && u + v <= 1)) return;
    float t = glm::dot(tr.e2, q) * inv;
    if (t > 0) add(hits, {t, sampleBehind(t, w), faceRgba_[i], kTriangleCode});
  };
  // the tile's triangles and those tested everywhere, in ascending order (so
  // that hits at equal distances keep one order)
  const Tiles& tiles = tiles_;
  if (const std::ptrdiff_t at = tileOf(x, y); at >= 0) {
    const std::uint32_t* binned = tiles.triangles.data();
    const std::uint32_t *a = binned + tiles.first[std::size_t(at)], *aEnd = binned + tiles.first[std::size_t(at) + 1];
    const std::uint32_t *b = tiles.everywhere.data(), *bEnd = b + tiles.everywhere.size();
    while (a != aEnd || b != bEnd) test(b == bEnd || (a != aEnd && *a < *b) ? *a++ : *b++);
  } else {
    for (std::uint32_t i = 0; i < faceRgba_.size(); ++i) test(i);
  }
  GeometryHit plane;
  if (cut_.enabled && cut_.textured && planeHit(ray, w, plane)) add(hits, plane);
  // nothing behind an opaque hit shows: no slab samples or composites it
  for (int i = 0; i < hits.count; ++i)
    if (hits.hit[i].rgba.a >= 1) {
      w.last = std::min(w.last, hits.hit[i].k - 1);
      hits.count = i + 1;
      break;
    }
  int kept = 0;
  for (int i = 0; i < hits.count; ++i)
    if (owns(w, hits.hit[i].t)) hits.hit[kept++] = hits.hit[i];
  hits.count = kept;
}

// Keeps the samples with n . (x - point) <= 0.
void FrameGeometry::clipToPlane(const Ray& ray, RayWalk& w) const {
  const double s0 = glm::dot(n_, ray.origin - cut_.point), s1 = glm::dot(n_, ray.direction);
  if (s1 == 0) {
    if (s0 > 0) w.last = w.first - 1;
    return;
  }
  const double tp = -s0 / s1;
  if (s1 > 0) {
    w.last = std::min(w.last, sampleBehind(tp, w) - 1);
  } else {
    const int kept = w.sampleAtOrAfter(tp);
    w.first = std::max(w.first, kept);
    if (w.first - 1 < kept) w.previousInside = false;  // the sample before was cut away
  }
}

bool FrameGeometry::planeHit(const Ray& ray, const RayWalk& w, GeometryHit& out) const {
  const double s1 = glm::dot(n_, ray.direction);
  if (s1 == 0) return false;
  const double t = glm::dot(n_, cut_.point - ray.origin) / s1;
  if (!(t > 0)) return false;
  // textured where the plane crosses the volume's box of voxel centres
  const glm::vec3 p = w.origin + float(t) * w.direction;
  const glm::vec3 hi(f_.field.layout().dims - 1);
  if (!(p.x >= 0 && p.y >= 0 && p.z >= 0 && p.x <= hi.x && p.y <= hi.y && p.z <= hi.z)) return false;
  const float opacity = std::clamp(cut_.opacity, 0.0f, 1.0f);
  if (!(opacity > 0)) return false;
  out = {float(t), sampleBehind(t, w), glm::vec4(0, 0, 0, opacity), kPlaneCode};
  // only the owner holds the voxels there; the others need the hit only to
  // stop behind it when it is opaque
  if (owns(w, out.t)) out.rgba = glm::vec4(planeColour(p, ray.origin + t * ray.direction, out.t) * opacity, opacity);
  return true;
}

glm::vec3 FrameGeometry::planeColour(glm::vec3 p, const glm::dvec3& world, float t) const {
  const RenderField& field = f_.field;
  const Corners c = cornersAt(field.layout(), p);
  const float code = field.wide() ? sampleCodes(field.codes16(), c) : sampleCodes(field.codes8(), c);
  glm::vec3 colour = planeLut_[std::size_t(f_.lutBin(code))];
  const PlaneContours& k = cut_.contours;
  if (k.empty()) return colour;
  const glm::dvec3 rel = world - cut_.point;
  float value;
  glm::vec2 gradient;
  if (!sampleGrid(k, glm::vec2(float(glm::dot(rel, u_)), float(glm::dot(rel, v_))), value, gradient))
    return colour;
  // distance to each level in pixels, from the value's slope on the plane;
  // box-filtered coverage of a line `width` pixels wide
  const float slope = std::max(glm::length(gradient), 1e-20f), pixel = float(t * pixelAngle_);
  for (std::size_t i = 0; i < k.levels.size(); ++i) {
    float distance = std::abs(value - k.levels[i]) / slope / pixel;
    float coverage = std::clamp(0.5f * k.width + 0.5f - distance, 0.0f, 1.0f);
    glm::vec3 line = i < k.colors.size() ? k.colors[i] : glm::vec3(1);
    colour += (line - colour) * coverage;
  }
  return colour;
}

}  // namespace vol2
