// Wireframe lines (paper §5, Fig. 3): checked against the geometry of the
// lines, the camera and an analytic sphere, not against another rendering:
// hidden behind an opaque isosurface and shown in empty space, antialiased
// with the coverage of their width, Z-buffered against each other, clipped
// at the eye, and the same through the pipeline as from the renderer.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "analytic_volumes.h"
#include "render/line_drawing.h"
#include "vol2/pipeline.h"
#include "vol2/renderer.h"

namespace vol2 {
namespace {

LineSet segmentSet(glm::dvec3 a, glm::dvec3 b, glm::vec3 color, float width) {
  LineSet s;
  s.points = {glm::vec3(a), glm::vec3(b)};
  s.segments = {{0, 1}};
  s.color = color;
  s.width = width;
  return s;
}

// Looking along +y from `eye`, z up.
Camera lookingAlongY(glm::dvec3 eye) {
  Camera c;
  c.position = eye;
  c.focalPoint = eye + glm::dvec3(0, 1, 0);
  c.viewUp = {0, 0, 1};
  return c;
}

struct PixelPos {
  int x, y;
  bool inside(const Image& img) const { return x >= 0 && y >= 0 && x < img.width && y < img.height; }
};
PixelPos pixelOf(const Camera& c, glm::dvec3 p, const Image& img) {
  glm::dvec3 q = c.project(p, img.width, img.height);
  return {int(std::floor(q.x)), int(std::floor(q.y))};
}

// Distance from pixel (x, y)'s centre to the screen segment p0-p1, and the
// position of its foot along the segment (pixels from p0).
struct ScreenDistance {
  double across, along, length;
};
ScreenDistance screenDistance(glm::dvec2 p0, glm::dvec2 p1, int x, int y) {
  glm::dvec2 d = p1 - p0, c = glm::dvec2(x + 0.5, y + 0.5) - p0;
  double length = glm::length(d);
  glm::dvec2 u = d / length;
  return {std::abs(u.x * c.y - u.y * c.x), glm::dot(c, u), length};
}

RenderOptions isoSphereOptions(int size) {
  RenderOptions o;
  o.mode = "iso";
  o.width = o.height = size;
  o.isos = {IsoSurface{0.0, {1, 1, 1}, 1.0f}};
  return o;
}

// The sphere as an opaque isosurface, and in direct rendering as a solid
// whose opacity reaches 0.5 within half a unit of its surface.
RenderOptions opaqueSphereOptions(const std::string& mode, int size) {
  RenderOptions o = isoSphereOptions(size);
  o.mode = mode;
  o.tf.colors = {{-1, {1, 1, 1}}, {1, {1, 1, 1}}};
  o.tf.opacity = {{-0.1, 0}, {0, 0}, {0.25, 1}, {20, 1}};
  return o;
}

class LinesBehindASphere : public ::testing::TestWithParam<std::string> {};

TEST_P(LinesBehindASphere, HiddenWhereTheSphereIsInFrontAndShownInEmptySpace) {
  const double R = 12;
  Volume v = test::sphereDistance({48, 48, 48}, R);
  Camera cam = Camera::fit(v);
  RenderOptions o = opaqueSphereOptions(GetParam(), 160);
  Renderer renderer(v);
  const Image plain = renderer.render(cam, o);
  // behind the sphere (y = 16) and in front of it (y = -16), both crossing it on screen
  const glm::vec3 green(0, 1, 0), red(1, 0, 0);
  const glm::dvec3 backA(-22, 16, 4), backB(22, 16, 4), frontA(-22, -16, -4), frontB(22, -16, -4);
  o.geometry.lines = {segmentSet(backA, backB, green, 2), segmentSet(frontA, frontB, red, 2)};
  const Image img = renderer.render(cam, o);

  // hidden where the ray from the eye to the line's point meets the sphere first
  auto sphereInFront = [&](glm::dvec3 p, double margin) -> int {  // 1 yes, 0 no, -1 too close to tell
    glm::dvec3 dir = glm::normalize(p - cam.position);
    double s = glm::dot(-cam.position, dir);
    double b = glm::length(-cam.position - s * dir);
    if (b > R + margin) return 0;
    if (b < R - margin && s - std::sqrt(R * R - b * b) < glm::length(p - cam.position)) return 1;
    return -1;
  };
  int hidden = 0, shown = 0, overSphere = 0;
  for (int k = 0; k <= 400; ++k) {
    const double t = k / 400.0;
    glm::dvec3 back = backA + t * (backB - backA), front = frontA + t * (frontB - frontA);
    PixelPos pb = pixelOf(cam, back, img), pf = pixelOf(cam, front, img);
    ASSERT_TRUE(pb.inside(img) && pf.inside(img));
    const glm::vec4 got = img.at(pb.x, pb.y), before = plain.at(pb.x, pb.y);
    int inFront = sphereInFront(back, 2.0);
    if (inFront == 1) {
      ++hidden;
      EXPECT_EQ(got, before) << "the back line shows through the sphere at t=" << t;
    } else if (inFront == 0) {
      ++shown;
      EXPECT_GT(got.g, 0.95f) << "the back line is missing in empty space at t=" << t;
      EXPECT_LT(got.r, 0.05f);
    }
    // the front line is in front of everything
    const glm::vec4 f = img.at(pf.x, pf.y);
    EXPECT_GT(f.r, 0.95f) << "t=" << t;
    EXPECT_LT(f.g + f.b, 0.05f) << "t=" << t;
    if (plain.at(pf.x, pf.y).a > 0.99f) ++overSphere;
  }
  std::printf("back line: %d samples hidden, %d shown; front line over the sphere at %d\n", hidden, shown,
              overSphere);
  EXPECT_GT(hidden, 100);
  EXPECT_GT(shown, 60);
  EXPECT_GT(overSphere, 100);
}

INSTANTIATE_TEST_SUITE_P(Modes, LinesBehindASphere, ::testing::Values("iso", "dvr", "dvr-shaded"),
                         [](const auto& info) {
                           std::string name = info.param;
                           for (char& c : name)
                             if (c == '-') c = '_';
                           return name;
                         });

TEST(Lines, CoverageIsAntialiasedAndSumsToTheWidth) {
  const Camera cam = lookingAlongY({0, -10, 0});
  for (float width : {0.75f, 1.5f, 3.0f})
    for (double degrees : {0.0, 17.0, 45.0, 73.0, 90.0}) {
      SCOPED_TRACE("width " + std::to_string(width) + ", " + std::to_string(degrees) + " degrees");
      Image img(200, 160);
      const double a = glm::radians(degrees);
      const glm::dvec3 e(2 * std::cos(a), 0, 2 * std::sin(a));
      drawLines(img, cam, {segmentSet(-e, e, {1, 1, 1}, width)});
      glm::dvec3 q0 = cam.project(-e, img.width, img.height), q1 = cam.project(e, img.width, img.height);
      const glm::dvec2 p0(q0.x, q0.y), p1(q1.x, q1.y);
      const double length = glm::length(p1 - p0);
      double middle = 0;  // coverage whose pixel centres lie over the middle 60% of the segment
      int partial = 0, stray = 0;
      for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
          const float alpha = img.at(x, y).a;
          ScreenDistance d = screenDistance(p0, p1, x, y);
          if (d.along > 0.2 * d.length && d.along < 0.8 * d.length) middle += alpha;
          if (alpha > 0.02f && alpha < 0.98f) ++partial;
          const double off = std::max({d.across, -d.along, d.along - d.length});
          if (alpha > 0 && off > width / 2 + 1) ++stray;
          ASSERT_LE(alpha, 1.0f);
        }
      const double perLength = middle / (0.6 * length);
      EXPECT_NEAR(perLength, width, 0.1 * width);
      EXPECT_GT(partial, length / 2) << "no antialiased edge";
      EXPECT_EQ(stray, 0) << "coverage away from the segment";
    }
}

TEST(Lines, TheNearerOfTwoCrossingLinesWins) {
  const Camera cam = lookingAlongY({0, -10, 0});
  const glm::vec3 red(1, 0, 0), blue(0, 0, 1);
  // red across at distance 8, blue upright at 12: they cross at the image centre
  LineSet nearLine = segmentSet({-2, -2, 0}, {2, -2, 0}, red, 3);
  LineSet farLine = segmentSet({0, 2, -3}, {0, 2, 3}, blue, 3);
  for (bool nearFirst : {true, false}) {
    SCOPED_TRACE(nearFirst ? "near line drawn first" : "far line drawn first");
    Image img(200, 160);
    drawLines(img, cam, nearFirst ? std::vector{nearLine, farLine} : std::vector{farLine, nearLine});
    for (int y = 79; y <= 80; ++y)
      for (int x = 99; x <= 100; ++x) {
        EXPECT_GT(img.at(x, y).r, 0.95f) << x << "," << y;
        EXPECT_LT(img.at(x, y).b, 0.05f) << x << "," << y;
      }
    // each shows alone away from the crossing
    PixelPos up = pixelOf(cam, {0, 2, 1.5}, img), side = pixelOf(cam, {1, -2, 0}, img);
    EXPECT_GT(img.at(up.x, up.y).b, 0.95f);
    EXPECT_GT(img.at(side.x, side.y).r, 0.95f);
  }
  // a surface at distance 10, between them, hides the far one and shows the near one
  Image img(200, 160);
  for (std::size_t i = 0; i < img.rgba.size(); ++i) img.rgba[i] = {0.5f, 0.5f, 0.5f, 1}, img.depth[i] = 10;
  drawLines(img, cam, {farLine, nearLine});
  PixelPos up = pixelOf(cam, {0, 2, 1.5}, img), side = pixelOf(cam, {1, -2, 0}, img);
  EXPECT_EQ(img.at(up.x, up.y), glm::vec4(0.5f, 0.5f, 0.5f, 1));
  EXPECT_GT(img.at(side.x, side.y).r, 0.95f);
  EXPECT_LT(img.depth[std::size_t(side.y) * img.width + side.x], 10) << "the line's depth is not recorded";
}

// A segment receding from 2 to 50 units behind a surface 10 units from the
// eye everywhere: it must end on screen where its point is 10 units away,
// which screen-linear depth would put many pixels off.
TEST(Lines, DepthAlongASegmentIsPerspectiveCorrect) {
  const Camera cam = lookingAlongY({0, 0, 0});
  const glm::dvec3 a(-0.4, 2, -0.25), b(3, 50, 2);
  Image img(200, 160);
  const glm::vec4 grey(0.5f, 0.5f, 0.5f, 1);
  for (std::size_t i = 0; i < img.rgba.size(); ++i) img.rgba[i] = grey, img.depth[i] = 10;
  drawLines(img, cam, {segmentSet(a, b, {1, 0, 0}, 2)});
  int shown = 0, hidden = 0;
  for (int k = 0; k <= 2000; ++k) {
    const glm::dvec3 p = a + (k / 2000.0) * (b - a);
    const double distance = glm::length(p - cam.position);
    PixelPos px = pixelOf(cam, p, img);
    ASSERT_TRUE(px.inside(img));
    const glm::vec4 c = img.at(px.x, px.y);
    if (distance < 9.5) {
      ++shown;
      EXPECT_GT(c.r, 0.7f) << "distance " << distance;
    } else if (distance > 10.5) {
      ++hidden;
      EXPECT_EQ(c, grey) << "distance " << distance;
    }
  }
  EXPECT_GT(shown, 200);
  EXPECT_GT(hidden, 200);
}

TEST(Lines, ASegmentCrossingBehindTheEyeDrawsOnlyItsVisiblePart) {
  const Camera cam = lookingAlongY({0, 0, 0});
  const glm::dvec3 a(0.3, 4, 0.2), b(-0.6, -4, -0.4);  // in front of the eye for t < 0.5
  Image img(200, 160);
  const float width = 2;
  drawLines(img, cam, {segmentSet(a, b, {1, 1, 1}, width)});
  // the visible part projects onto the half-line from a's image away through
  // the image of a point nearer the eye plane
  glm::dvec3 q0 = cam.project(a, img.width, img.height), q1 = cam.project(a + 0.25 * (b - a), img.width, img.height);
  const glm::dvec2 p0(q0.x, q0.y), p1(q1.x, q1.y);
  int lit = 0, stray = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const glm::vec4 c = img.at(x, y);
      ASSERT_TRUE(std::isfinite(c.r) && std::isfinite(c.a));
      if (c.a == 0) continue;
      ++lit;
      ScreenDistance d = screenDistance(p0, p1, x, y);
      if (d.across > width / 2 + 1 || d.along < -width / 2 - 1) ++stray;
    }
  EXPECT_EQ(stray, 0) << "pixels lit off the visible part";
  // every point of the visible part that lands in the image is drawn
  int checked = 0;
  for (double t = 0; t < 0.5; t += 0.002) {
    glm::dvec3 p = a + t * (b - a);
    PixelPos px = pixelOf(cam, p, img);
    if (!px.inside(img)) continue;
    ++checked;
    EXPECT_GT(img.at(px.x, px.y).a, 0.5f) << "t=" << t;
  }
  EXPECT_GT(checked, 50);
  EXPECT_GT(lit, 100);

