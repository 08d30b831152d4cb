// Geometry in the volume (R4, R6): triangles composited by the ray casters at
// their true depth, a cut plane textured with the volume's values or clipping
// one side of it, the same in every pipeline shape and with adaptive
// sampling. Truth comes from geometry (analytic hits), the reference
// integrator and the voxels themselves.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "analytic_volumes.h"
#include "reference_integrator.h"
#include "test_support.h"
#include "vol2/vol2.h"

namespace vol2 {
namespace {

TriangleMesh oneTriangle(glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 colour, float opacity) {
  TriangleMesh m;
  m.name = "triangle";
  m.vertices = {a, b, c};
  m.triangles = {{0, 1, 2}};
  m.color = colour;
  m.opacity = opacity;
  return m;
}

constexpr double kNone = std::numeric_limits<double>::infinity();

double sphereFrontHit(const ref::PixelRay& r, glm::dvec3 centre, double radius) {
  glm::dvec3 oc = r.origin - centre;
  double b = glm::dot(oc, r.direction), c = glm::dot(oc, oc) - radius * radius, disc = b * b - c;
  if (disc < 0) return kNone;
  double t = -b - std::sqrt(disc);
  return t > 0 ? t : kNone;
}

double triangleHit(const ref::PixelRay& r, const TriangleMesh& m) {
  RenderOptions o;
  o.geometry.meshes = {m};
  o.material.specular = 0;
  auto hits = ref::triangleHits(o, ref::Lighting(Camera{}, o), r);
  return hits.empty() ? kNone : hits[0].t;
}

enum class Shows { Nothing, Triangle, Sphere };

Shows classify(const glm::vec4& px) {
  if (px.a < 0.5f) return Shows::Nothing;
  return px.g < 0.3f * px.r ? Shows::Triangle : Shows::Sphere;  // red triangle, white sphere
}

// An opaque red triangle through an opaque white isosurface sphere: in front
// of the sphere the triangle shows, behind it the sphere, and the curve where
// they meet lies where ray-sphere and ray-triangle distances say, within a
// pixel (a pixel may differ from the analytic class only next to a pixel of
// its own class). Direct renderer and pipeline with slabs alike.
TEST(Geometry, OpaqueTriangleHalfwayInsideASphere) {
  const double radius = 20;
  Volume v = test::sphereDistance({64, 64, 64}, radius);
  RenderOptions o;
  o.mode = "iso";
  o.width = o.height = 160;
  o.isos = {{0.0, {1, 1, 1}, 1}};
  o.material.specular = 0;
  TriangleMesh tri = oneTriangle({-40, -12, -34}, {38, 14, -18}, {4, -6, 40}, {1, 0, 0}, 1);
  o.geometry.meshes = {tri};
  const Camera cam = Camera::fit(v, 25, 15);

  std::vector<Shows> want(std::size_t(o.width) * o.height);
  int counts[3] = {0, 0, 0};
  for (int y = 0; y < o.height; ++y)
    for (int x = 0; x < o.width; ++x) {
      ref::PixelRay r = ref::imagePointRay(cam, x + 0.5, y + 0.5, o.width, o.height);
      double ts = sphereFrontHit(r, glm::dvec3(0), radius), tt = triangleHit(r, tri);
      Shows s = std::isinf(ts) && std::isinf(tt) ? Shows::Nothing : tt < ts ? Shows::Triangle : Shows::Sphere;
      want[std::size_t(y) * o.width + x] = s;
      ++counts[int(s)];
    }
  // the view must hold all three, and the triangle must cut the sphere
  ASSERT_GT(counts[int(Shows::Triangle)], 2000);
  ASSERT_GT(counts[int(Shows::Sphere)], 2000);

  auto check = [&](const Image& img, const std::string& what) {
    int wrong = 0, triangleInsideSphereDisc = 0;
    for (int y = 0; y < o.height; ++y)
      for (int x = 0; x < o.width; ++x) {
        Shows got = classify(img.at(x, y));
        ref::PixelRay r = ref::imagePointRay(cam, x + 0.5, y + 0.5, o.width, o.height);
        if (got == Shows::Triangle && !std::isinf(sphereFrontHit(r, glm::dvec3(0), radius))) ++triangleInsideSphereDisc;
        if (got == want[std::size_t(y) * o.width + x]) continue;
        bool near = false;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            int nx = std::clamp(x + dx, 0, o.width - 1), ny = std::clamp(y + dy, 0, o.height - 1);
            near = near || want[std::size_t(ny) * o.width + nx] == got;
          }
        if (!near) ++wrong;
      }
    EXPECT_EQ(wrong, 0) << what << ": pixels more than a pixel away from the analytic class";
    EXPECT_GT(triangleInsideSphereDisc, 100) << what << ": the triangle must show in front of part of the sphere";
  };
  check(Renderer(v).render(cam, o), "renderer");
  Pipeline pipeline(v, {3, 4, 2, Balance::Squares});
  check(pipeline.render(cam, o).image, "pipeline, 2 slabs");
}

// A translucent triangle in DVR composites at its depth inside a translucent
// blob: against the reference integrator (its own ray-triangle test and
// shading, samples 8 times denser), as the foundation's images are.
TEST(Geometry, TranslucentTriangleInDvrMatchesTheReference) {
  Volume v = test::gaussianBlob(48, VoxelType::Float32, 9.0, 1.0);
  RenderOptions o;
  o.mode = "dvr";
  o.width = o.height = 96;
  o.tf.colors = {{0, {0.2f, 0.4f, 1.0f}}, {1, {1.0f, 0.9f, 0.6f}}};
  o.tf.opacity = {{0.05, 0}, {1, 0.12f}};
  o.geometry.meshes = {oneTriangle({-30, 4, -25}, {28, -6, -20}, {0, 2, 32}, {0.1f, 1, 0.2f}, 0.45f)};
  const Camera cam = Camera::fit(v, 30, 20);
  Image got = Renderer(v).render(cam, o);
  Image want = ref::render(v, cam, o);
  EXPECT_GE(psnr(got, want), 40.0);
  // the triangle matters: without it the images differ far more
  RenderOptions bare = o;
  bare.geometry = {};
  EXPECT_LT(psnr(Renderer(v).render(cam, bare), want), psnr(got, want) - 10);
}

// A sphere of (around x down) latitude-longitude quads, two triangles each.
TriangleMesh uvSphere(glm::vec3 centre, float radius, int around, int down, glm::vec3 colour, float opacity) {
  TriangleMesh m;
  m.name = "sphere";
  for (int j = 0; j <= down; ++j)
    for (int i = 0; i < around; ++i) {
      const double th = M_PI * j / down, ph = 2 * M_PI * i / around;
      m.vertices.push_back(centre + radius * glm::vec3(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph),
                                                       std::cos(th)));
    }
  for (int j = 0; j < down; ++j)
    for (int i = 0; i < around; ++i) {
      const unsigned a = unsigned(j * around + i), b = unsigned(j * around + (i + 1) % around);
      if (j > 0) m.triangles.push_back({a, b, b + unsigned(around)});  // the poles' rows are points
      if (j + 1 < down) m.triangles.push_back({a, b + unsigned(around), a + unsigned(around)});
    }
  m.color = colour, m.opacity = opacity;
  return m;
}

