// Adaptive sampling inside the squares, through the pipeline, on real data:
// partial subdivision casts fewer rays than full subdivision, both far fewer
// than one per pixel, and the image stays close to the converged one — also
// when the volume is cut into slabs (each slab's casters refine where their
// own segments vary, and send the filled square, so the flow stays one way).
#include <gtest/gtest.h>

#include <cmath>
#include <optional>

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

TEST_P(AdaptivePipeline, PartialCastsFewerRaysThanFullAtSimilarQuality) {
  const Case c = GetParam();
  Volume v = readVolume(test::dataPath(c.file));
  auto [lo, hi] = v.range();
  RenderOptions o;
  o.mode = c.mode;
  o.width = o.height = 256;
  o.tf = TransferFunction::preset("default", lo, hi);
  o.isos = {{c.iso, {0.9f, 0.8f, 0.7f}, 1.0f}};
  Camera cam = Camera::fit(v, 30, 20);
  Image converged = Renderer(v).render(cam, o);
  for (int slabs : {1, 2}) {
    Pipeline p(v, {2, 4, slabs, Balance::Squares});
    std::uint64_t rays[2];
    double quality[2];
    int i = 0;
    for (const char* mode : {"full", "partial"}) {
      FrameRequest r;
      r.spacing = 1, r.adaptive = mode, r.adaptiveFrom = 16, r.threshold = 0.02f;
      FrameResult f = p.render(cam, o, r);
      rays[i] = f.stats.render.rays / slabs;
      quality[i] = psnr(f.image, converged);
      RecordProperty(std::string(mode) + "_rays_" + std::to_string(slabs), std::to_string(rays[i]));
      RecordProperty(std::string(mode) + "_psnr_" + std::to_string(slabs), std::to_string(quality[i]));
      ++i;
    }
    EXPECT_LT(rays[1], rays[0]) << "partial casts fewer rays than full, " << slabs << " slabs";
    EXPECT_LT(rays[0], std::uint64_t(o.width) * o.height / 2) << "adaptive sampling saves rays";
    EXPECT_GE(quality[0], 32) << "full subdivision, " << slabs << " slabs";
    EXPECT_GE(quality[1], 30) << "partial subdivision, " << slabs << " slabs";
  }
}

// The paper's claim, at matched quality: partial subdivision reaches the
// quality full subdivision has at its threshold (within 0.5 dB) with fewer
// rays. Quality and rays are summed over an orbit of views, since one small
// feature that both miss or find by luck in a single view would decide the
// comparison alone. Partial's threshold is lowered until it matches.
TEST_P(AdaptivePipeline, PartialMatchesFullWithFewerRaysOverAnOrbit) {
  const Case c = GetParam();
  Volume v = readVolume(test::dataPath(c.file));
  auto [lo, hi] = v.range();
  RenderOptions o;
  o.mode = c.mode;
  o.width = o.height = 256;
  o.tf = TransferFunction::preset("default", lo, hi);
  o.isos = {{c.iso, {0.9f, 0.8f, 0.7f}, 1.0f}};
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
    if (part.psnr >= full.psnr - 0.5) {
      matched = part;
      break;
    }
  }
  ASSERT_TRUE(matched) << "partial subdivision never comes within 0.5 dB of full (" << full.psnr << " dB)";
  EXPECT_LT(matched->rays, full.rays) << "at matched quality partial casts fewer rays";
  EXPECT_LT(full.rays, views.size() * o.width * o.height / 2) << "adaptive sampling saves rays";
}

INSTANTIATE_TEST_SUITE_P(RealData, AdaptivePipeline,
                         ::testing::Values(Case{"ct_head_headsq/headsq.nrrd", "iso", 1200},
                                           Case{"mr_head_metaimage/HeadMRVolume.mhd", "dvr", 0},
                                           Case{"scivis_ironprot/ironProt.vtk", "iso", 128},
                                           Case{"ct_chest_lidc2/LIDC2.nrrd", "dvr", 0},
                                           Case{"scivis_neghip/neghip.slc", "iso", 40}),
                         [](const auto& info) { return std::string(info.param.mode) + std::to_string(info.index); });

}  // namespace
