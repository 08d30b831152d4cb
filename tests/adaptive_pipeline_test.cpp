// Adaptive sampling inside the squares, through the pipeline, on real data:
// with slabs every slab samples the positions the whole volume would, and
// partial subdivision matches full subdivision's quality with fewer rays.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>

#include "analytic_volumes.h"
#include "reference_integrator.h"
#include "test_support.h"
#include "vol2/vol2.h"

namespace {

using namespace vol2;

struct Case {
  const char* file;
  const char* mode;
  double iso;
};

class AdaptivePipeline : public ::testing::TestWithParam<Case> {};

RenderOptions optionsFor(const Case& c, const Volume& v, int size) {
  auto [lo, hi] = v.range();
  RenderOptions o;
  o.mode = c.mode;
  o.width = o.height = size;
  o.tf = TransferFunction::preset("default", lo, hi);
  o.isos = {{c.iso, {0.9f, 0.8f, 0.7f}, 1.0f}};
  return o;
}

// With slabs, every slab must sample a square at the same positions (a
// compositor chooses them from the composited samples), so the image and the
// positions are those of the whole volume in one slab: the same image within
// the partition bound, and exactly `slabs` segments per ray of the one-slab run.
TEST_P(AdaptivePipeline, SlabsSampleTheSamePositionsAsTheWholeVolume) {
  const Case c = GetParam();
  Volume v = readVolume(test::dataPath(c.file));
  RenderOptions o = optionsFor(c, v, 200);  // squares cut by the image edge and by compositor bands
  o.earlyTermination = false;  // each slab would stop on its own opacity
  Camera cam = Camera::fit(v, 30, 20);
  for (const char* mode : {"full", "partial"}) {
    FrameRequest r;
    r.spacing = 1, r.adaptive = mode, r.adaptiveFrom = 16, r.threshold = 0.02f;
    FrameResult whole = Pipeline(v, {2, 4, 1, Balance::Squares}).render(cam, o, r);
    EXPECT_LT(whole.stats.render.rays, std::uint64_t(o.width) * o.height / 2) << "adaptive sampling saves rays";
    for (PipelineShape shape : {PipelineShape{2, 4, 2}, PipelineShape{5, 3, 3}, PipelineShape{4, 8, 4}}) {
      FrameResult f = Pipeline(v, shape).render(cam, o, r);
      EXPECT_LE(ref::maxChannelDifference(f.image, whole.image), 1.0 / 255)
          << mode << ", " << shape.slabs << " slabs, " << shape.compositors << " compositors";
      EXPECT_EQ(f.stats.render.rays, whole.stats.render.rays * std::uint64_t(shape.slabs))
          << mode << ": every slab casts the positions of the one-slab run";
      std::uint64_t perCaster = 0;
      for (const CasterLoad& l : f.stats.casters) perCaster += l.rays;
      EXPECT_EQ(perCaster, f.stats.render.rays) << "the later rounds are counted for their casters";
    }
  }
}

// The paper's claim, at matched quality: partial subdivision reaches the
// quality full subdivision has at its threshold (within 0.5 dB) with fewer
// rays. Quality and rays are summed over an orbit of views, since one small
// feature that both miss or find by luck in a single view would decide the
// comparison alone. Partial's threshold is lowered until it matches; above
// kInvisible dB (both images the converged one to the eye) within 3.5 dB:
// thin features whose square's corners all agree (a surface meeting the
// volume's faces, seen edge on) are what partial subdivision gives up by design.
constexpr double kInvisible = 45;

TEST_P(AdaptivePipeline, PartialMatchesFullWithFewerRaysOverAnOrbit) {
  const Case c = GetParam();
  Volume v = readVolume(test::dataPath(c.file));
  const RenderOptions o = optionsFor(c, v, 256);
  Pipeline p(v, {2, 4, 1, Balance::Squares});
  std::vector<Camera> views;
  std::vector<Image> converged;
  for (int az = 0; az < 360; az += 50) {
    views.push_back(Camera::fit(v, az, 20));
    converged.push_back(Renderer(v).render(views.back(), o));
  }
  struct Result { std::uint64_t rays = 0; double psnr = 0; };
  auto orbit = [&](const char* mode, float threshold) {
    Result r;
    double mse = 0;
    for (std::size_t i = 0; i < views.size(); ++i) {
      FrameRequest q;
      q.spacing = 1, q.adaptive = mode, q.adaptiveFrom = 16, q.threshold = threshold;
      FrameResult f = p.render(views[i], o, q);
      r.rays += f.stats.render.rays;
      mse += std::pow(10.0, -psnr(f.image, converged[i]) / 10);
    }
    r.psnr = -10 * std::log10(mse / double(views.size()));
    return r;
  };
  const Result full = orbit("full", 0.02f);
  RecordProperty("full_rays", std::to_string(full.rays));
  RecordProperty("full_psnr", std::to_string(full.psnr));
  std::optional<Result> matched;
  for (float t : {0.02f, 0.01f, 0.005f, 0.0025f, 0.00125f, 0.000625f}) {
    Result part = orbit("partial", t);
    RecordProperty("partial_rays_" + std::to_string(t), std::to_string(part.rays));
    RecordProperty("partial_psnr_" + std::to_string(t), std::to_string(part.psnr));
    if (part.psnr >= full.psnr - 0.5 || (part.psnr >= kInvisible && part.psnr >= full.psnr - 3.5)) {
      matched = part;
      break;
    }
  }
  ASSERT_TRUE(matched) << "partial subdivision never comes within 0.5 dB of full (" << full.psnr << " dB)";
  EXPECT_LT(matched->rays, full.rays) << "at matched quality partial casts fewer rays";
  EXPECT_LT(full.rays, views.size() * o.width * o.height / 2) << "adaptive sampling saves rays";
}

// Two nested spheres, flat-coloured, the inner one nearly transparent: where
// a ray also crosses the inner sphere its colour changes by less than the
// threshold, so only the surface codes tell the regions apart. With the codes
// compared no pixel at the finest level takes the other region's colour; with
// them off adaptive sampling interpolates across the inner contour.
TEST(AdaptiveNestedSurfaces, SurfaceCodesRefineWhereColourAloneCannot) {
  Volume v = test::sphereDistance({64, 64, 64}, 28);  // value: 28 - distance from the centre
  RenderOptions o;
  o.mode = "iso";
  o.width = o.height = 192;
  o.material = {1.0f, 0.0f, 0.0f, 1.0f};  // ambient only: each region one colour
  o.isos = {{0.0, {1, 1, 1}, 0.5f}, {14.0, {1, 1, 1}, 0.01f}};
  Camera cam = Camera::fit(v, 20, 10);
  Image converged = Renderer(v).render(cam, o);
  // the colour step across the inner contour, from the converged image's centre and rim
  const float step = converged.at(96, 96).r - converged.at(96, 96 - 50).r;
  ASSERT_GT(step, 0.0f);
  ASSERT_LT(step, 0.02f) << "the threshold alone must not see the inner sphere";
  for (const char* mode : {"full", "partial"}) {
    int wrong[2] = {0, 0};
    for (bool codes : {true, false}) {
      FrameRequest r;
      r.spacing = 1, r.adaptive = mode, r.adaptiveFrom = 16, r.threshold = 0.02f, r.surfaceCodes = codes;
      Image img = Pipeline(v, {2, 4, 1, Balance::Squares}).render(cam, o, r).image;
      for (std::size_t i = 0; i < img.rgba.size(); ++i)
        wrong[codes ? 0 : 1] += std::fabs(img.rgba[i].r - converged.rgba[i].r) > 0.6f * step;
    }
    RecordProperty(std::string(mode) + "_wrong_with_codes", wrong[0]);
    RecordProperty(std::string(mode) + "_wrong_without_codes", wrong[1]);
    EXPECT_EQ(wrong[0], 0) << mode << ": pixels of the other region with surface codes";
    EXPECT_GT(wrong[1], 50) << mode << ": without the codes the inner contour is left to interpolation";
  }
}

INSTANTIATE_TEST_SUITE_P(RealData, AdaptivePipeline,
                         ::testing::Values(Case{"ct_head_headsq/headsq.nrrd", "iso", 1200},
                                           Case{"mr_head_metaimage/HeadMRVolume.mhd", "dvr", 0},
                                           Case{"scivis_ironprot/ironProt.vtk", "iso", 128},
                                           Case{"ct_chest_lidc2/LIDC2.nrrd", "dvr", 0},
                                           Case{"scivis_neghip/neghip.slc", "iso", 40}),
                         [](const auto& info) { return std::string(info.param.mode) + std::to_string(info.index); });

}  // namespace
