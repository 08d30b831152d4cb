// Interactive image quality through the pipeline: successive refinement that
// reuses coarser samples, partial updating that renews a regular fraction per
// frame, and the rocking cine loop (paper §3, §6.3).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "pipeline/work_units.h"
#include "reference_integrator.h"
#include "sampling/adaptive_square.h"
#include "sampling/refinement.h"
#include "test_support.h"
#include "vol2/vol2.h"

namespace {

using namespace vol2;

Volume blobs() {
  Volume v = Volume::allocate({40, 36, 32}, VoxelType::UInt8);
  for (int k = 0; k < v.dims.z; ++k)
    for (int j = 0; j < v.dims.y; ++j)
      for (int i = 0; i < v.dims.x; ++i) {
        double a = std::exp(-((i - 14.0) * (i - 14.0) + (j - 18.0) * (j - 18.0) + (k - 12.0) * (k - 12.0)) / 40);
        double b = std::exp(-((i - 27.0) * (i - 27.0) + (j - 15.0) * (j - 15.0) + (k - 20.0) * (k - 20.0)) / 25);
        v.voxels<std::uint8_t>()[v.index(i, j, k)] = std::uint8_t(std::min(255.0, 255 * (a + b)));
      }
  return v;
}

RenderOptions options(const Volume& v) {
  RenderOptions o;
  o.mode = "dvr-shaded";
  o.width = 96, o.height = 80;
  o.tf = TransferFunction::preset("default", 0, 255);
  return o;
}

TEST(RefinementSchedule, CoarseWhileMovingThenFinerLevelsThenTheCineLoop) {
  InteractionSettings s;
  s.coarsest = 16, s.finest = 1, s.partialPhases = 4, s.rockFrames = 7, s.rockAmplitude = 6;
  RefinementSchedule schedule(s);
  std::vector<RefinementSchedule::Step> steps;
  while (auto st = schedule.next()) steps.push_back(*st);
  ASSERT_EQ(steps.size(), 4u + 4u + 7u);  // 4 partial coarse frames, levels 8 4 2 1, the loop
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(steps[i].request.spacing, 16);
    EXPECT_EQ(steps[i].request.partialPhases, 4);
    EXPECT_EQ(steps[i].request.reuseSpacing, 0);
  }
  std::set<int> phases{steps[0].request.partialPhase, steps[1].request.partialPhase,
                       steps[2].request.partialPhase, steps[3].request.partialPhase};
  EXPECT_EQ(phases.size(), 4u) << "the four coarse frames renew four different quarters";
  int spacing = 16;
  for (int i = 4; i < 8; ++i) {
    EXPECT_EQ(steps[i].request.reuseSpacing, spacing);
    spacing /= 2;
    EXPECT_EQ(steps[i].request.spacing, spacing);
    EXPECT_EQ(steps[i].request.partialPhases, 1);
  }
  for (int k = 0; k < 7; ++k) {
    const auto& r = steps[8 + k];
    EXPECT_EQ(r.rockFrame, k);
    EXPECT_EQ(r.request.spacing, 1);
    EXPECT_NEAR(r.rockAzimuth, 6 * std::sin(2 * M_PI * k / 7), 1e-12);
  }
  EXPECT_TRUE(schedule.converged());
  schedule.viewChanged();
  auto again = schedule.next();
  ASSERT_TRUE(again);
  EXPECT_EQ(again->request.spacing, 16) << "a view change starts over at the coarsest level";
  EXPECT_THROW(RefinementSchedule({12, 1}), InputError);
}