// A translucent sphere of small triangles (each ray meets two, front and
// back), a large triangle across the image and one reaching behind the eye,
// over an empty volume: each pixel is the brute-force composite of every
// triangle its ray meets (the reference integrator tests them all), though a
// ray tests only the triangles of its screen tile and those tested
// everywhere. Only pixels whose ray grazes an edge may differ. The renderer
// and the pipeline with two slabs alike.
TEST(Geometry, EachRayMeetsTheTrianglesABruteForceTestFinds) {
  Volume v = Volume::allocate({40, 40, 40}, VoxelType::UInt8);  // zeros: only the triangles show
  RenderOptions o;
  o.mode = "dvr";
  o.width = 150, o.height = 130;
  o.tf = TransferFunction::preset("default", 0, 255);
  const Camera cam = Camera::fit(v, 30, 20);
  const glm::vec3 eye(cam.position), behind = eye + 30.0f * glm::vec3(glm::normalize(cam.position - cam.focalPoint));
  o.geometry.meshes = {uvSphere({0, 0, 0}, 14, 48, 32, {0.2f, 0.8f, 1.0f}, 0.5f),
                       oneTriangle({-60, -50, -6}, {55, -40, 4}, {0, 60, 0}, {1, 0.3f, 0.2f}, 0.3f),
                       oneTriangle(behind, {10, -30, 10}, {-20, 25, -5}, {0.9f, 0.9f, 0.1f}, 0.4f)};
  ASSERT_GT(o.geometry.meshes[0].triangles.size(), 2900u);
  const Image want = ref::render(v, cam, o);
  RenderOptions bare = o;
  bare.geometry = {};
  Pipeline p(v, {2, 2, 2, Balance::Squares});
  for (const Image& got : {Renderer(v).render(cam, o), p.render(cam, o).image}) {
    int off = 0;
    for (std::size_t i = 0; i < got.rgba.size(); ++i)
      off += glm::length(got.rgba[i] - want.rgba[i]) > 2.0f / 255;
    EXPECT_LE(off, int(got.rgba.size()) / 500) << "pixels unlike the brute-force composite";
  }
  EXPECT_LT(psnr(Renderer(v).render(cam, bare), want), 20) << "the triangles matter";
}

