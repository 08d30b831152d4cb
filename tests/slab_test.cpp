// Object-space partitioning: a volume cut into slabs, each cast by its own
// renderer that keeps only its voxels and ghost layer, composites back to the
// image of the whole volume (DESIGN.md B4).
#include <gtest/gtest.h>

#include <cmath>

#include "test_support.h"
#include "vol2/vol2.h"

namespace {

// A float volume with structure everywhere, anisotropic and rotated, so that
// 16-bit quantization, gradients and oblique slab crossings all take part.
vol2::Volume wavyVolume() {
  vol2::Volume v = vol2::Volume::allocate({40, 36, 44}, vol2::VoxelType::Float32);
  v.spacing = {1.0, 1.2, 0.9};
  double c = std::cos(0.4), s = std::sin(0.4);
  v.direction = glm::dmat3(glm::dvec3(c, s, 0), glm::dvec3(-s, c, 0), glm::dvec3(0, 0, 1));
  for (int k = 0; k < v.dims.z; ++k)
    for (int j = 0; j < v.dims.y; ++j)
      for (int i = 0; i < v.dims.x; ++i) {
        double x = i / 39.0 - 0.5, y = j / 35.0 - 0.5, z = k / 43.0 - 0.5;
        double r = std::sqrt(x * x + y * y + z * z);
        v.voxels<float>()[v.index(i, j, k)] = float(std::cos(14 * r) * std::exp(-4 * r) + 0.3 * z);
      }
  return v;
}

vol2::RenderOptions optionsFor(const vol2::Volume& v, const std::string& mode) {
  vol2::RenderOptions o;
  o.mode = mode;
  o.width = 72, o.height = 64;
  auto [lo, hi] = v.range();
  o.tf = vol2::TransferFunction::preset(mode == "mip" ? "grey" : "default", lo, hi);
  o.isos = {{lo + 0.35 * (hi - lo), {1, 0.5f, 0.3f}, 0.5f}, {lo + 0.5 * (hi - lo), {0.9f, 0.9f, 1}, 1}};
  // each slab stops at its own opacity: with termination on, the whole ray
  // and the sum of its slabs may drop different remainders below 1%
  o.earlyTermination = false;
  return o;
}

// The image composited from `slabs` slab renderers.
vol2::Image renderInSlabs(const vol2::Volume& v, int slabs, const vol2::Camera& cam,
                          const vol2::RenderOptions& o, vol2::RenderStats& stats) {
  std::vector<vol2::Renderer> renderers;
  std::vector<vol2::Frame> frames;
  for (const vol2::Slab& s : vol2::Slab::split(v.dims, slabs)) renderers.emplace_back(v, s);
  for (auto& r : renderers) frames.push_back(r.prepare(cam, o));
  vol2::Image img(o.width, o.height);
  for (int y = 0; y < o.height; ++y)
    for (int x = 0; x < o.width; ++x) {
      std::vector<vol2::RaySegment> parts;
      for (auto& f : frames) parts.push_back(f.cast(x + 0.5, y + 0.5, stats));
      vol2::RaySegment s = vol2::compositeSegments(parts, frames[0].compositing());
      img.at(x, y) = s.rgba;
    }
  return img;
}

float maxChannelDifference(const vol2::Image& a, const vol2::Image& b) {
  float d = 0;
  for (std::size_t i = 0; i < a.rgba.size(); ++i)
    for (int c = 0; c < 4; ++c) d = std::max(d, std::abs(a.rgba[i][c] - b.rgba[i][c]));
  return d;
}

struct Case {
  const char* mode;
  bool eyeInside;
};

class SlabInvariance : public ::testing::TestWithParam<Case> {};

TEST_P(SlabInvariance, SlabsCompositeToTheWholeVolumeImage) {
  const Case c = GetParam();
  vol2::Volume v = wavyVolume();
  vol2::Camera cam = vol2::Camera::fit(v, 35, 50);
  if (c.eyeInside) cam.dolly(6.0);  // the eye between the slabs, looking across them
  vol2::RenderOptions o = optionsFor(v, c.mode);
  vol2::Renderer whole(v);
  vol2::Image reference = whole.render(cam, o);
  double coverage = 0;
  for (auto& p : reference.rgba) coverage += p.a > 0.05f;
  ASSERT_GT(coverage, 0.1 * reference.rgba.size()) << "the view must show the volume";
  for (int slabs : {1, 2, 3, 4}) {
    vol2::RenderStats stats;
    vol2::Image img = renderInSlabs(v, slabs, cam, o, stats);
    float diff = maxChannelDifference(img, reference);
    EXPECT_LE(diff, 1.0f / 255) << slabs << " slabs, " << c.mode;
    RecordProperty("max_difference_" + std::to_string(slabs) + "_slabs", std::to_string(diff));
  }
}

INSTANTIATE_TEST_SUITE_P(Modes, SlabInvariance,
                         ::testing::Values(Case{"dvr", false}, Case{"dvr-shaded", false}, Case{"mip", false},
                                           Case{"iso", false}, Case{"dvr", true}, Case{"iso", true},
                                           Case{"mip", true}),
                         [](const auto& info) {
                           return vol2::test::testName(info.param.mode) + (info.param.eyeInside ? "_eye_inside" : "");
                         });

TEST(SlabSplit, SlabsCoverTheVolumeOnceOnMacrocellPlanes) {
  for (int n : {2, 9, 64, 93, 256})
    for (int count : {1, 2, 3, 4, 7, 16}) {
      auto slabs = vol2::Slab::split({8, 8, n}, count);
      ASSERT_FALSE(slabs.empty());
      EXPECT_EQ(slabs.front().begin, 0);
      EXPECT_TRUE(slabs.back().isLast({8, 8, n}));
      for (std::size_t i = 0; i + 1 < slabs.size(); ++i) {
        EXPECT_EQ(slabs[i].end, slabs[i + 1].begin);
        EXPECT_GT(slabs[i].end, slabs[i].begin);
      }
      if ((n - 1) / count >= 8)
        for (auto& s : slabs) EXPECT_EQ(s.begin % 8, 0);
    }
}

TEST(SlabStorage, ASlabKeepsOnlyItsVoxelsAndGhost) {
  vol2::Volume v = vol2::Volume::allocate({64, 64, 256}, vol2::VoxelType::UInt8);
  vol2::Renderer whole(v);
  auto slabs = vol2::Slab::split(v.dims, 4);
  vol2::Renderer quarter(v, slabs[1]);
  EXPECT_LT(double(quarter.bytes()), 0.35 * double(whole.bytes()));
}

}  // namespace