  // wholly behind: nothing; through the eye itself: a dot where the front part projects
  Image behind(200, 160), through(200, 160);
  drawLines(behind, cam, {segmentSet({0.3, -1, 0.2}, {-0.6, -4, 0.4}, {1, 1, 1}, width)});
  drawLines(through, cam, {segmentSet({0, 4, 0}, {0, -4, 0}, {1, 1, 1}, width)});
  int behindLit = 0, throughStray = 0;
  for (int y = 0; y < 160; ++y)
    for (int x = 0; x < 200; ++x) {
      behindLit += behind.at(x, y).a > 0;
      if (through.at(x, y).a > 0 && std::max(std::abs(x + 0.5 - 100), std::abs(y + 0.5 - 80)) > width / 2 + 1)
        ++throughStray;
    }
  EXPECT_EQ(behindLit, 0);
  EXPECT_EQ(throughStray, 0);
  EXPECT_GT(through.at(100, 80).a, 0.5f);
}

TEST(Lines, ThePipelineDrawsTheSameLinesAsTheRenderer) {
  Volume v = test::sphereDistance({40, 36, 44}, 11, {1, 1.1, 0.9});
  Camera cam = Camera::fit(v, 30, 20);
  RenderOptions o = isoSphereOptions(144);
  o.height = 112;
  LineSet diagonal = segmentSet({-25, -20, -18}, {22, 25, 20}, {0.2f, 0.9f, 0.3f}, 1.2f);
  o.geometry.lines = {volumeOutline(v), diagonal};
  RenderOptions without = o;
  without.geometry.lines.clear();
  Renderer renderer(v);
  const Image direct = renderer.render(cam, o), plain = renderer.render(cam, without);
  int changed = 0;
  for (std::size_t i = 0; i < direct.rgba.size(); ++i) changed += direct.rgba[i] != plain.rgba[i];
  EXPECT_GT(changed, 300) << "the lines did not show";
  for (Balance balance : {Balance::Squares, Balance::Rows}) {
    PipelineShape shape;
    shape.casters = 3, shape.compositors = 3, shape.balance = balance;
    Pipeline pipeline(v, shape);
    const Image piped = pipeline.render(cam, o).image;
    ASSERT_EQ(piped.rgba.size(), direct.rgba.size());
    float worst = 0;
    for (std::size_t i = 0; i < piped.rgba.size(); ++i) {
      glm::vec4 d = glm::abs(piped.rgba[i] - direct.rgba[i]);
      worst = std::max({worst, d.r, d.g, d.b, d.a});
    }
    EXPECT_LE(worst, 1e-6f);
  }
  // with a sample every 4 pixels the lines are still drawn at display
  // resolution: the same as above wherever the volume is empty nearby
  Pipeline pipeline(v, PipelineShape{});
  const Image coarse = pipeline.render(cam, o, 4).image;
  int compared = 0, lit = 0, differ = 0;
  for (int y = 0; y < o.height; ++y)
    for (int x = 0; x < o.width; ++x) {
      bool empty = true;
      for (int dy = -8; dy <= 8 && empty; ++dy)
        for (int dx = -8; dx <= 8 && empty; ++dx) {
          int nx = std::clamp(x + dx, 0, o.width - 1), ny = std::clamp(y + dy, 0, o.height - 1);
          empty = plain.at(nx, ny).a == 0;
        }
      if (!empty) continue;
      ++compared;
      lit += direct.at(x, y).a > 0;
      differ += glm::any(glm::greaterThan(glm::abs(coarse.at(x, y) - direct.at(x, y)), glm::vec4(1e-6f)));
    }
  EXPECT_GT(lit, 200) << "of " << compared << " pixels away from the sphere";
  EXPECT_EQ(differ, 0);
}

}  // namespace
}  // namespace vol2