// A translucent blob and a translucent sphere of 2320 triangles inside it, in dvr.
struct SphereInBlob {
  Volume v = test::gaussianBlob(32, VoxelType::UInt8, 7.0, 1.0);
  RenderOptions o = [] {
    RenderOptions o;
    o.mode = "dvr";
    o.width = o.height = 64;
    o.tf = TransferFunction::preset("default", 0, 255);
    return o;
  }();
  Camera cam = Camera::fit(v, 30, 20);
  TriangleMesh a = uvSphere({0, 0, 0}, 9, 40, 30, {1, 0.2f, 0.2f}, 0.5f);
};

// The pipeline sends a mesh to the casters when it changes, not with every
// frame: frames with a mesh, the same again (fewer bytes by at least the
// mesh), another, none, and the second again each give the renderer's image
// of their own meshes.
TEST(Geometry, MeshesTravelOnlyWhenTheyChange) {
  SphereInBlob scene;
  const Volume& v = scene.v;
  RenderOptions& o = scene.o;
  const Camera& cam = scene.cam;
  const TriangleMesh& a = scene.a;
  const TriangleMesh b = uvSphere({4, -3, 2}, 6, 40, 30, {0.2f, 1, 0.2f}, 0.7f);
  const std::size_t meshBytes = a.triangles.size() * sizeof(glm::uvec3) + a.vertices.size() * sizeof(glm::vec3);
  Pipeline p(v, {2, 2, 2, Balance::Squares});
  std::vector<std::size_t> bytes;
  for (const std::vector<TriangleMesh>& meshes : std::vector<std::vector<TriangleMesh>>{{a}, {a}, {b}, {}, {b}}) {
    o.geometry.meshes = meshes;
    FrameResult f = p.render(cam, o);
    EXPECT_LE(ref::maxChannelDifference(f.image, Renderer(v).render(cam, o)), 1.0 / 255) << bytes.size();
    bytes.push_back(f.stats.bytesSent);
  }
  EXPECT_LE(bytes[1] + meshBytes, bytes[0]) << "the same mesh again is not sent again";
  EXPECT_LE(bytes[4] + meshBytes / 2, bytes[2]) << "nor is the one the casters kept through a frame without";
}

