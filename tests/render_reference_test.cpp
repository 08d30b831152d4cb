// The renderer against the reference integrator (tests/reference_integrator.h):
// the same optical model computed slowly in doubles from the physical values,
// with no tables, no precomputed normals and no macrocells. Three kinds of
// comparison:
//
//  * Converged: the renderer as a user runs it (every speed-up on) against the
//    reference with a step eight times finer and, for analytic volumes, the
//    exact gradient of the function the voxels sample. This is the model's
//    answer, so it holds only where the data is smooth enough for the
//    renderer's step and normals (a Gaussian; the Marschner-Lobb signal and
//    the MR head unshaded).
//  * Same samples: the renderer with normals computed at the sample against
//    the reference at the renderer's own sample positions with the same
//    central-difference gradient (one voxel each side): what is left is the
//    implementation (compositing, crossings, lighting, placement) and the
//    quantization of values and TF. Any volume.
//  * A plane: a linear field, whose normal is known everywhere, shaded with
//    the Phong terms computed here from first principles.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "analytic_volumes.h"
#include "reference_integrator.h"
#include "test_support.h"
#include "vol2/io.h"
#include "vol2/renderer.h"

namespace vol2 {
namespace {

constexpr double kMinPsnr = 40.0;

// A translucent TF with colour changing along the range: nothing below 15%.
TransferFunction translucent(double lo, double hi, float maxAlpha) {
  auto at = [&](double f) { return lo + f * (hi - lo); };
  TransferFunction tf;
  tf.colors = {{lo, {0.2f, 0.3f, 0.9f}}, {at(0.5), {0.9f, 0.8f, 0.3f}}, {hi, {1.0f, 0.3f, 0.2f}}};
  tf.opacity = {{lo, 0}, {at(0.15), 0}, {hi, maxAlpha}};
  return tf;
}

RenderOptions optionsFor(const std::string& mode, const Volume& v, int size) {
  auto [lo, hi] = v.range();
  RenderOptions o;
  o.mode = mode;
  o.width = o.height = size;
  o.tf = translucent(lo, hi, 0.25f);
  o.isos = {IsoSurface{lo + 0.35 * (hi - lo), {0.9f, 0.6f, 0.3f}, 0.6f},
            IsoSurface{lo + 0.7 * (hi - lo), {0.3f, 0.6f, 0.9f}, 1.0f}};
  return o;
}

double compare(const Volume& v, const Camera& cam, const RenderOptions& o, const ref::Settings& s,
               const std::string& what) {
  Image got = Renderer(v).render(cam, o);
  Image want = ref::render(v, cam, o, s);
  double p = psnr(got, want);
  double lit = 0;  // how much the image shows: two blank images would agree trivially
  for (const auto& px : want.rgba) lit += px.a > 0.05f ? 1 : 0;
  std::printf("%-34s %-10s %-7s PSNR %6.1f dB, max channel difference %.3f, %2.0f%% covered\n",
              what.c_str(), o.mode.c_str(), voxelTypeName(v.type), p,
              ref::maxChannelDifference(got, want), 100.0 * lit / want.rgba.size());
  EXPECT_GT(lit, 0.05 * want.rgba.size()) << what << " " << o.mode << ": the view shows too little";
  return p;
}

// The reference at the renderer's own samples, with its at-sample gradient.
ref::Settings sameSamples() {
  ref::Settings s;
  s.refine = 1;
  s.gradientDelta = 1.0;
  return s;
}

// --- the analytic volumes -------------------------------------------------

constexpr double kSigma = 8.0, kPeak = 255.0;
Volume gaussian(VoxelType t) { return test::gaussianBlob(48, t, kSigma, kPeak); }
glm::dvec3 gaussianGradient(glm::dvec3 p) {
  return -kPeak * std::exp(-glm::dot(p, p) / (2 * kSigma * kSigma)) * p / (kSigma * kSigma);
}
Volume lobb(VoxelType t) { return test::marschnerLobbVolume(41, t); }

using Param = std::tuple<VoxelType, std::string>;
std::string paramName(const ::testing::TestParamInfo<Param>& info) {
  return std::string(voxelTypeName(std::get<0>(info.param))) + "_" + test::testName(std::get<1>(info.param));
}
const auto kTypes = ::testing::Values(VoxelType::Float32, VoxelType::UInt8);
const auto kModes = ::testing::Values("dvr", "dvr-shaded", "iso");

class GaussianConverged : public ::testing::TestWithParam<Param> {};
TEST_P(GaussianConverged, PsnrAtLeast40dB) {
  auto [type, mode] = GetParam();
  Volume v = gaussian(type);
  ref::Settings s;  // a step of h/8, and the exact gradient
  s.analyticGradient = gaussianGradient;
  EXPECT_GE(compare(v, Camera::fit(v, 30, 20), optionsFor(mode, v, 96), s, "gaussian-48 converged"),
            kMinPsnr);
}
INSTANTIATE_TEST_SUITE_P(Modes, GaussianConverged, ::testing::Combine(kTypes, kModes), paramName);

class GaussianSameSamples : public ::testing::TestWithParam<Param> {};
TEST_P(GaussianSameSamples, PsnrAtLeast40dB) {
  auto [type, mode] = GetParam();
  Volume v = gaussian(type);
  RenderOptions o = optionsFor(mode, v, 96);
  o.precomputedNormals = false;
  EXPECT_GE(compare(v, Camera::fit(v, 30, 20), o, sameSamples(), "gaussian-48 same samples"), kMinPsnr);
}
INSTANTIATE_TEST_SUITE_P(Modes, GaussianSameSamples, ::testing::Combine(kTypes, kModes), paramName);

// Marschner-Lobb at 41^3 is close to its Nyquist rate: unshaded DVR still
// converges, shading and isosurfaces depend on the gradient estimator and
// the step, so they are compared at the renderer's own samples.
class LobbConverged : public ::testing::TestWithParam<VoxelType> {};
TEST_P(LobbConverged, DvrPsnrAtLeast40dB) {
  Volume v = lobb(GetParam());
  EXPECT_GE(compare(v, Camera::fit(v, 30, 20), optionsFor("dvr", v, 96), ref::Settings{},
                    "marschner-lobb-41 converged"),
            kMinPsnr);
}
INSTANTIATE_TEST_SUITE_P(Types, LobbConverged, kTypes,
                         [](const auto& info) { return std::string(voxelTypeName(info.param)); });

class LobbSameSamples : public ::testing::TestWithParam<Param> {};
TEST_P(LobbSameSamples, PsnrAtLeast40dB) {
  auto [type, mode] = GetParam();
  Volume v = lobb(type);
  RenderOptions o = optionsFor(mode, v, 96);
  o.precomputedNormals = false;
  EXPECT_GE(compare(v, Camera::fit(v, 30, 20), o, sameSamples(), "marschner-lobb-41 same samples"),
            kMinPsnr)
      << "(the signal reaches the box faces: see PlaneShading.NormalComputedAtTheSample)";
}
INSTANTIATE_TEST_SUITE_P(Modes, LobbSameSamples, ::testing::Combine(kTypes, kModes), paramName);

// Anisotropic voxels in a rotated frame, the eye close: the world/index
// mapping of samples, steps and gradients all matter.
TEST(ReferenceAnalytic, AnisotropicRotatedGaussian) {
  const double sigma = 7.0, peak = 100.0;
  const glm::dvec3 centre(3, 1, -2);
  Volume v = test::sampleFunction(
      {48, 40, 32}, VoxelType::Float32,
      [&](glm::dvec3 p) { return peak * std::exp(-glm::dot(p - centre, p - centre) / (2 * sigma * sigma)); },
      {0.8, 1.0, 1.3}, test::rotation({2, -1, 1}, 40.0), centre);
  Camera cam = Camera::fit(v, -50, 15, 1.4);
  ref::Settings converged;
  converged.analyticGradient = [&](glm::dvec3 p) {
    glm::dvec3 d = p - centre;
    return -peak * std::exp(-glm::dot(d, d) / (2 * sigma * sigma)) * d / (sigma * sigma);
  };
  for (const char* mode : {"dvr", "dvr-shaded", "iso"}) {
    RenderOptions o = optionsFor(mode, v, 96);
    EXPECT_GE(compare(v, cam, o, converged, "gaussian-anisotropic converged"), kMinPsnr) << mode;
    o.precomputedNormals = false;
    EXPECT_GE(compare(v, cam, o, sameSamples(), "gaussian-anisotropic same samples"), kMinPsnr) << mode;
  }
}

// --- a real data set ------------------------------------------------------

TEST(ReferenceData, MrHead) {
  std::string path = test::dataPath("mr_head_metaimage/HeadMRVolume.mhd");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no data set at " << path;
  Volume v = readVolume(path);
  ASSERT_EQ(v.dims, glm::ivec3(48, 62, 42));
  Camera cam = Camera::fit(v, 40, 10);
  auto [lo, hi] = v.range();
  for (const char* mode : {"dvr", "dvr-shaded", "iso"}) {
    RenderOptions o = optionsFor(mode, v, 112);
    o.tf = translucent(lo, hi, 0.15f);
    o.isos = {IsoSurface{lo + 0.3 * (hi - lo), {0.9f, 0.7f, 0.6f}, 1.0f}};
    double converged = compare(v, cam, o, ref::Settings{}, "HeadMRVolume converged");
    // A noisy isosurface has sheets thinner than the renderer's step, which
    // only the finer reference sees: that comparison is shown, not required.
    if (o.mode != "iso") EXPECT_GE(converged, kMinPsnr) << mode;
    o.precomputedNormals = false;
    EXPECT_GE(compare(v, cam, o, sameSamples(), "HeadMRVolume same samples"), kMinPsnr) << mode;
  }
}

// --- a plane --------------------------------------------------------------

// value = g . world: every sample has the world gradient g, so the normal is
// n = -g/|g| (turned to face the viewer) everywhere, including at the faces
// of the box. With one colour for the whole TF, a dvr-shaded pixel's colour
// over its opacity is the lit colour, and an isosurface pixel is the lit
// surface colour times the surface's opacity.
struct PlaneScene {
  glm::dvec3 g{0.3, -0.5, 0.8};
  glm::dvec3 centre{1, 2, 3};
  Volume v = test::sampleFunction({40, 36, 32}, VoxelType::Float32,
                                  [this](glm::dvec3 p) { return glm::dot(p, g); }, {0.8, 1.0, 1.25},
                                  test::rotation({1, 2, 3}, 30.0), centre);
  Camera cam = Camera::fit(v, 30, 20, 1.6);
  std::vector<Light> lights{Light{{0.3, 0.5, 1.0}, 0.8f}, Light{{-1, 0, 0.2}, 0.4f}};
  Material m;

