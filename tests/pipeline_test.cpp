// The message-passing pipeline: whatever its shape, it makes the image the
// renderer makes alone (DESIGN.md B4), casts every sample once, balances the
// casters' load, and keeps flowing when stages run as by-pass code.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "analytic_volumes.h"
#include "test_support.h"
#include "vol2/vol2.h"

namespace {

vol2::Volume testVolume() {
  vol2::Volume v = vol2::Volume::allocate({34, 30, 38}, vol2::VoxelType::UInt8);
  v.spacing = {1.0, 1.1, 0.9};
  for (int k = 0; k < v.dims.z; ++k)
    for (int j = 0; j < v.dims.y; ++j)
      for (int i = 0; i < v.dims.x; ++i) {
        double x = i / 33.0 - 0.5, y = j / 29.0 - 0.5, z = k / 37.0 - 0.5;
        double r = std::sqrt(x * x + y * y + z * z);
        double f = 0.5 + 0.5 * std::cos(12 * r) * std::exp(-3 * r) + 0.2 * x;
        v.voxels<std::uint8_t>()[v.index(i, j, k)] = std::uint8_t(std::clamp(f, 0.0, 1.0) * 255);
      }
  return v;
}

vol2::RenderOptions optionsFor(const vol2::Volume& v, const std::string& mode) {
  vol2::RenderOptions o;
  o.mode = mode;
  o.width = 80, o.height = 72;
  auto [lo, hi] = v.range();
  o.tf = vol2::TransferFunction::preset(mode == "mip" ? "grey" : "default", lo, hi);
  o.isos = {{140, {1, 0.6f, 0.4f}, 0.5f}, {190, {1, 1, 1}, 1}};
  o.earlyTermination = false;  // each slab stops on its own opacity otherwise (see slab_test)
  return o;
}

float maxChannelDifference(const vol2::Image& a, const vol2::Image& b) {
  if (a.rgba.size() != b.rgba.size()) return 1e9f;
  float d = 0;
  for (std::size_t i = 0; i < a.rgba.size(); ++i)
    for (int c = 0; c < 4; ++c) d = std::max(d, std::abs(a.rgba[i][c] - b.rgba[i][c]));
  return d;
}

class PartitionInvariance : public ::testing::TestWithParam<std::string> {};

TEST_P(PartitionInvariance, EveryShapeMakesTheSingleCasterImage) {
  const std::string mode = GetParam();
  vol2::Volume v = testVolume();
  vol2::Camera cam = vol2::Camera::fit(v, 30, 35);
  vol2::RenderOptions o = optionsFor(v, mode);
  vol2::Image reference = vol2::Renderer(v).render(cam, o);
  float worst = 0;
  for (int slabs : {1, 2, 4})
    for (int casters : {1, 3, 7})
      for (int compositors : {1, 3, 8})
        for (vol2::Balance balance : {vol2::Balance::Rows, vol2::Balance::Squares}) {
          vol2::PipelineShape shape{casters, compositors, slabs, balance};
          vol2::Pipeline pipeline(v, shape);
          vol2::FrameResult f = pipeline.render(cam, o);
          float d = maxChannelDifference(f.image, reference);
          worst = std::max(worst, d);
          EXPECT_LE(d, 1.0f / 255) << mode << " slabs " << slabs << " casters " << casters << " compositors "
                                   << compositors << (balance == vol2::Balance::Rows ? " rows" : " squares");
          // every sample cast exactly once: one ray per sample per slab
          EXPECT_EQ(f.stats.render.rays, std::uint64_t(o.width) * o.height * slabs);
          for (const auto& order : f.stats.handedOut) {
            std::vector<int> sorted = order;
            std::sort(sorted.begin(), sorted.end());
            std::vector<int> all(f.stats.units);
            std::iota(all.begin(), all.end(), 0);
            EXPECT_EQ(sorted, all) << "each unit handed out once per slab";
          }
        }
  RecordProperty("max_difference", std::to_string(worst));
}

INSTANTIATE_TEST_SUITE_P(Modes, PartitionInvariance, ::testing::Values("dvr", "dvr-shaded", "mip", "iso"),
                         [](const auto& info) { return vol2::test::testName(info.param); });

TEST(Pipeline, CoarseSpacingCastsOnlyTheCoarseGrid) {
  vol2::Volume v = testVolume();
  vol2::RenderOptions o = optionsFor(v, "dvr");
  vol2::Pipeline pipeline(v, {2, 3, 1, vol2::Balance::Squares});
  vol2::FrameResult f = pipeline.render(vol2::Camera::fit(v), o, 4);
  EXPECT_EQ(f.stats.render.rays, std::uint64_t((o.width + 3) / 4) * ((o.height + 3) / 4));
  EXPECT_EQ(f.image.width, o.width);
}

// Once the master knows what units cost (from the frame before), cheap ones
// go out several at a time, and a caster sends what they give each band in
// one message: the frame is still the same, every unit cast once per slab.
// Over every way squares reach the compositors: segments, finished adaptive
// squares (one slab), squares refined on the compositors (two slabs).
TEST(Pipeline, CheapUnitsGoOutTogetherAndMakeTheSameFrame) {
  vol2::Volume v = testVolume();
  vol2::RenderOptions o = optionsFor(v, "dvr");
  o.width = 384, o.height = 320;  // 6 x 5 squares
  const vol2::Camera cam = vol2::Camera::fit(v, 20, 30);
  for (int slabs : {1, 2})
    for (const char* adaptive : {"off", "partial"}) {
      vol2::Pipeline pipeline(v, {2, 3, slabs, vol2::Balance::Squares});
      vol2::FrameRequest request;
      request.spacing = 4, request.adaptive = adaptive, request.adaptiveFrom = 16;
      const vol2::FrameResult first = pipeline.render(cam, o, request);  // costs unknown: one unit at a time
      const vol2::FrameResult second = pipeline.render(cam, o, request);
      const std::string what = std::string(adaptive) + ", slabs " + std::to_string(slabs);
      int firstAssignments = 0, assignments = 0;
      for (const auto& c : first.stats.casters) firstAssignments += c.assignments;
      for (const auto& c : second.stats.casters) assignments += c.assignments;
      EXPECT_EQ(firstAssignments, first.stats.units * slabs) << what;
      EXPECT_LT(assignments, second.stats.units * slabs) << what << ": several units to an assignment";
      for (const auto& order : second.stats.handedOut) {
        std::vector<int> sorted = order;
        std::sort(sorted.begin(), sorted.end());
        std::vector<int> all(second.stats.units);
        std::iota(all.begin(), all.end(), 0);
        EXPECT_EQ(sorted, all) << what << ": each unit handed out once per slab";
      }
      EXPECT_EQ(second.stats.render.rays, first.stats.render.rays) << what;
      EXPECT_EQ(maxChannelDifference(second.image, first.image), 0.0f) << what;
    }
}

// Bytes by stage add up to all bytes, and follow the message sizes: each of
// the slabs' casters sends a flag (a byte) per sample and a segment (at
// least 32 bytes) for those that show something of its slab (at least one
// slab's for each pixel the image shows), the compositors and the resampler
// colour and depth (20 bytes) per pixel.
TEST(Pipeline, BytesByStageAddUpAndFollowTheMessages) {
  vol2::Volume v = testVolume();
  vol2::RenderOptions o = optionsFor(v, "dvr");
  vol2::Pipeline pipeline(v, {3, 4, 2, vol2::Balance::Squares});
  vol2::FrameResult f = pipeline.render(vol2::Camera::fit(v), o);
  const auto& b = f.stats.bytesByStage;
  EXPECT_EQ(b.frontEnd + b.master + b.casters + b.compositors + b.resampler, f.stats.bytesSent);
  const std::size_t pixels = std::size_t(o.width) * o.height;
  const auto shown = std::size_t(std::count_if(f.image.rgba.begin(), f.image.rgba.end(),
                                               [](const glm::vec4& p) { return p.a > 0; }));
  EXPECT_GT(shown, pixels / 2);
  EXPECT_GE(b.casters, 2 * pixels + shown * 32);
  EXPECT_LE(b.casters, 2 * pixels * 33 + 4096);
  EXPECT_GE(b.compositors, pixels * 20);
  EXPECT_LT(b.compositors, pixels * 20 + 4096);
  EXPECT_GE(b.resampler, pixels * 20);
  // control: a frame description per node (a few hundred bytes, most of it
  // the empty fields of geometry) and a few bytes per work unit
  const std::size_t nodes = 3 * 2 + 4 + 2;
  EXPECT_LT(b.master + b.frontEnd, pixels + 200 * nodes) << "control messages are small";
}

// A ray that shows nothing (a blob's transparent background in dvr) goes to
// its compositor as a flag, not a segment, and the image is still the
// renderer's: with one slab and with three (whose casters leave out what
// composites to nothing). Mip, whose rays show the box's maximum wherever
// they cross it, keeps the image too.
TEST(Pipeline, RaysThatShowNothingAreLeftOutOfTheMail) {
  vol2::Volume v = vol2::test::gaussianBlob(40, vol2::VoxelType::UInt8, 4.0);
  for (const std::string mode : {"dvr", "mip"}) {
    vol2::RenderOptions o = optionsFor(v, mode);
    const vol2::Image direct = vol2::Renderer(v).render(vol2::Camera::fit(v), o);
    const std::size_t pixels = std::size_t(o.width) * o.height;
    for (int slabs : {1, 3}) {
      vol2::Pipeline pipeline(v, {2, 4, slabs, vol2::Balance::Squares});
      vol2::FrameResult f = pipeline.render(vol2::Camera::fit(v), o);
      EXPECT_LE(maxChannelDifference(f.image, direct), 1.0f / 255) << mode << " slabs " << slabs;
      // each position costs a byte, a segment 32 more: sent for fewer than a third of them
      const double bytes = double(f.stats.bytesByStage.casters), third = double(slabs * pixels) * (1 + 32.0 / 3);
      if (mode == "dvr") EXPECT_LT(bytes, third) << "slabs " << slabs;
    }
  }
}

// A volume whose material sits in one corner: the squares there cost most.
TEST(Pipeline, SquaresGoOutInDescendingPreviousCost) {
  vol2::Volume v = vol2::Volume::allocate({96, 64, 96}, vol2::VoxelType::UInt8);
  for (int k = 0; k < 96; ++k)
    for (int j = 0; j < 64; ++j)
      for (int i = 0; i < 96; ++i)
        v.voxels<std::uint8_t>()[v.index(i, j, k)] = (i < 30 && k > 66) ? 255 : 0;
  vol2::RenderOptions o;
  o.mode = "dvr-shaded";
  o.width = o.height = 256;
  o.tf = vol2::TransferFunction::preset("grey", 0, 255);
  o.tf.opacity = {{0, 0}, {255, 0.02f}};  // translucent: cost grows with material crossed
  o.emptySpaceSkipping = true;
  // a fine step, so that the material's samples outweigh each unit's fixed cost by far
  // (empty rays are clipped to the material's box and cost almost nothing else)
  o.stepVoxels = 0.125;
  vol2::Camera cam = vol2::Camera::fit(v);
  vol2::Pipeline pipeline(v, {2, 4, 1, vol2::Balance::Squares});
  std::vector<vol2::FrameResult> frames;
  for (int f = 0; f < 3; ++f) frames.push_back(pipeline.render(cam, o));
  const int units = frames[0].stats.units;
  for (std::size_t f = 1; f < frames.size(); ++f) {
    const auto& order = frames[f].stats.handedOut[0];
    const auto& before = frames[f - 1].stats.unitCost;
    ASSERT_EQ(int(order.size()), units);
    for (std::size_t i = 1; i < order.size(); ++i)
      EXPECT_GE(before[order[i - 1]], before[order[i]]) << "frame " << f << ", position " << i;
  }
  // the cost sits where the material is: the top-left quarter's squares together cost more
  // than all the others (summed, so that one preempted square cannot decide it; each
  // square's least time over the frames, so that a square preempted on a loaded machine
  // does not count its wait as its cost)
  const int columns = 256 / 64;
  double corner = 0, rest = 0;
  for (int u = 0; u < units; ++u) {
    double least = frames[0].stats.unitCost[u];
    for (const auto& f : frames) least = std::min(least, f.stats.unitCost[u]);
    (u % columns <= 1 && u / columns <= 1 ? corner : rest) += least;
  }
  EXPECT_GT(corner, rest);
}

TEST(Pipeline, ASlowCasterGetsFewerUnitsAndTheFrameStillCompletes) {
  vol2::Volume v = testVolume();
  vol2::RenderOptions o = optionsFor(v, "dvr");
  o.width = o.height = 128;
  // a fine step, so that the frame lasts well beyond one of the slow caster's
  // delays: a frame shorter than a scheduler's hiccup under load let a fast
  // caster that was not run in time end with as few units as the slow one
  o.stepVoxels = 0.125;
  vol2::PipelineShape shape{3, 2, 1, vol2::Balance::Rows};
  shape.slowCaster = 0;
  shape.slowCasterSeconds = 0.02;
  vol2::Pipeline pipeline(v, shape);
  vol2::FrameResult f = pipeline.render(vol2::Camera::fit(v), o);
  ASSERT_EQ(f.stats.casters.size(), 3u);
  EXPECT_LT(f.stats.casters[0].units, f.stats.casters[1].units);
  EXPECT_LT(f.stats.casters[0].units, f.stats.casters[2].units);
  EXPECT_EQ(f.stats.casters[0].units + f.stats.casters[1].units + f.stats.casters[2].units, f.stats.units);
  EXPECT_LE(maxChannelDifference(f.image, vol2::Renderer(v).render(vol2::Camera::fit(v), o)), 1.0f / 255);
}

TEST(Pipeline, BypassRemovesComputeButTheFrameFlows) {
  vol2::Volume v = testVolume();
  vol2::RenderOptions o = optionsFor(v, "dvr");
  for (std::uint8_t bypass : {std::uint8_t(vol2::Stage::Casters),
                              std::uint8_t(std::uint8_t(vol2::Stage::Casters) | std::uint8_t(vol2::Stage::Compositors) |
                                           std::uint8_t(vol2::Stage::Resampler) | std::uint8_t(vol2::Stage::Master))}) {
    vol2::PipelineShape shape{2, 3, 2, vol2::Balance::Squares};
    shape.bypass = bypass;
    vol2::Pipeline pipeline(v, shape);
    for (int frame = 0; frame < 3; ++frame) {
      vol2::FrameResult f = pipeline.render(vol2::Camera::fit(v), o);
      EXPECT_EQ(f.stats.render.samples, 0u);
      EXPECT_EQ(f.image.width, o.width);
      float brightest = 0;
      for (auto& p : f.image.rgba) brightest = std::max(brightest, p.a);
      EXPECT_EQ(brightest, 0.0f);
      EXPECT_GT(f.stats.bytesSent, std::size_t(o.width) * o.height * 32) << "the segments still travel";
    }
  }
}

}  // namespace