// A renderer makes a mesh's faces once and keeps them while the meshes stay:
// frame after frame of other meshes, or of the same ones in another colour or
// opacity, each image is the one a fresh renderer makes of its own meshes.
TEST(Geometry, ARendererDrawsTheMeshesOfEachFrame) {
  SphereInBlob scene;
  const Volume& v = scene.v;
  RenderOptions& o = scene.o;
  const TriangleMesh& a = scene.a;
  TriangleMesh moved = a, recoloured = a, clearer = a;
  for (glm::vec3& p : moved.vertices) p += glm::vec3(3, -2, 1);
  recoloured.color = {0.2f, 0.3f, 1};
  clearer.opacity = 0.2f;
  const Renderer kept(v);
  for (const TriangleMesh& m : {a, a, moved, recoloured, clearer, a}) {
    o.geometry.meshes = {m};
    const Image got = kept.render(scene.cam, o), want = Renderer(v).render(scene.cam, o);
    EXPECT_EQ(ref::maxChannelDifference(got, want), 0.0);
  }
}

// The cut plane drawn in place, opaque, over a transparent volume: each
// pixel's grey is the volume's trilinear value (from the voxels, here) at
// the point where that pixel's ray meets the plane, through the grey map.
TEST(Geometry, CutPlaneTextureIsTheTrilinearValueUnderEachPixel) {
  Volume v = test::sampleFunction({40, 44, 36}, VoxelType::Float32, [](glm::dvec3 p) {
    return 100 + 60 * std::sin(0.21 * p.x) * std::cos(0.17 * p.y) + 2.0 * p.z;
  });
  auto [lo, hi] = v.range();
  RenderOptions o;
  o.mode = "dvr";
  o.width = o.height = 120;
  o.tf.opacity = {{lo, 0}, {hi, 0}};  // the volume itself shows nothing
  o.tf.colors = {{lo, {1, 1, 1}}, {hi, {1, 1, 1}}};
  CutPlane& cut = o.geometry.cut;
  cut.enabled = true;
  cut.point = {2, -1, 3};
  cut.normal = {0.3, -0.8, 0.5};
  const Camera cam = Camera::fit(v, 20, 25);
  Image img = Renderer(v).render(cam, o);

  const glm::dmat4 toIndex = v.worldToIndex();
  const glm::dvec3 n = glm::normalize(cut.normal);
  int checked = 0;
  double worst = 0;
  for (int y = 0; y < o.height; ++y)
    for (int x = 0; x < o.width; ++x) {
      ref::PixelRay r = ref::imagePointRay(cam, x + 0.5, y + 0.5, o.width, o.height);
      double t = glm::dot(n, cut.point - r.origin) / glm::dot(n, r.direction);
      glm::dvec3 p = glm::dvec3(toIndex * glm::dvec4(r.origin + t * r.direction, 1));
      // well inside the box: a pixel at its edge may be half plane, half not
      bool inside = true;
      for (int a = 0; a < 3; ++a) inside = inside && p[a] > 0.5 && p[a] < v.dims[a] - 1.5;
      if (!inside) continue;
      glm::ivec3 i = glm::ivec3(p);
      glm::dvec3 f = p - glm::dvec3(i);
      double value = 0;
      for (int c = 0; c < 8; ++c) {
        glm::ivec3 q = i + glm::ivec3(c & 1, (c >> 1) & 1, (c >> 2) & 1);
        double w = ((c & 1) ? f.x : 1 - f.x) * ((c & 2) ? f.y : 1 - f.y) * ((c & 4) ? f.z : 1 - f.z);
        value += w * v.voxels<float>()[v.index(q.x, q.y, q.z)];
      }
      double grey = (value - lo) / (hi - lo);
      worst = std::max(worst, std::abs(double(img.at(x, y).r) - grey));
      EXPECT_NEAR(img.at(x, y).a, 1.0, 1e-6);
      ++checked;
    }
  EXPECT_GT(checked, 3000);
  // 16-bit codes and a 4096-entry colour table: within a table step or two
  EXPECT_LT(worst, 2.5 / 4096 + 1e-4) << "largest difference from the trilinear value";
}