// With adaptive sampling the moving frames refine from the coarsest spacing
// to a quarter of it, and a pause goes to the finest level at once (a level
// between would be cast anew and only delay it), sampled from four times its
// spacing (the paper's Plate 1: 16 -> 4 moving, 4 -> 1 at rest); then that
// level with every pixel cast, its first lattice reused, and the cine loop so.
TEST(RefinementSchedule, AdaptiveGoesFromTheMovingLevelStraightToTheFinestThenToTheImageItself) {
  InteractionSettings s;
  s.coarsest = 16, s.finest = 1, s.rockFrames = 3, s.adaptive = "partial", s.threshold = 0.02f;
  RefinementSchedule schedule(s);
  std::vector<RefinementSchedule::Step> steps;
  while (auto st = schedule.next()) steps.push_back(*st);
  ASSERT_EQ(steps.size(), 1u + 1u + 1u + 3u);  // the moving frame, the finest level, exact, the loop
  for (const auto& st : steps) EXPECT_FLOAT_EQ(st.request.threshold, 0.02f);
  EXPECT_EQ(steps[0].request.adaptive, "partial");
  EXPECT_EQ(steps[0].request.spacing, 4) << "moving: 16 -> 4";
  EXPECT_EQ(steps[0].request.adaptiveFrom, 16);
  EXPECT_EQ(steps[1].request.adaptive, "partial");
  EXPECT_EQ(steps[1].request.spacing, 1) << "the pause: the finest level next";
  EXPECT_EQ(steps[1].request.adaptiveFrom, 4) << "at rest: 4 -> 1";
  EXPECT_EQ(steps[1].request.reuseSpacing, 0) << "cast anew: nothing of the moving frame reused";
  EXPECT_EQ(steps[2].request.adaptive, "off") << "then every pixel cast";
  EXPECT_EQ(steps[2].request.spacing, 1);
  EXPECT_EQ(steps[2].request.reuseSpacing, 4) << "but the adaptive frame's first lattice";
  EXPECT_FALSE(steps[1].converged) << "the adaptive frame is not the view at rest";
  EXPECT_TRUE(steps[2].converged);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(steps[3 + k].rockFrame, k);
    EXPECT_EQ(steps[3 + k].request.adaptive, "off") << "the cine loop as the view at rest";
    EXPECT_EQ(steps[3 + k].request.reuseSpacing, 0) << "a turned view: nothing to reuse";
  }
  EXPECT_EQ(steps[1].rockFrame, -1);
  EXPECT_EQ(steps[2].rockFrame, -1);
  EXPECT_TRUE(schedule.converged());
  // Without the exact frame (vol2 render): the adaptive finest frame is the last, the loop adaptive too
  s.exactAtRest = false;
  RefinementSchedule adaptiveOnly(s);
  steps.clear();
  while (auto st = adaptiveOnly.next()) steps.push_back(*st);
  ASSERT_EQ(steps.size(), 1u + 1u + 3u);
  for (const auto& st : steps) EXPECT_EQ(st.request.adaptive, "partial");
  EXPECT_TRUE(steps[1].converged) << "nothing follows it";
  for (int k = 2; k < 5; ++k) EXPECT_EQ(steps[k].request.adaptiveFrom, 4) << "the cine loop as at rest";
  s.exactAtRest = true;
  // Without adaptive sampling the same settings step through every level
  s.adaptive = "off";
  RefinementSchedule levels(s);
  std::vector<int> spacings;
  while (auto st = levels.next())
    if (st->rockFrame < 0) spacings.push_back(st->request.spacing);
  EXPECT_EQ(spacings, (std::vector<int>{16, 8, 4, 2, 1}));
  // A narrow range starts at its coarsest: 4 -> 1 moving and at rest, then exact
  s.adaptive = "full", s.coarsest = 4;
  RefinementSchedule narrow(s);
  std::vector<std::string> sampling;
  while (auto st = narrow.next()) {
    if (st->request.adaptive != "off") EXPECT_EQ(st->request.adaptiveFrom, 4);
    if (st->rockFrame < 0) sampling.push_back(st->request.adaptive);
  }
  EXPECT_EQ(sampling, (std::vector<std::string>{"full", "off"}));
  // Partial updating does not repeat an adaptive frame, which renews its whole level
  s.coarsest = 16, s.partialPhases = 4;
  RefinementSchedule renewed(s);
  sampling.clear();
  while (auto st = renewed.next())
    if (st->rockFrame < 0) sampling.push_back(st->request.adaptive + " " + std::to_string(st->request.spacing));
  EXPECT_EQ(sampling, (std::vector<std::string>{"full 4", "full 1", "off 1"}));
  s.partialPhases = 1;
  // One level only: the adaptive frame casts every pixel, nothing to complete
  s.coarsest = s.finest = 2;
  RefinementSchedule one(s);
  sampling.clear();
  while (auto st = one.next())
    if (st->rockFrame < 0) sampling.push_back(st->request.adaptive);
  EXPECT_EQ(sampling, (std::vector<std::string>{"full"}));
}

