// Each speed-up against the same frame with it switched off: the image must
// not change (beyond what the speed-up's approximation allows) and the work,
// counted in trilinear samples, must go down on a volume where it matters.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>

#include "analytic_volumes.h"
#include "reference_integrator.h"
#include "test_support.h"
#include "vol2/io.h"
#include "vol2/renderer.h"
#include "render/packet_marcher.h"
#include "render/prepared_frame.h"
#include "render/render_field.h"
#include "render/simd.h"

namespace vol2 {
namespace {

constexpr double kMinPsnr = 45.0;

struct Rendered {
  Image img;
  RenderStats stats;
};
Rendered render(const Renderer& r, const Camera& cam, const RenderOptions& o) {
  Rendered run;
  run.img = r.render(cam, o, &run.stats);
  return run;
}

double maxDepthDifference(const Image& a, const Image& b) {
  double m = 0;
  for (std::size_t i = 0; i < a.depth.size(); ++i) {
    if (std::isinf(a.depth[i]) || std::isinf(b.depth[i])) {
      if (a.depth[i] != b.depth[i]) return std::numeric_limits<double>::infinity();
      continue;
    }
    m = std::max(m, double(std::fabs(a.depth[i] - b.depth[i])));
  }
  return m;
}

// A small blob in the middle of a large, empty box: most macrocells hold
// only values the TF makes transparent.
Volume blobWithEmptyMargins(VoxelType type = VoxelType::Float32) {
  return test::gaussianBlob(64, type, 6.0, 255.0);
}

RenderOptions optionsFor(const std::string& mode, double lo, double hi) {
  RenderOptions o;
  o.mode = mode;
  o.width = o.height = 96;
  auto at = [&](double f) { return lo + f * (hi - lo); };
  o.tf.colors = {{lo, {0.2f, 0.3f, 0.9f}}, {at(0.5), {0.9f, 0.8f, 0.3f}}, {hi, {1.0f, 0.3f, 0.2f}}};
  o.tf.opacity = {{lo, 0}, {at(0.15), 0}, {hi, 0.3f}};
  o.isos = {IsoSurface{at(0.3), {0.9f, 0.6f, 0.3f}, 0.5f}, IsoSurface{at(0.6), {0.3f, 0.6f, 0.9f}, 1.0f}};
  return o;
}

// --- precomputed normals --------------------------------------------------

TEST(PrecomputedNormals, SameImageFewerSamples) {
  Volume v = test::gaussianBlob(48, VoxelType::Float32, 8.0, 255.0);
  Renderer r(v);
  Camera cam = Camera::fit(v, 30, 20);
  for (const char* mode : {"dvr-shaded", "iso"}) {
    RenderOptions o = optionsFor(mode, 0, 255);
    o.precomputedNormals = false;
    Rendered off = render(r, cam, o);
    o.precomputedNormals = true;
    Rendered on = render(r, cam, o);
    double p = psnr(on.img, off.img);
    std::printf("normals %-10s PSNR on/off %.1f dB, samples %llu on vs %llu off\n", mode, p,
                (unsigned long long)on.stats.samples, (unsigned long long)off.stats.samples);
    EXPECT_GE(p, kMinPsnr) << mode;
    EXPECT_LT(on.stats.samples, off.stats.samples) << mode;
    EXPECT_EQ(on.stats.rays, off.stats.rays);
  }
}

// --- empty-space skipping -------------------------------------------------

struct SkipCase {
  std::string name;
  Volume volume;
  Camera camera;
};

void expectSkippingChangesNothing(const SkipCase& c, const std::string& mode) {
  auto [lo, hi] = c.volume.range();
  Renderer r(c.volume);
  RenderOptions o = optionsFor(mode, lo, hi);
  o.earlyTermination = false;  // so that the sample counts add up exactly
  o.emptySpaceSkipping = false;
  Rendered off = render(r, c.camera, o);
  o.emptySpaceSkipping = true;
  Rendered on = render(r, c.camera, o);
  double diff = ref::maxChannelDifference(on.img, off.img);
  double depth = maxDepthDifference(on.img, off.img);
  std::printf("skipping %-16s %-10s max channel difference %.2e, max depth difference %.2e, "
              "samples %llu on (+%llu skipped) vs %llu off\n",
              c.name.c_str(), mode.c_str(), diff, depth, (unsigned long long)on.stats.samples,
              (unsigned long long)on.stats.samplesSkipped, (unsigned long long)off.stats.samples);
  EXPECT_LE(diff, 1e-6) << c.name << " " << mode << ": skipping must not change the image";
  EXPECT_LE(depth, 1e-4) << c.name << " " << mode << ": skipping must not change the depth";
  EXPECT_LT(on.stats.samples, off.stats.samples) << c.name << " " << mode;
  EXPECT_GT(on.stats.samplesSkipped, 0u) << c.name << " " << mode;
  EXPECT_EQ(off.stats.samplesSkipped, 0u);
  // the positions passed over are the ones not sampled (iso re-reads the
  // sample before each run it resumes; mip stops at the top of the range)
  if (mode == "dvr" || mode == "dvr-shaded")
    EXPECT_EQ(on.stats.samples + on.stats.samplesSkipped, off.stats.samples) << c.name << " " << mode;
}

class EmptySpaceSkipping : public ::testing::TestWithParam<std::string> {};

TEST_P(EmptySpaceSkipping, ImageIdenticalMaxDifferenceBelow1e6AndFewerSamples) {
  Volume blob = blobWithEmptyMargins();
  Camera cam = Camera::fit(blob, 30, 20);
  expectSkippingChangesNothing({"gaussian-64", std::move(blob), cam}, GetParam());
  Volume blob8 = blobWithEmptyMargins(VoxelType::UInt8);
  Camera cam8 = Camera::fit(blob8, -70, -35, 1.5);
  expectSkippingChangesNothing({"gaussian-64-uint8", std::move(blob8), cam8}, GetParam());
}

TEST_P(EmptySpaceSkipping, RealDataImageIdenticalMaxDifferenceBelow1e6) {
  std::string path = test::dataPath("mr_head_metaimage/HeadMRVolume.mhd");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no data set at " << path;
  Volume v = readVolume(path);
  Camera cam = Camera::fit(v, 40, 10);
  expectSkippingChangesNothing({"HeadMRVolume", std::move(v), cam}, GetParam());
}

// 16^3 blocks of zeros in a volume of 200s, every other block (a checker
// board): each block's first 8^3 cell (its voxels and the next plane, all
// zeros) is inactive, 32 cells of 512, all inside the box of the active ones.
// Where so few of the box's cells are inactive, rays are not led through the
// cells (reading them costs more than the samples it passes over): nothing is
// skipped, and the image and the samples are those without skipping.
TEST(EmptySpaceSkipping, ABoxOfNearlyAllActiveCellsIsNotLeapedThrough) {
  Volume v = Volume::allocate({64, 64, 64}, VoxelType::UInt8);
  for (int k = 0; k < 64; ++k)
    for (int j = 0; j < 64; ++j)
      for (int i = 0; i < 64; ++i)
        v.voxels<std::uint8_t>()[v.index(i, j, k)] = (i / 16 + j / 16 + k / 16) % 2 == 0 ? 0 : 200;
  Renderer r(v);
  for (const char* mode : {"dvr", "dvr-shaded"})
    for (bool simd : {false, true}) {
      RenderOptions o = optionsFor(mode, 0, 200);
      o.earlyTermination = false;  // rays cross the whole volume and its holes
      o.simd = simd;
      o.emptySpaceSkipping = false;
      const Rendered off = render(r, Camera::fit(v, 30, 20), o);
      o.emptySpaceSkipping = true;
      const Rendered on = render(r, Camera::fit(v, 30, 20), o);
      const std::string what = std::string(mode) + (simd ? ", simd" : ", scalar");
      EXPECT_EQ(on.stats.samplesSkipped, 0u) << what;
      EXPECT_EQ(on.stats.samples, off.stats.samples) << what;
      EXPECT_EQ(ref::maxChannelDifference(on.img, off.img), 0.0) << what;
    }
}

INSTANTIATE_TEST_SUITE_P(Modes, EmptySpaceSkipping,
                         ::testing::Values("dvr", "dvr-shaded", "iso", "mip"),
                         [](const auto& info) { return test::testName(info.param); });

// A transfer function under which no cell can show: nothing is sampled at
// all (every ray clipped to an empty box of active cells), scalar and in
// packets, and the image is the background (the rays through the volume's
// first cells included, which a box made from no cell once took in).
TEST(EmptySpaceSkipping, NoActiveCellNothingSampled) {
  Volume v = test::gaussianBlob(40, VoxelType::UInt8, 8.0, 255.0);
  Renderer r(v);
  RenderOptions o = optionsFor("dvr", 0, 255);
  o.tf.opacity = {{0, 0}, {255, 0}};
  for (bool simd : {false, true}) {
    o.simd = simd;
    const Rendered run = render(r, Camera::fit(v, 30, 20), o);
    EXPECT_EQ(run.stats.samples, 0u) << "simd " << simd;
    EXPECT_GT(run.stats.samplesSkipped, 0u);
    for (const glm::vec4& p : run.img.rgba) ASSERT_EQ(p, glm::vec4(0)) << "simd " << simd;
  }
}

// value = x index. The isosurface x = 7.8 lies in the first macrocell (x in
// [0, 8]); every cell after it holds only values above 7.8 and is skipped.
// A ray along +x has samples at x = 7.5 and 8.0 around the crossing: the
// crossing belongs to the step that ends at the first sample of a skipped cell.
TEST(EmptySpaceSkipping, IsoCrossingInTheLastStepBeforeASkippedCell) {
  Volume v = test::rampX({40, 33, 33}, VoxelType::UInt8);
  Renderer r(v);
  Camera cam;
  cam.focalPoint = {16, 16, 16};
  cam.position = {-50.2, 16.1, 16.05};
  cam.viewUp = {0, 0, 1};
  for (double T : {7.8, 15.8, 7.3}) {
    RenderOptions o;
    o.mode = "iso";
    o.width = o.height = 33;
    o.isos = {IsoSurface{T, {1, 1, 1}, 1.0f}};
    o.emptySpaceSkipping = false;
    Rendered off = render(r, cam, o);
    o.emptySpaceSkipping = true;
    Rendered on = render(r, cam, o);
    // geometry: a pixel shows the plane x = T iff its ray meets it inside the box
    int wrongOff = 0, wrongOn = 0, covered = 0;
    for (int y = 0; y < o.height; ++y)
      for (int x = 0; x < o.width; ++x) {
        ref::PixelRay ray = ref::imagePointRay(cam, x + 0.5, y + 0.5, o.width, o.height);
        glm::dvec3 p = ray.origin + (T - ray.origin.x) / ray.direction.x * ray.direction;
        // well inside the box's y, z range (a step's worth from its edges)
        bool inside = p.y > 1 && p.y < 31 && p.z > 1 && p.z < 31;
        bool outside = p.y < -1 || p.y > 33 || p.z < -1 || p.z > 33;
        covered += inside;
        auto wrong = [&](const Image& img) {
          float a = img.at(x, y).a;
          return (inside && a != 1.0f) || (outside && a != 0.0f);
        };
        wrongOff += wrong(off.img);
        wrongOn += wrong(on.img);
      }
    EXPECT_GT(covered, 300);
    EXPECT_EQ(wrongOff, 0) << "x = " << T << ", skipping off: pixels disagreeing with the plane";
    EXPECT_EQ(wrongOn, 0) << "x = " << T << ", skipping on: pixels disagreeing with the plane "
                          << "(the crossing between the last sample of an active macrocell and "
                             "the first sample of a skipped one is lost)";
    EXPECT_LE(ref::maxChannelDifference(on.img, off.img), 1e-6) << "x = " << T;
  }
}

// --- early ray termination ------------------------------------------------

TEST(EarlyTermination, SameImageFewerSamples) {
  // a dense ball: rays that reach it become opaque within a few voxels
  Volume v = test::sphereDistance({64, 64, 64}, 22.0);
  Renderer r(v);
  Camera cam = Camera::fit(v, 25, 15);
  auto [lo, hi] = v.range();
  for (const char* mode : {"dvr", "dvr-shaded", "iso"}) {
    RenderOptions o = optionsFor(mode, lo, hi);
    o.tf.colors = {{lo, {0.2f, 0.3f, 0.9f}}, {0.0, {0.9f, 0.8f, 0.3f}}, {hi, {1.0f, 0.3f, 0.2f}}};
    o.tf.opacity = {{lo, 0}, {-0.5, 0}, {2.0, 0.9f}, {hi, 1.0f}};
    o.isos = {IsoSurface{0.0, {0.9f, 0.6f, 0.3f}, 1.0f}, IsoSurface{5.0, {0.3f, 0.6f, 0.9f}, 1.0f}};
    o.earlyTermination = false;
    Rendered off = render(r, cam, o);
    o.earlyTermination = true;
    Rendered on = render(r, cam, o);
    double p = psnr(on.img, off.img);
    std::printf("termination %-10s PSNR on/off %.1f dB, samples %llu on vs %llu off, %llu rays stopped\n",
                mode, p, (unsigned long long)on.stats.samples, (unsigned long long)off.stats.samples,
                (unsigned long long)on.stats.raysTerminatedEarly);
    EXPECT_GE(p, kMinPsnr) << mode;
    EXPECT_LT(on.stats.samples, off.stats.samples) << mode;
    EXPECT_GT(on.stats.raysTerminatedEarly, 1000u) << mode;
    // termination leaves out at most 1 - terminationOpacity of opacity, whose
    // colour is at most 1 unlit, ambient + diffuse + specular = 1.2 lit
    const Material& m = o.material;
    double brightest = o.mode == "dvr" ? 1.0 : m.ambient + m.diffuse + m.specular;
    EXPECT_LE(ref::maxChannelDifference(on.img, off.img),
              (1.0 - o.terminationOpacity) * brightest + 1e-6)
        << mode;
  }
}


// --- Runs of samples in vector lanes ---------------------------------------

// The kernels (eight lanes, and sixteen where the CPU has AVX-512) do the
// scalar code's float operations in the same order: the image, the depths
// and the work must be the same exactly
// (the samples taken and passed over may split otherwise, see below),
// for 8- and 16-bit codes, a dense and a sparse volume, each mode that has one,
// the whole volume and a slab across x (whose stored box begins and ends
// inside the rows: the kernels read each x pair at once, through the aprons),
// and a ray that stops before it is half opaque (the depth stays unset).
// f(lanes, volume, renderer, which) for each vector width the CPU has (8
// lanes, and 16 with AVX-512), 8- and 16-bit codes, and three renderers:
// a dense volume (which 0), a sparse one (1), the dense one in `slab` (2).
template <class F>
void forEachKernelCase(Slab slab, F f) {
  for (int lanes : {8, 16}) {
    if (!simd::kernels(lanes)) continue;
    for (VoxelType type : {VoxelType::UInt8, VoxelType::UInt16})
      for (int which = 0; which < 3; ++which) {
        const Volume v = which == 1 ? blobWithEmptyMargins(type) : test::marschnerLobbVolume(40, type);
        f(lanes, v, Renderer(v, which == 2 ? slab : Slab{}), which);
      }
  }
}

TEST(Simd, SameImageBitForBit) {
  if (!simd::kernels()) GTEST_SKIP() << "this CPU has no AVX2";
  Slab slab;
  slab.axis = 0, slab.begin = 13, slab.end = 27;
  forEachKernelCase(slab, [](int lanes, const Volume& v, const Renderer& r, int which) {
        Camera cam = Camera::fit(v, 25, 15);
        auto [lo, hi] = v.storedRange();
        for (const char* mode : {"dvr", "dvr-shaded", "mip"})
          for (float termination : {RenderOptions{}.terminationOpacity, 0.3f}) {
            RenderOptions o = optionsFor(mode, lo * v.valueScale + v.valueOffset, hi * v.valueScale + v.valueOffset);
            o.stepVoxels = 0.7;
            o.terminationOpacity = termination;
            o.simd = false;
            Rendered off = render(r, cam, o);
            o.simd = true;
            o.simdLanes = lanes;
            Rendered on = render(r, cam, o);
            std::size_t differing = 0;
            for (std::size_t i = 0; i < on.img.rgba.size(); ++i)
              differing += on.img.rgba[i] != off.img.rgba[i] ||
                           !(on.img.depth[i] == off.img.depth[i] ||
                             (std::isinf(on.img.depth[i]) && std::isinf(off.img.depth[i])));
            EXPECT_EQ(differing, 0u) << lanes << " lanes, " << mode << " volume " << which << " termination "
                                     << termination;
            // the kernels judge cells a group of samples at a time (mip by the
            // maximum as it grows, the walk by the maximum where a run began):
            // which positions are sampled and which passed over may differ, not how many
            EXPECT_EQ(on.stats.samples + on.stats.samplesSkipped, off.stats.samples + off.stats.samplesSkipped) << mode;
            EXPECT_EQ(on.stats.raysTerminatedEarly, off.stats.raysTerminatedEarly) << mode;
            EXPECT_GT(on.stats.samples, 0u);
          }
  });
}

// A prepared frame's walks in lanes (simd.h's WalkFn) and one ray after
// another, ray by ray: every field the same, for rays at pixel centres and at
// random positions in and around the image (rays that graze and miss the box),
// from eyes outside and inside the volume, and for rays along an axis: at the
// middle of a power-of-two image of an axis-aligned view a direction
// component is exactly zero (the clip's other branch), with the eye inside
// the box's extent along that axis and outside it, and a ray whose last sample
// lies exactly on the box's face.
TEST(Walks, InLanesTheSameWalks) {
  const simd::Kernels* k = simd::kernels();
  if (!k || !k->walks) GTEST_SKIP() << "no walks in lanes on this CPU";
  Volume v = test::sampleFunction({41, 33, 27}, VoxelType::UInt8, [](glm::dvec3 p) { return 128.0 + p.x; });
  const RenderField field(v, Slab{});
  Camera inside = Camera::fit(v, 20, 10), above = Camera::fit(v, 0, 0), exact = Camera::fit(v, 0, 0);
  inside.dolly(8);
  above.position.z += 40, above.focalPoint.z += 40;  // looking along y past the volume's top
  // the eye at a whole voxel index, so that the middle ray (32, 32) enters at
  // t = 44 and leaves at t = 76 exactly: its last sample lies on the far face
  exact.position = {0, -60, 0}, exact.focalPoint = {0, 0, 0};
  std::mt19937 random(5);
  std::uniform_real_distribution<double> around(-3.0, 67.0);
  int along = 0;  // rays with a zero direction component
  for (const Camera& cam : {Camera::fit(v, 0, 0), Camera::fit(v, 90, 0), Camera::fit(v, 37, 21), inside, above, exact})
    for (double stepVoxels : {1.0, 0.7, 0.37}) {
      RenderOptions o = optionsFor("dvr", 0, 255);
      o.width = o.height = 64;
      o.stepVoxels = stepVoxels;
      o.simd = false;
      const PreparedFrame one(field, cam, o);
      o.simd = true;
      const PreparedFrame lanes(field, cam, o);
      std::vector<double> x, y;
      for (int j = 0; j < 64; ++j)
        for (int i = 0; i < 64; ++i) x.push_back(i + 0.5), y.push_back(j + 0.5);
      for (int i = 0; i <= 64; ++i) x.push_back(i), y.push_back(32), x.push_back(32), y.push_back(i);
      for (int i = 0; i < 4000; ++i) x.push_back(around(random)), y.push_back(around(random));
      for (std::size_t i = 0; i < x.size(); i += 16) {
        const int n = int(std::min<std::size_t>(16, x.size() - i));
        RayWalk a[16], b[16];
        one.walks(&x[i], &y[i], n, a);
        lanes.walks(&x[i], &y[i], n, b);
        for (int j = 0; j < n; ++j) {
          const RayWalk &p = a[j], &q = b[j];
          along += p.direction.x == 0 || p.direction.y == 0 || p.direction.z == 0;
          ASSERT_TRUE(p.first == q.first && p.last == q.last && p.t0 == q.t0 && p.direction == q.direction &&
                      p.origin == q.origin && p.step == q.step && p.previousInside == q.previousInside)
              << "ray at (" << x[i + j] << ", " << y[i + j] << "): first " << p.first << " / " << q.first << ", last "
              << p.last << " / " << q.last << ", t0 " << p.t0 << " / " << q.t0;
        }
      }
    }
  EXPECT_GT(along, 0) << "no ray along an axis: the test misses the clip's other branch";
}

// The kernels hand a ray back to the cell walk where its cells cannot
// contribute, so that the empty space between two objects is passed over, not
// sampled group by group (the image alone would not show the difference).
TEST(Simd, KernelsHandRaysBackToTheWalkAcrossEmptySpace) {
  if (!simd::kernels()) GTEST_SKIP() << "this CPU has no AVX2";
  // two plates across the view, 136 empty voxels apart along it
  Volume v = test::sampleFunction({32, 160, 32}, VoxelType::UInt8,
                                  [](glm::dvec3 p) { return std::fabs(p.y) > 68 ? 255.0 : 0.0; });
  Renderer r(v);
  const Camera cam = Camera::fit(v);
  RenderOptions o = optionsFor("dvr", 0, 255);
  o.simd = false;
  const Rendered walked = render(r, cam, o);
  // the gap is most of each ray that crosses it: the scalar walk passes over it
  ASSERT_GT(walked.stats.samplesSkipped, 2 * walked.stats.samples);
  for (int lanes : {8, 16}) {
    if (!simd::kernels(lanes)) continue;
    o.simd = true, o.simdLanes = lanes;
    const Rendered run = render(r, cam, o);
    // a kernel that kept the ray would sample the whole gap (nothing passed
    // over); handing it back costs at most a group or two at each end of the gap
    EXPECT_GT(double(run.stats.samplesSkipped), 0.85 * double(walked.stats.samplesSkipped)) << lanes << " lanes";
  }
}

// --- Rays as packets ---------------------------------------------------------

bool sameSegment(const RaySegment& a, const RaySegment& b) {
  auto same = [](float x, float y) { return x == y || (std::isinf(x) && std::isinf(y) && (x > 0) == (y > 0)); };
  return a.rgba == b.rgba && same(a.depth, b.depth) && same(a.start, b.start) && a.value == b.value &&
         a.surfaces == b.surfaces;
}

// Batches of any size (a lane per ray, a packet's lanes at a time, the lanes
// past the last ray empty) give each ray
// the segment it gets cast alone, bit for bit, whatever the rays: scattered
// over and beyond the image (rays that miss the volume, rays that end at
// once, long ones beside short ones), across empty space and a slab, 8- and
// 16-bit codes.
TEST(Packets, SameSegmentsAsOneRayAtATime) {
  if (!simd::kernels()) GTEST_SKIP() << "this CPU has no AVX2";
  std::mt19937 random(7);
  std::uniform_real_distribution<double> anywhere(-20.0, 116.0);  // the 96-pixel image and beyond
  Slab slab;
  slab.axis = 2, slab.begin = 11, slab.end = 25;
  forEachKernelCase(slab, [&](int lanes, const Volume& v, const Renderer& r, int which) {
        auto [lo, hi] = v.storedRange();
        for (const char* mode : {"dvr", "dvr-shaded", "mip"}) {
          RenderOptions o = optionsFor(mode, lo * v.valueScale + v.valueOffset, hi * v.valueScale + v.valueOffset);
          o.stepVoxels = 0.6;
          o.simdLanes = lanes;
          const Frame frame = r.prepare(Camera::fit(v, 35, 20), o);
          std::size_t differing = 0, checked = 0;
          RenderStats stats;
          for (int n : {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 31, 64, 150}) {
            const std::size_t count = std::size_t(n);
            std::vector<double> x(count), y(count);
            std::vector<RaySegment> together(count);
            for (int i = 0; i < n; ++i) x[i] = anywhere(random), y[i] = anywhere(random);
            frame.castMany(x.data(), y.data(), n, together.data(), stats);
            for (int i = 0; i < n; ++i, ++checked) differing += !sameSegment(together[i], frame.cast(x[i], y[i], stats));
          }
          EXPECT_EQ(differing, 0u) << lanes << " lanes, " << mode << " volume " << which << " of " << checked;
          EXPECT_GT(stats.samples, 0u);
        }
  });
}

// A mip packet may start from a guess at its rays' maxima (the packet cast
// before it leaves one, PacketAccum::maximumGuess): the guess changes what is
// read, never the result. For packets of neighbouring rays and of rays
// anywhere, through a dense and a sparse volume, guesses at each ray's
// maximum, just above and below it, at the whole numbers around it (cells are
// judged by whole codes) and far off give every ray the maximum and the depth
// it gets with no guess, bit for bit, each position sampled or passed over
// once; and on the dense volume a guess just below every maximum (what a
// neighbour leaves) takes fewer samples. A third volume of blocks of whole
// codes makes maxima on whole numbers common, with cells passed over by a
// guess holding values just above what the first walk found, and rays that
// stop at the top of the range.
TEST(Packets, MipMaximumGuessChangesNothingButTheWork) {
  if (!simd::kernels()) GTEST_SKIP() << "this CPU has no AVX2";
  std::mt19937 random(13);
  std::uniform_real_distribution<double> inImage(0.0, 96.0);
  int guessesAbove = 0;  // guesses above some ray's maximum: that ray is walked again
  std::uint64_t samplesWithout = 0, samplesWith = 0;
  for (int lanes : {8, 16}) {
    if (!simd::kernels(lanes)) continue;
    for (VoxelType type : {VoxelType::UInt8, VoxelType::UInt16})
      for (int which = 0; which < 3; ++which) {
        const Volume v = which == 0   ? test::marschnerLobbVolume(40, type)
                         : which == 1 ? blobWithEmptyMargins(type)
                                      : test::sampleFunction({40, 40, 40}, type, [](glm::dvec3 p) {
                                          const glm::ivec3 b = glm::ivec3(glm::floor((p + 40.0) / 5.0));
                                          // a fifth of the blocks at the top, which stops a ray
                                          return double(std::min(180, 20 + (b.x * 73 + b.y * 151 + b.z * 37) % 200));
                                        });
        const RenderField field(v, Slab{});
        auto [lo, hi] = v.storedRange();
        RenderOptions o = optionsFor("mip", lo * v.valueScale + v.valueOffset, hi * v.valueScale + v.valueOffset);
        o.stepVoxels = 0.6;
        o.simdLanes = lanes;
        const PreparedFrame f(field, Camera::fit(v, 35, 20), o);
        ASSERT_TRUE(f.packetRun && f.simdFrame.cellActive) << "the guess is used where cells are judged";
        const int n = f.packetLanes;
        for (int trial = 0; trial < 30; ++trial) {
          // a block of neighbouring pixels (a packet as cast), or rays anywhere
          double x[simd::kPacketLanes], y[simd::kPacketLanes];
          const double bx = inImage(random), by = inImage(random);
          for (int j = 0; j < n; ++j)
            x[j] = trial % 2 ? inImage(random) : bx + j % 4, y[j] = trial % 2 ? inImage(random) : by + j / 4;
          RayWalk walks[simd::kPacketLanes];
          f.walks(x, y, n, walks);
          struct Run {
            PacketBatch<simd::kPacketLanes> rays;
            simd::PacketAccum out;
          };
          auto run = [&](float guess) {
            Run r;
            RenderStats stats;
            r.rays.prepare(n, {{0, 0, 0, 0}, std::numeric_limits<float>::infinity(), -1, 1});
            for (int j = 0; j < n; ++j) loadRay(f, walks[j], j, stats, r.rays);
            const PacketBatch<simd::kPacketLanes>& B = r.rays;
            const simd::PacketRays P{n, B.ox.data(), B.oy.data(), B.oz.data(), B.dx.data(), B.dy.data(),
                                     B.dz.data(), B.t0.data(), B.first.data(), B.last.data(), f.step};
            r.out = {r.rays.r.data(), r.rays.g.data(), r.rays.b.data(), r.rays.a.data(), r.rays.transmittance.data(),
                     r.rays.depth.data(), r.rays.max.data(), 0, 0, 0, guess};
            f.packetRun(f.simdFrame, P, r.out);
            return r;
          };
          const Run none = run(-1);
          // what a neighbour with the same maxima would leave: fewer samples on the dense volume
          if (which == 0) {
            samplesWithout += none.out.samples;
            samplesWith += run(0.99f * *std::min_element(none.rays.max.begin(), none.rays.max.begin() + n)).out.samples;
          }
          std::vector<float> guesses = {0, float(f.simdFrame.maxCode), -0.5f};
          for (int j = 0; j < n; ++j) {
            const float m = none.rays.max[j];
            for (float g : {m, std::nextafter(m, 1e9f), std::nextafter(m, -1e9f), 1.01f * m, 0.99f * m})
              guesses.push_back(g);
            for (float d : {-1.0f, -0.75f, -0.5f, -0.25f, 0.25f, 0.5f, 0.75f, 1.0f})
              guesses.push_back(m + d), guesses.push_back(std::ceil(m) + d);
          }
          for (float g : guesses) {
            const Run with = run(g);
            for (int j = 0; j < n; ++j) {
              EXPECT_EQ(with.rays.max[j], none.rays.max[j]) << lanes << " lanes, volume " << which << ", guess " << g;
              EXPECT_TRUE(with.rays.depth[j] == none.rays.depth[j] ||
                          (std::isinf(with.rays.depth[j]) && std::isinf(none.rays.depth[j])))
                  << lanes << " lanes, volume " << which << ", guess " << g;
              guessesAbove += g > none.rays.max[j] && none.rays.max[j] > 0;
            }
            EXPECT_EQ(with.out.samples + with.out.skipped, none.out.samples + none.out.skipped) << "guess " << g;
          }
        }
      }
  }
  EXPECT_GT(guessesAbove, 0);
  EXPECT_LT(samplesWith, samplesWithout) << "samples with a guess below every ray's maximum, and without";
}

// Rays that hit geometry go through the packet kernel too, a piece between
// hits at a time (its state carried over each hit): the segment of each is
// the one it gets cast alone, bit for bit. A translucent cut face on a
// clipping plane, a translucent and an opaque triangle through the volume;
// rays with one, two and three hits beside rays with none, in every kernel
// case (the slab's rays also with hits another slab composites).
TEST(Packets, RaysThroughGeometryTheSameAsOneRayAtATime) {
  if (!simd::kernels()) GTEST_SKIP() << "this CPU has no AVX2";
  std::mt19937 random(11);
  std::uniform_real_distribution<double> inImage(0.0, 96.0);
  Slab slab;
  slab.axis = 2, slab.begin = 11, slab.end = 25;
  auto triangle = [](glm::vec3 a, glm::vec3 b, glm::vec3 c, float opacity) {
    TriangleMesh m;
    m.vertices = {a, b, c}, m.triangles = {{0, 1, 2}}, m.color = {0.9f, 0.3f, 0.2f}, m.opacity = opacity;
    return m;
  };
  forEachKernelCase(slab, [&](int lanes, const Volume& v, const Renderer& r, int which) {
    auto [lo, hi] = v.storedRange();
    const auto [boxLo, boxHi] = v.worldBounds();
    const glm::vec3 c((boxLo + boxHi) * 0.5), e((boxHi - boxLo) * 0.5);
    for (const char* mode : {"dvr", "dvr-shaded", "mip"}) {
      RenderOptions o = optionsFor(mode, lo * v.valueScale + v.valueOffset, hi * v.valueScale + v.valueOffset);
      o.stepVoxels = 0.6;
      o.simdLanes = lanes;
      o.geometry.cut.enabled = o.geometry.cut.clip = o.geometry.cut.textured = true;
      o.geometry.cut.point = glm::dvec3(c) + glm::dvec3(0, 0, 0.3 * e.z);
      o.geometry.cut.normal = {0.3, -0.4, 1};
      o.geometry.cut.opacity = 0.4f;
      o.geometry.meshes = {triangle(c + e * glm::vec3(-1.2f, -1, -0.5f), c + e * glm::vec3(1.1f, -0.9f, 0.6f),
                                    c + e * glm::vec3(0, 1.2f, 0.1f), 0.5f),
                           triangle(c + e * glm::vec3(-1.1f, 0.8f, -0.9f), c + e * glm::vec3(1.2f, 1, -0.7f),
                                    c + e * glm::vec3(0.1f, -1.1f, -0.2f), 1)};
      const Camera cam = Camera::fit(v, 35, 20);
      const Frame frame = r.prepare(cam, o);
      RenderOptions bare = o;
      bare.geometry = {};
      const Frame without = r.prepare(cam, bare);
      std::size_t differing = 0, checked = 0, changed = 0;
      RenderStats stats;
      for (int n : {5, 8, 9, 16, 17, 40, 150, 300}) {
        const std::size_t count = std::size_t(n);
        std::vector<double> x(count), y(count);
        std::vector<RaySegment> together(count);
        for (int i = 0; i < n; ++i) x[i] = inImage(random), y[i] = inImage(random);
        frame.castMany(x.data(), y.data(), n, together.data(), stats);
        for (int i = 0; i < n; ++i, ++checked) {
          differing += !sameSegment(together[i], frame.cast(x[i], y[i], stats));
          changed += !sameSegment(together[i], without.cast(x[i], y[i], stats));
        }
      }
      EXPECT_EQ(differing, 0u) << lanes << " lanes, " << mode << " volume " << which << " of " << checked;
      EXPECT_GT(changed, checked / 8) << mode << " volume " << which << ": the geometry must change many rays";
    }
  });
}

// Small spheres scattered through a large empty box, so that the rays cross
// empty blocks of every size between them: packets leaping over the blocks
// give the image of every sample taken, bit for bit, and take far fewer.
TEST(Packets, LeapOverEmptyBlocksAndMissNothing) {
  if (!simd::kernels()) GTEST_SKIP() << "this CPU has no AVX2";
  std::mt19937 random(11);
  std::uniform_real_distribution<double> inBox(-40.0, 40.0), radius(1.5, 6.0);
  std::vector<glm::dvec4> spheres(40);
  for (auto& s : spheres) s = {inBox(random), inBox(random), inBox(random), radius(random)};
  Volume v = test::sampleFunction({96, 96, 96}, VoxelType::UInt8, [&](glm::dvec3 p) {
    double value = 0;
    for (const auto& s : spheres) value = std::max(value, 255.0 * std::clamp(1.0 - glm::length(p - glm::dvec3(s)) / s.w, 0.0, 1.0));
    return value;
  });
  Renderer r(v);
  for (int lanes : {8, 16}) {
    if (!simd::kernels(lanes)) continue;
    for (const char* mode : {"dvr", "dvr-shaded", "mip"})
      for (double azimuth : {0.0, 37.0}) {
        RenderOptions o = optionsFor(mode, 0, 255);
        o.simdLanes = lanes;
        const Camera cam = Camera::fit(v, azimuth, 25);
        o.emptySpaceSkipping = false;
        const Rendered all = render(r, cam, o);
        o.emptySpaceSkipping = true;
        const Rendered leapt = render(r, cam, o);
        EXPECT_EQ(leapt.img.rgba, all.img.rgba) << lanes << " lanes, " << mode << " azimuth " << azimuth;
        EXPECT_EQ(maxDepthDifference(leapt.img, all.img), 0.0) << lanes << " lanes, " << mode;
        EXPECT_LT(3 * leapt.stats.samples, all.stats.samples) << lanes << " lanes, " << mode;
      }
  }
}

}  // namespace
}  // namespace vol2