// Isocontours of a second volume on the plane: a ramp along x (a "dose" on
// its own grid, coarser and shifted) crossing level L draws a line where the
// plane point has x = L, about `width` pixels wide, and nowhere else.
TEST(Geometry, ContoursOfASecondVolumeLieWhereItCrossesTheLevel) {
  Volume v = test::sampleFunction({40, 40, 40}, VoxelType::UInt8, [](glm::dvec3) { return 100.0; });
  Volume dose = test::sampleFunction({15, 16, 14}, VoxelType::Float32, [](glm::dvec3 p) { return p.x; },
                                     {3, 3, 3}, glm::dmat3(1.0), {1, -2, 0.5});
  RenderOptions o;
  o.mode = "dvr";
  o.width = o.height = 128;
  o.tf.opacity = {{0, 0}, {255, 0}};
  CutPlane& cut = o.geometry.cut;
  cut.enabled = true;
  cut.point = {0, 0, 0};
  cut.normal = {0.2, -1, 0.3};
  cut.colormap.colors = {{0, {0, 0, 0}}, {255, {0, 0, 0}}};  // black plane
  cut.contours = sampleContours(dose, cut, v, {-6.0f, 7.0f});
  cut.contours.colors = {{1, 1, 1}, {1, 1, 1}};
  cut.contours.width = 2;
  const Camera cam = Camera::fit(v, 10, 20);
  Image img = Renderer(v).render(cam, o);
  int onLine = 0, lit = 0, strayLit = 0;
  double litOnLine = 0;
  const double pixel = 2 * std::tan(glm::radians(cam.viewAngle / 2)) / o.height;
  for (int y = 0; y < o.height; ++y)
    for (int x = 0; x < o.width; ++x) {
      ref::PixelRay r = ref::imagePointRay(cam, x + 0.5, y + 0.5, o.width, o.height);
      glm::dvec3 n = glm::normalize(cut.normal);
      double t = glm::dot(n, cut.point - r.origin) / glm::dot(n, r.direction);
      glm::dvec3 p = r.origin + t * r.direction;
      if (glm::any(glm::greaterThan(glm::abs(p), glm::dvec3(18)))) continue;  // well inside both volumes
      // distance to the nearest level in pixels, along the plane's x slope
      glm::dvec3 xOnPlane = glm::dvec3(1, 0, 0) - n.x * n;
      double slope = glm::length(xOnPlane);
      double d = std::min(std::abs(p.x + 6), std::abs(p.x - 7)) / slope / (t * pixel);
      float g = img.at(x, y).g;
      if (g > 0.5f) ++lit;
      if (d < 0.5) ++onLine, litOnLine += g;
      if (d > 2.5 && g > 0.02f) ++strayLit;
    }
  EXPECT_GT(onLine, 60);
  EXPECT_GT(litOnLine / onLine, 0.8) << "pixels on the contour are drawn";
  EXPECT_EQ(strayLit, 0) << "nothing is drawn away from the contours";
  EXPECT_GT(lit, onLine);  // two pixels wide
}

// Bumps of radius 9 about x = -+13 (either or both): nothing within 4 of x = 0.
Volume twoBlobs(bool left, bool right) {
  return test::sampleFunction({48, 40, 40}, VoxelType::Float32, [=](glm::dvec3 p) {
    auto g = [&](double cx) {
      double r2 = ((p.x - cx) * (p.x - cx) + p.y * p.y + p.z * p.z) / 81.0;
      return r2 < 1 ? (1 - r2) * (1 - r2) : 0.0;
    };
    return (left ? g(-13) : 0.0) + (right ? g(13) : 0.0);
  });
}