// A viewer reports each frame's time. A pause whose adaptive frame took as
// long as the exact frame that completed it (which casts the other two
// thirds of the rays) goes to the whole frame next, cast every pixel and
// converged at once; it stays there while the adaptive frame would come less
// than a quarter sooner, tries the adaptive one again every 8th pause, and
// returns to it once it is clearly quicker. Where it is (or nothing is
// reported) every pause is adaptive, then exact.
TEST(RefinementSchedule, APauseSkipsAnAdaptiveFrameThatIsNoSoonerThanTheWholeOne) {
  InteractionSettings s;
  s.coarsest = 16, s.finest = 1, s.rockFrames = 0, s.adaptive = "partial";
  RefinementSchedule schedule(s);
  // one pause after a move: its frames at rest ("adaptive", "completion", "whole"), each
  // reported as taking the given seconds
  auto pause = [&](double adaptive, double completion, double whole) {
    schedule.viewChanged();
    std::vector<std::string> kinds;
    while (auto st = schedule.next()) {
      const FrameRequest& q = st->request;
      if (q.spacing != 1) {
        schedule.took(*st, 0.004);  // the moving frame
        continue;
      }
      const std::string kind = q.adaptive != "off" ? "adaptive" : q.reuseAdaptive ? "completion" : "whole";
      kinds.push_back(kind);
      if (kind == "whole") {
        EXPECT_EQ(q.reuseSpacing, 0) << "the moving frames' samples are partly filled in";
        EXPECT_TRUE(st->converged);
      }
      schedule.took(*st, kind == "adaptive" ? adaptive : kind == "completion" ? completion : whole);
    }
    return kinds;
  };
  using Kinds = std::vector<std::string>;
  const Kinds adaptiveThenExact{"adaptive", "completion"}, whole{"whole"};
  // quicker than what it leaves to cast: adaptive, pause after pause
  for (int k = 0; k < 3; ++k) EXPECT_EQ(pause(0.010, 0.019, 0.022), adaptiveThenExact) << k;
  // as slow as the rest (a noisy CT): the next pause goes to the whole frame
  EXPECT_EQ(pause(0.033, 0.024, 0.035), adaptiveThenExact);
  EXPECT_EQ(pause(0.033, 0.024, 0.035), whole);
  // 33 ms is not a quarter sooner than 35: whole, and the adaptive frame tried on the 8th pause
  for (int k = 0; k < 7; ++k) EXPECT_EQ(pause(0.033, 0.024, 0.035), whole) << k;
  EXPECT_EQ(pause(0.020, 0.024, 0.035), adaptiveThenExact) << "tried again";
  // it came at 20 ms, well before 35: adaptive again
  EXPECT_EQ(pause(0.020, 0.024, 0.035), adaptiveThenExact);
  // slow again, then new colours: what was learnt goes, the next pause is adaptive
  EXPECT_EQ(pause(0.033, 0.024, 0.035), adaptiveThenExact);
  schedule.costsChanged();
  EXPECT_EQ(pause(0.033, 0.024, 0.035), adaptiveThenExact);
  EXPECT_EQ(pause(0.033, 0.024, 0.035), whole);
  // without reports nothing changes
  RefinementSchedule unreported(s);
  for (int k = 0; k < 3; ++k) {
    unreported.viewChanged();
    Kinds kinds;
    while (auto st = unreported.next())
      if (st->request.spacing == 1) kinds.push_back(st->request.adaptive != "off" ? "adaptive" : "completion");
    EXPECT_EQ(kinds, adaptiveThenExact);
  }
}

TEST(Refinement, LevelsReuseCoarserSamplesAndConvergeToTheFullImage) {
  Volume v = blobs();
  RenderOptions o = options(v);
  Camera cam = Camera::fit(v, 25, 20);
  Image direct = Renderer(v).render(cam, o);
  for (int slabs : {1, 2}) {
    Pipeline p(v, {2, 3, slabs, Balance::Squares});
    InteractionSettings s;
    s.rockFrames = 0;
    RefinementSchedule schedule(s);
    std::uint64_t rays = 0;
    Image last;
    double previousPsnr = 0;
    while (auto st = schedule.next()) {
      FrameResult f = p.render(cam, o, st->request);
      rays += f.stats.render.rays;
      double q = psnr(f.image, direct);
      EXPECT_GE(q, previousPsnr - 0.5) << "each level at least as close as the one before (spacing "
                                       << st->request.spacing << ")";
      previousPsnr = q;
      last = f.image;
    }
    EXPECT_LE(ref::maxChannelDifference(last, direct), 1.0f / 255) << slabs << " slabs";
    EXPECT_EQ(rays, std::uint64_t(o.width) * o.height * slabs) << "every sample cast once over all the levels";
  }
}

