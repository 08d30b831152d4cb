// Maximum intensity projection against what geometry predicts: a linear ramp,
// whose maximum along each ray is where the ray enters or leaves the volume's
// box, and a single bright voxel, whose trilinear footprint is known.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "analytic_volumes.h"
#include "reference_integrator.h"
#include "vol2/camera.h"
#include "vol2/renderer.h"

namespace vol2 {
namespace {

// The part [t0, t1] (t0 >= 0) of a world ray inside the index box
// [0, dims-1], computed from the volume's placement; false if it misses.
bool clipToBox(const Volume& v, const ref::PixelRay& r, glm::dvec3& o, glm::dvec3& d, double& t0,
               double& t1) {
  glm::dmat4 toIndex = v.worldToIndex();
  o = glm::dvec3(toIndex * glm::dvec4(r.origin, 1.0));
  d = glm::dmat3(toIndex) * r.direction;
  t0 = 0, t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    double hi = v.dims[a] - 1;
    if (d[a] == 0) {
      if (o[a] < 0 || o[a] > hi) return false;
      continue;
    }
    double ta = -o[a] / d[a], tb = (hi - o[a]) / d[a];
    t0 = std::max(t0, std::min(ta, tb));
    t1 = std::min(t1, std::max(ta, tb));
  }
  return t0 <= t1;
}

Camera lookingAlongY(glm::dvec3 focal, double distance) {
  Camera c;
  c.focalPoint = focal;
  c.position = focal - glm::dvec3(0, distance, 0);
  c.viewUp = {0, 0, 1};
  return c;
}

class MipRamp : public ::testing::TestWithParam<VoxelType> {};

// value = x index over [0, 63]: along a ray the value is linear, so its
// maximum over the samples is at the first or the last sample inside the box,
// and its maximum over the whole segment is where the ray enters or leaves.
TEST_P(MipRamp, GreyLevelIsTheLargestXTheRayReaches) {
  const glm::ivec3 dims(64, 48, 40);
  Volume v = test::rampX(dims, GetParam());
  const double lo = 0, hi = dims.x - 1;
  RenderOptions o;
  o.mode = "mip";
  o.width = 96, o.height = 80;
  o.tf = TransferFunction::preset("grey", lo, hi);
  o.stepVoxels = 0.5;
  // close enough that rays diverge visibly (x changes along a ray)
  Camera cam = lookingAlongY(v.worldCenter(), 90.0);
  cam.viewAngle = 40;
  Image img = Renderer(v).render(cam, o);

  const double h = o.stepVoxels;  // unit spacing
  int hits = 0, misses = 0, badSampled = 0, badSegment = 0, badMiss = 0;
  double worstSampled = 0, worstSegment = 0;
  for (int y = 0; y < o.height; ++y)
    for (int x = 0; x < o.width; ++x) {
      ref::PixelRay r = ref::imagePointRay(cam, x + 0.5, y + 0.5, o.width, o.height);
      glm::dvec3 io, id;
      double t0, t1;
      const glm::vec4 px = img.at(x, y);
      bool crosses = clipToBox(v, r, io, id, t0, t1);
      // samples at t0 + j h from the box's entry: every ray that crosses it has one
      long last = crosses ? long(std::floor((t1 - t0) / h)) : -1;
      if (last < 0) {  // misses the box
        ++misses;
        if (px != glm::vec4(0)) ++badMiss;
        continue;
      }
      ++hits;
      // sampled maximum (the model's sample positions) and the segment's
      double sampled = std::max(io.x + t0 * id.x, io.x + (t0 + last * h) * id.x);
      double segment = std::max(io.x + t0 * id.x, io.x + t1 * id.x);
      double slope = std::fabs(id.x);  // x index per unit distance
      double grey = px.r;
      double eSampled = std::fabs(grey - (sampled - lo) / (hi - lo));
      double eSegment = std::fabs(grey - (segment - lo) / (hi - lo));
      worstSampled = std::max(worstSampled, eSampled);
      worstSegment = std::max(worstSegment, eSegment);
      // the TF is baked into 4096 bins: half a bin of the range, plus float slack
      if (!(eSampled <= 1e-3)) ++badSampled;
      if (!(eSegment <= h * slope / (hi - lo) + 1e-3)) ++badSegment;
      if (px.a != 1.0f || px.g != px.r || px.b != px.r) ++badMiss;
    }
  std::printf("ramp MIP: %d rays hit, %d miss; worst error vs sampled max %.2e, vs segment max %.2e\n",
              hits, misses, worstSampled, worstSegment);
  EXPECT_GT(hits, 1000);
  EXPECT_GT(misses, 100);
  EXPECT_EQ(badSampled, 0) << "grey level differs from the largest sampled x; worst " << worstSampled;
  EXPECT_EQ(badSegment, 0) << "grey level further than one step from the largest x on the ray";
  EXPECT_EQ(badMiss, 0) << "rays missing the box must be (0,0,0,0), rays crossing it grey with alpha 1";
}

INSTANTIATE_TEST_SUITE_P(Types, MipRamp, ::testing::Values(VoxelType::UInt8, VoxelType::Float32),
                         [](const auto& info) { return std::string(voxelTypeName(info.param)); });

// One voxel of 255 at the centre of 33^3 zeros. The eye is 200 steps from it
// on the axis of the centre pixel, so a sample lands exactly on it: that pixel
// is white. Rays that never come within one voxel of it (the support of its
// trilinear footprint) see only zeros: black, with alpha 1.
TEST(MipSingleVoxel, CentrePixelWhiteFarPixelsBlack) {
  const glm::ivec3 at(16, 16, 16);
  Volume v = test::singleVoxel({33, 33, 33}, at, 255);
  RenderOptions o;
  o.mode = "mip";
  o.width = 65, o.height = 65;  // odd: the centre pixel's ray is the view axis
  o.tf = TransferFunction::preset("grey", 0, 255);
  o.stepVoxels = 0.5;
  Camera cam = lookingAlongY(glm::dvec3(at), 200 * 0.5);
  Image img = Renderer(v).render(cam, o);

  const glm::vec4 centre = img.at(32, 32);
  EXPECT_NEAR(centre.r, 1.0, 1e-6);
  EXPECT_EQ(centre.a, 1.0f);

  int black = 0, bright = 0, bad = 0, outside = 0;
  for (int y = 0; y < o.height; ++y)
    for (int x = 0; x < o.width; ++x) {
      ref::PixelRay r = ref::imagePointRay(cam, x + 0.5, y + 0.5, o.width, o.height);
      glm::dvec3 io, id;
      double t0, t1;
      const glm::vec4 px = img.at(x, y);
      if (!clipToBox(v, r, io, id, t0, t1)) {
        ++outside;
        if (px != glm::vec4(0)) ++bad;
        continue;
      }
      // does the ray enter the open cube (15, 17)^3 around the voxel?
      double c0 = t0, c1 = t1;
      for (int a = 0; a < 3; ++a) {
        double ta = (at[a] - 1 - io[a]) / id[a], tb = (at[a] + 1 - io[a]) / id[a];
        c0 = std::max(c0, std::min(ta, tb));
        c1 = std::min(c1, std::max(ta, tb));
      }
      if (c0 >= c1) {
        ++black;
        // every ray crossing the box has a sample at its entry: opaque black
        if (px != glm::vec4(0, 0, 0, 1)) ++bad;
      } else if (px.r > 0.1f) {
        ++bright;
      }
    }
  EXPECT_EQ(bad, 0) << "pixels whose rays miss the voxel's footprint must be black and opaque, "
                       "pixels whose rays miss the box empty";
  EXPECT_GT(black, 1000);
  EXPECT_GT(outside, 1000);
  EXPECT_GE(bright, 5);  // the centre pixel and its neighbours at 0.8 voxel
}

// The same, and an oblique view of a Gaussian, pixel by pixel against the
// reference integrator taking its samples where the model puts them.
TEST(MipReference, MatchesTheModelsSamples) {
  struct Case {
    Volume v;
    Camera cam;
  };
  Volume voxel = test::singleVoxel({33, 33, 33}, {16, 16, 16}, 255);
  Camera c1 = lookingAlongY({16, 16, 16}, 100);
  Volume blob = test::gaussianBlob(48, VoxelType::Float32, 9.0, 1000.0);
  Camera c2 = Camera::fit(blob, 35, 25);
  Case cases[] = {{std::move(voxel), c1}, {std::move(blob), c2}};
  for (auto& c : cases) {
    auto [lo, hi] = c.v.range();
    RenderOptions o;
    o.mode = "mip";
    o.width = 65, o.height = 65;
    o.tf = TransferFunction::preset("hot", lo, hi);
    Image got = Renderer(c.v).render(c.cam, o);
    Image want = ref::render(c.v, c.cam, o, {.refine = 1});
    double err = ref::maxChannelDifference(got, want);
    std::printf("MIP vs reference (%s): max channel difference %.2e, PSNR %.1f dB\n",
                c.v.source.c_str(), err, psnr(got, want));
    // the TF table: half a bin of 4096 along a colour ramp of slope <= 2.5
    EXPECT_LE(err, 2e-3) << c.v.source;
  }
}

}  // namespace
}  // namespace vol2