// Clipping removes exactly one side: with two blobs, one on each side of the
// plane and apart from it, clipping shows what the volume with the removed
// side's blob erased shows; the opposite normal keeps the other one. In each
// mode with a packet kernel (the clipped rays hit nothing, so go through it);
// in mip a ray with every sample clipped away is empty, not black: its colour only.
TEST(Geometry, ClippingRemovesExactlyOneSide) {
  const Volume both = twoBlobs(true, true);
  for (const char* mode : {"dvr-shaded", "dvr", "mip"}) {
    RenderOptions o;
    o.mode = mode;
    o.width = o.height = 100;
    o.tf.colors = {{0, {1, 0.8f, 0.5f}}, {1, {1, 1, 1}}};
    if (o.mode == "mip") o.tf.colors = {{0, {0, 0, 0}}, {1, {1, 1, 1}}};
    o.tf.opacity = {{0.02, 0}, {1, 0.5f}};
    o.geometry.cut.enabled = true;
    o.geometry.cut.clip = true;
    o.geometry.cut.textured = false;
    o.geometry.cut.point = {0, 0, 0};
    o.geometry.cut.normal = {1, 0.05, 0};  // removes x > 0 (the right blob)
    const int channels = o.mode == "mip" ? 3 : 4;
    const Camera cam = Camera::fit(both, 10, 30);
    RenderOptions unclipped = o;
    unclipped.geometry = {};
    Image clipped = Renderer(both).render(cam, o);
    Image leftOnly = Renderer(twoBlobs(true, false)).render(cam, unclipped);
    Image bothImage = Renderer(both).render(cam, unclipped);
    EXPECT_LT(ref::maxChannelDifference(clipped, leftOnly, channels), 2.0 / 255) << mode;
    EXPECT_LT(psnr(clipped, bothImage), 30) << mode << ": the right blob must be gone";
    o.geometry.cut.normal = -o.geometry.cut.normal;
    EXPECT_LT(ref::maxChannelDifference(Renderer(both).render(cam, o),
                                        Renderer(twoBlobs(false, true)).render(cam, unclipped), channels),
              2.0 / 255)
        << mode;
  }
}

// A clipping plane seen edge on: the image's middle column of rays runs
// along it a hair's breadth away (it meets them a billion voxels off, behind
// the eye), and the frame still ends, the right blob removed as by any plane
// between the blobs.
TEST(Geometry, AClipPlaneAlongTheRaysCutsThemAtOnce) {
  RenderOptions o;
  o.mode = "dvr";
  o.width = 101, o.height = 81;  // odd: the middle column's rays have no x component at all
  o.tf.colors = {{0, {1, 0.8f, 0.5f}}, {1, {1, 1, 1}}};
  o.tf.opacity = {{0.02, 0}, {1, 0.5f}};
  o.geometry.cut.enabled = true;
  o.geometry.cut.clip = true;
  o.geometry.cut.textured = false;
  o.geometry.cut.point = {-3, 0, 0};
  o.geometry.cut.normal = {1, 1e-9, 0};
  Camera cam;
  cam.position = {0, -150, 0}, cam.focalPoint = {0, 0, 0}, cam.viewUp = {0, 0, 1}, cam.viewAngle = 30;
  RenderOptions unclipped = o;
  unclipped.geometry = {};
  const Image leftOnly = Renderer(twoBlobs(true, false)).render(cam, unclipped);
  EXPECT_LT(ref::maxChannelDifference(Renderer(twoBlobs(true, true)).render(cam, o), leftOnly), 2.0 / 255);
}

// Partition invariance with geometry: opaque and translucent triangles, a
// clipping plane with its textured face, in every slab count, caster count
// and balance mode, give the image of the renderer alone (the pipeline's
// bound, 1/255).
class GeometryPartitionInvariance : public ::testing::TestWithParam<std::string> {};