// The pixels of the image an adaptive frame (partial subdivision from every
// `from` pixels down to every one) casts, worked out apart from the
// pipeline: each 64-pixel square sampled by sampleSquare on the direct
// renderer's rays, its own pixels counted (not its far edge, the next
// square's).
std::uint64_t adaptivelyCast(const Volume& v, const Camera& cam, const RenderOptions& o, int from, float threshold) {
  Renderer renderer(v);
  const Frame frame = renderer.prepare(cam, o);
  constexpr int kSide = 64;
  std::uint64_t cast = 0;
  for (int y0 = 0; y0 < o.height; y0 += kSide)
    for (int x0 = 0; x0 < o.width; x0 += kSide) {
      const AdaptiveSquare sq = sampleSquare(kSide, from, Subdivision::Partial, threshold, true, [&](int x, int y) {
        const double px = x0 + x + 0.5, py = y0 + y + 0.5;
        RaySegment r;
        RenderStats stats;
        frame.castMany(&px, &py, 1, &r, stats);
        return sampleOf(r);
      });
      for (int y = 0; y < kSide && y0 + y < o.height; ++y)
        for (int x = 0; x < kSide && x0 + x < o.width; ++x) cast += sq.wasCast(x, y);
    }
  return cast;
}

// A pause with adaptive sampling: its first frame fills in where neighbours
// agree (on these blobs, with a loose threshold, visibly), the next is the
// full image, casting only what the adaptive frame filled in (what it cast
// the compositors still hold).
TEST(Refinement, AnAdaptivePauseEndsOnTheImageItself) {
  Volume v = blobs();
  RenderOptions o = options(v);
  Camera cam = Camera::fit(v, 25, 20);
  Image direct = Renderer(v).render(cam, o);
  const std::uint64_t pixels = std::uint64_t(o.width) * o.height;
  const std::uint64_t lattice = std::uint64_t((o.width + 3) / 4) * std::uint64_t((o.height + 3) / 4);
  for (int slabs : {1, 2}) {
    Pipeline p(v, {2, 3, slabs, Balance::Rows});
    InteractionSettings s;
    s.rockFrames = 0, s.adaptive = "partial", s.threshold = 0.2f;
    RefinementSchedule schedule(s);
    std::vector<FrameResult> frames;
    while (auto st = schedule.next()) frames.push_back(p.render(cam, o, st->request));
    ASSERT_EQ(frames.size(), 3u);  // moving, adaptive at rest, exact
    EXPECT_GT(ref::maxChannelDifference(frames[1].image, direct), 4.0f / 255) << "the adaptive frame interpolates";
    EXPECT_LE(ref::maxChannelDifference(frames[2].image, direct), 1.0f / 255) << slabs << " slabs";
    const std::uint64_t rays = frames[2].stats.render.rays / std::uint64_t(slabs);
    if (slabs == 1) {  // the caster decides on whole rays, as the direct renderer casts them
      const FrameRequest& adaptive = frames[1].request;
      EXPECT_EQ(rays, pixels - adaptivelyCast(v, cam, o, adaptive.adaptiveFrom, adaptive.threshold))
          << "every pixel but those the adaptive frame cast";
    }
    // (with slabs, on composited samples: bounds) its squares' far edges counted too
    EXPECT_GE(rays, pixels - frames[1].stats.render.rays / std::uint64_t(slabs)) << slabs << " slabs";
    EXPECT_LT(rays + lattice, pixels) << "less than all but the first lattice";
  }
}

// On every real data set, each level of the schedule is closer to the
// converged image than the one before, and the last one is it.
class RefinementOnRealData : public ::testing::TestWithParam<std::string> {};

TEST_P(RefinementOnRealData, EachLevelCloserToTheConvergedImage) {
  Volume v = readVolume(test::dataPath(GetParam()));
  auto [lo, hi] = v.range();
  RenderOptions o;
  o.mode = "dvr-shaded";
  o.width = o.height = 128;
  o.tf = TransferFunction::preset("default", lo, hi);
  Camera cam = Camera::fit(v, 30, 20);
  Image converged = Renderer(v).render(cam, o);
  Pipeline p(v, {2, 4, 1, Balance::Squares});
  InteractionSettings s;
  s.rockFrames = 0;
  RefinementSchedule schedule(s);
  double previous = 0;
  Image last;
  while (auto st = schedule.next()) {
    FrameResult f = p.render(cam, o, st->request);
    const double q = psnr(f.image, converged);
    RecordProperty("psnr_" + std::to_string(st->request.spacing), std::to_string(q));
    EXPECT_GT(q, previous) << GetParam() << ": spacing " << st->request.spacing;
    previous = q;
    last = std::move(f.image);
  }
  EXPECT_LE(ref::maxChannelDifference(last, converged), 1.0f / 255);
}

INSTANTIATE_TEST_SUITE_P(Manifest, RefinementOnRealData, ::testing::ValuesIn(test::manifestPaths()),
                         [](const auto& info) {
                           std::string name = info.param.substr(0, info.param.find('/'));
                           return name;
                         });