  // Phong, from the camera's axes and the lights' camera-space directions
  glm::dvec3 lit(glm::dvec3 colour) const {
    glm::dvec3 f = glm::normalize(cam.focalPoint - cam.position);
    glm::dvec3 r = glm::normalize(glm::cross(f, cam.viewUp)), u = glm::cross(r, f);
    glm::dvec3 view = -f, n = -glm::normalize(g);
    if (glm::dot(n, view) < 0) n = -n;
    double diffuse = 0, specular = 0;
    for (const Light& l : lights) {
      glm::dvec3 L = glm::normalize(l.direction.x * r + l.direction.y * u - l.direction.z * f);
      glm::dvec3 H = glm::normalize(L + view);
      diffuse += l.intensity * std::max(0.0, glm::dot(n, L));
      specular += l.intensity * std::pow(std::max(0.0, glm::dot(n, H)), double(m.shininess));
    }
    return colour * (m.ambient + m.diffuse * diffuse) + m.specular * specular;
  }
};

void expectPlaneShading(bool precomputedNormals, double tolerance) {
  PlaneScene s;
  const glm::dvec3 colour(0.8, 0.6, 0.4);
  auto [lo, hi] = s.v.range();
  for (const char* mode : {"iso", "dvr-shaded"}) {
    RenderOptions o;
    o.mode = mode;
    o.width = o.height = 96;
    o.lights = s.lights;
    o.precomputedNormals = precomputedNormals;
    const float opacity = 0.7f;
    o.isos = {IsoSurface{glm::dot(s.g, s.centre), glm::vec3(colour), opacity}};
    o.tf.colors = {{lo, glm::vec3(colour)}, {hi, glm::vec3(colour)}};
    o.tf.opacity = {{lo, 0.02f}, {hi, 0.02f}};
    Image img = Renderer(s.v).render(s.cam, o);
    const glm::dvec3 want = s.lit(colour);
    int shown = 0, wrong = 0;
    double worst = 0;
    for (const auto& px : img.rgba) {
      if (px.a < 0.05f) continue;
      ++shown;
      // iso: one crossing per ray, so alpha is the surface's opacity
      if (o.mode == "iso" && std::fabs(px.a - opacity) > 1e-5) ++wrong;
      glm::dvec3 rgb = glm::dvec3(px) / double(px.a);
      double err = glm::length(rgb - want) / std::sqrt(3.0);
      worst = std::max(worst, err);
      if (!(err <= tolerance)) ++wrong;
    }
    std::printf("plane %-10s normals %-11s: %d pixels, worst colour error %.4f (tolerance %.4f)\n", mode,
                precomputedNormals ? "precomputed" : "at sample", shown, worst, tolerance);
    EXPECT_GT(shown, 1000) << mode;
    EXPECT_EQ(wrong, 0) << mode << ": pixels not lit as the plane's analytic normal predicts ("
                        << (o.mode == "iso" ? "or alpha not the surface opacity" : "") << "); worst "
                        << worst;
  }
}

// Quantized normals (255 x 255 octahedral cells, about 0.5 degree) move the
// lit colour by up to a few thousandths at a shininess of 20.
TEST(PlaneShading, PrecomputedNormals) { expectPlaneShading(true, 0.01); }

// Computed at the sample, the gradient of a linear field is exact: nothing
// but float rounding should remain, also within a voxel of the box faces.
// (Fails while the renderer's at-sample gradient clamps p +- 1 voxel into the
// box and still divides by 2: within a voxel of a face the component across
// the face is up to halved and the normal tilts; the precomputed normals take
// one-sided differences there and are right.)
TEST(PlaneShading, NormalComputedAtTheSample) { expectPlaneShading(false, 2e-3); }

// The model: a sample without gradient (homogeneous material) gets neither
// diffuse nor specular light, only the ambient term. A uniform volume seen
// through a TF of one colour must therefore show colour * ambient * alpha.
TEST(Shading, ZeroGradientIsLitAsFacingTheLight) {
  Volume v = test::sampleFunction({24, 24, 24}, VoxelType::UInt8, [](glm::dvec3) { return 100.0; });
  Camera cam = Camera::fit(v, 20, 10);
  const glm::vec3 colour(0.8f, 0.6f, 0.4f);
  for (bool precomputed : {true, false}) {
    RenderOptions o;
    o.mode = "dvr-shaded";
    o.width = o.height = 64;
    o.precomputedNormals = precomputed;
    o.tf.colors = {{0, colour}, {255, colour}};
    o.tf.opacity = {{0, 0.05f}, {255, 0.05f}};
    Image img = Renderer(v).render(cam, o);
    Image want = ref::render(v, cam, o);
    int shown = 0, wrong = 0;
    glm::vec3 seen(0);
    for (const auto& px : img.rgba) {
      if (px.a < 0.05f) continue;
      ++shown;
      seen = glm::vec3(px) / px.a;
      if (glm::length(seen - colour * (o.material.ambient + o.material.diffuse)) > 1e-3f) ++wrong;
    }
    EXPECT_GT(shown, 500);
    EXPECT_EQ(wrong, 0) << (precomputed ? "precomputed normals" : "gradient at the sample")
                        << ": zero-gradient samples are lit as if facing the light (ambient + diffuse, "
                        << "no highlight), so uniform material does not speckle dark; got colour/alpha ("
                        << seen.r << ", " << seen.g << ", " << seen.b << ")";
    double sumA = 0, sumB = 0, sumAa = 0, sumBa = 0;
    for (std::size_t i = 0; i < img.rgba.size(); ++i)
      sumA += img.rgba[i].r, sumB += want.rgba[i].r, sumAa += img.rgba[i].a, sumBa += want.rgba[i].a;
    EXPECT_GE(psnr(img, want), kMinPsnr) << "against the reference; red " << sumA << " vs " << sumB
                                         << ", alpha " << sumAa << " vs " << sumBa;
  }
}

}  // namespace
}  // namespace vol2