TEST_P(GeometryPartitionInvariance, EveryShapeMakesTheRendererImage) {
  Volume v = test::sampleFunction({34, 30, 38}, VoxelType::UInt8, [](glm::dvec3 p) {
    double r = glm::length(p) / 16;
    return 255 * std::clamp(0.5 + 0.5 * std::cos(6 * r) * std::exp(-1.5 * r) + 0.01 * p.x, 0.0, 1.0);
  });
  RenderOptions o;
  o.mode = GetParam();
  o.width = 80, o.height = 72;
  o.tf = TransferFunction::preset(o.mode == "mip" ? "grey" : "default", 0, 255);
  o.isos = {{140, {1, 0.6f, 0.4f}, 0.5f}, {190, {1, 1, 1}, 1}};
  o.earlyTermination = false;
  o.geometry.meshes = {oneTriangle({-20, -3, -22}, {18, 4, -15}, {2, -2, 24}, {0.9f, 0.2f, 0.1f}, 1),
                       oneTriangle({-25, 8, 10}, {25, -9, 14}, {-3, 5, -25}, {0.2f, 0.9f, 0.3f}, 0.4f)};
  o.geometry.cut.enabled = true;
  o.geometry.cut.clip = true;
  o.geometry.cut.point = {0, 0, 4};
  o.geometry.cut.normal = {0.2, -0.5, 0.8};
  o.geometry.cut.opacity = 0.7f;
  const Camera cam = Camera::fit(v, 30, 35);
  Image reference = Renderer(v).render(cam, o);
  for (int slabs : {1, 2, 4})
    for (int casters : {1, 3})
      for (Balance balance : {Balance::Rows, Balance::Squares}) {
        Pipeline pipeline(v, {casters, 3, slabs, balance});
        Image got = pipeline.render(cam, o).image;
        EXPECT_LE(ref::maxChannelDifference(got, reference), 1.0 / 255)
            << o.mode << " slabs " << slabs << " casters " << casters
            << (balance == Balance::Rows ? " rows" : " squares");
      }
}

INSTANTIATE_TEST_SUITE_P(Modes, GeometryPartitionInvariance, ::testing::Values("dvr", "dvr-shaded", "mip", "iso"),
                         [](const auto& info) { return test::testName(info.param); });

// Adaptive sampling: a triangle edge inside a square forces refinement as an
// isosurface edge does, whatever the threshold, so the edge is as sharp as in
// the full-resolution image; with the surface codes off the coarse lattice
// alone decides, and squares the edge crosses between coarse samples stay coarse.
TEST(Geometry, TriangleEdgeTriggersAdaptiveRefinement) {
  Volume v = Volume::allocate({32, 32, 32}, VoxelType::UInt8);  // empty: only the triangle shows
  test::centreAt(v, {0, 0, 0});
  RenderOptions o;
  o.mode = "dvr";
  o.width = o.height = 128;
  o.tf = TransferFunction::preset("default", 0, 255);
  o.material.specular = 0;  // colour within [0, 1]: the threshold of 1 never refines
  o.geometry.meshes = {oneTriangle({-14, 0, -12}, {15, 0, -9}, {-1, 0, 14}, {1, 1, 1}, 1)};
  const Camera cam = Camera::fit(v);
  Pipeline pipeline(v, {2, 2, 1, Balance::Squares});
  Image full = pipeline.render(cam, o, 1).image;
  FrameRequest adaptive;
  adaptive.adaptive = "full";
  adaptive.adaptiveFrom = 16;
  adaptive.threshold = 1;  // values alone never refine
  FrameResult withCodes = pipeline.render(cam, o, adaptive);
  adaptive.surfaceCodes = false;
  FrameResult withoutCodes = pipeline.render(cam, o, adaptive);
  EXPECT_GT(withCodes.stats.render.rays, 2 * withoutCodes.stats.render.rays);
  EXPECT_GT(psnr(withCodes.image, full), psnr(withoutCodes.image, full) + 6);
  EXPECT_GT(psnr(withCodes.image, full), 30.0);
  // with slabs the compositors refine on the composited samples: the same
  // positions, hence the same image and rays per slab
  Pipeline slabs(v, {2, 3, 2, Balance::Squares});
  adaptive.surfaceCodes = true;
  FrameResult twoSlabs = slabs.render(cam, o, adaptive);
  EXPECT_LE(ref::maxChannelDifference(twoSlabs.image, withCodes.image), 1.0 / 255);
  EXPECT_EQ(twoSlabs.stats.render.rays, 2 * withCodes.stats.render.rays);
}

}  // namespace
}  // namespace vol2