// Which samples of a rect a frame casts, numbered in row-major order: all of
// a full frame's; with partial updating each sample in exactly one of the 2
// or 4 phases; at 2 pixels after a level at 8, all but the coarser level's
// (every fourth sample of every fourth row).
TEST(CastSlots, EachCastSampleOnceInRowMajorOrder) {
  const SampleRect rect{3, 5, 40, 29};
  // the positions cast, after checking that they are numbered 0, 1, ... in order
  auto castOf = [&](const FrameSpec& spec) {
    std::vector<int> slot;
    const int n = castSlots(spec, rect, slot);
    EXPECT_EQ(slot.size(), std::size_t(rect.count()));
    std::vector<bool> cast(slot.size());
    int next = 0;
    for (std::size_t k = 0; k < slot.size(); ++k) {
      if (slot[k] >= 0) EXPECT_EQ(slot[k], next++) << k;
      cast[k] = slot[k] >= 0;
    }
    EXPECT_EQ(n, next);
    return cast;
  };
  EXPECT_EQ(castOf(FrameSpec{}), std::vector<bool>(std::size_t(rect.count()), true));
  for (int phases : {2, 4}) {
    std::vector<int> times(std::size_t(rect.count()), 0);
    for (int phase = 0; phase < phases; ++phase) {
      FrameSpec partial;
      partial.partialPhases = phases, partial.partialPhase = phase;
      const std::vector<bool> cast = castOf(partial);
      const auto n = std::count(cast.begin(), cast.end(), true);
      EXPECT_NEAR(double(n), double(rect.count()) / phases, rect.x1 - rect.x0) << phases << " phases";
      for (std::size_t k = 0; k < cast.size(); ++k) times[k] += cast[k];
    }
    EXPECT_EQ(times, std::vector<int>(times.size(), 1)) << phases << " phases";
  }
  FrameSpec finer;
  finer.spacing = 2, finer.reuseSpacing = 8;
  const std::vector<bool> cast = castOf(finer);
  for (int y = rect.y0, k = 0; y < rect.y1; ++y)
    for (int x = rect.x0; x < rect.x1; ++x, ++k) EXPECT_EQ(cast[std::size_t(k)], x % 4 != 0 || y % 4 != 0);
}

TEST(PartialUpdating, AQuarterOfTheSamplesPerFrameAndFilledInAfterFour) {
  Volume v = blobs();
  RenderOptions o = options(v);
  Camera before = Camera::fit(v, -20, 10), after = Camera::fit(v, 30, 10);
  Pipeline p(v, {2, 4, 1, Balance::Rows});
  p.render(before, o, 4);  // the compositors hold the old view
  Pipeline reference(v, {2, 4, 1, Balance::Rows});
  Image coarse = reference.render(after, o, 4).image;
  const std::uint64_t gridSamples = std::uint64_t((o.width + 3) / 4) * ((o.height + 3) / 4);
  std::uint64_t total = 0;
  for (int phase = 0; phase < 4; ++phase) {
    FrameRequest r;
    r.spacing = 4, r.partialPhases = 4, r.partialPhase = phase;
    FrameResult f = p.render(after, o, r);
    total += f.stats.render.rays;
    EXPECT_NEAR(double(f.stats.render.rays), gridSamples / 4.0, gridSamples / 8.0);
    if (phase < 3) EXPECT_GT(ref::maxChannelDifference(f.image, coarse), 1.0f / 255) << "stale samples still show";
    else EXPECT_LE(ref::maxChannelDifference(f.image, coarse), 1e-6f) << "filled in after four frames";
  }
  EXPECT_EQ(total, gridSamples);
}

TEST(CineLoop, RockingFramesAreTheViewTurnedLeftAndRight) {
  Volume v = blobs();
  RenderOptions o = options(v);
  Camera cam = Camera::fit(v, 10, 15);
  Pipeline p(v, {2, 2, 1, Balance::Squares});
  InteractionSettings s;
  s.coarsest = 4, s.finest = 2, s.rockFrames = 7, s.rockAmplitude = 8;
  RefinementSchedule schedule(s);
  int rockFrames = 0;
  while (auto st = schedule.next()) {
    if (st->rockFrame < 0) continue;
    Camera turned = cam;
    turned.azimuth(st->rockAzimuth);
    FrameResult f = p.render(turned, o, st->request);
    Pipeline fresh(v, {1, 1, 1, Balance::Rows});
    EXPECT_LE(ref::maxChannelDifference(f.image, fresh.render(turned, o, 2).image), 1.0f / 255);
    ++rockFrames;
  }
  EXPECT_EQ(rockFrames, 7);
}

}  // namespace
