// The light per normal direction and the shading table built from it: Blinn-
// Phong against its formula, the table against the light it packs, and the
// cache shared by a renderer's casters against a change of view.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "render/normal_code.h"
#include "render/shading_table.h"
#include "render/simd.h"

namespace vol2 {
namespace {

Lighting headlight(glm::vec3 towardsEye, float shininess = 20) {
  Lighting l(glm::normalize(towardsEye), shininess);
  l.add(l.viewDir, 1.0f);
  return l;
}

TEST(Lighting, BlinnPhongOfAUnitNormalTwoSided) {
  const Lighting l = headlight({0, 0, 1});
  // facing the light and the eye: full diffuse, full highlight
  EXPECT_FLOAT_EQ(l.at({0, 0, 1}).x, 1.0f);
  EXPECT_FLOAT_EQ(l.at({0, 0, 1}).y, 1.0f);
  // 60 degrees off: cos for diffuse, cos^shininess for the highlight (the
  // halfway vector of a headlight is the light itself)
  const glm::vec3 tilted(std::sin(1.0471976f), 0, std::cos(1.0471976f));
  EXPECT_NEAR(l.at(tilted).x, 0.5f, 1e-6);
  EXPECT_NEAR(l.at(tilted).y, std::pow(0.5f, 20.0f), 1e-9);
  // the back of a surface is lit as its front
  EXPECT_FLOAT_EQ(l.at(-tilted).x, l.at(tilted).x);
  // edge on: no light
  EXPECT_NEAR(l.at({1, 0, 0}).x, 0.0f, 1e-7);
  EXPECT_NEAR(l.at({1, 0, 0}).y, 0.0f, 1e-7);
  // shininess 0: the highlight is 1 wherever the normal does not face away
  EXPECT_FLOAT_EQ(headlight({0, 0, 1}, 0).at(tilted).y, 1.0f);
  // whole and fractional shininess alike (whole numbers by squaring): cos^s
  for (float s : {1.0f, 2.0f, 7.0f, 20.0f, 64.0f, 7.5f, 0.3f}) {
    const float expected = std::pow(tilted.z, s);
    EXPECT_NEAR(headlight({0, 0, 1}, s).at(tilted).y, expected, 1e-6f * expected) << s;
  }
}

// A code's direction encodes back to that direction (the nearest cell: one
// cell off is 0.5-1 degree), and any unit vector lands within half a cell's
// diagonal of its code's direction: under a degree where the fold makes the
// cells largest (rounding down instead: up to two).
TEST(NormalCode, EncodesEachDirectionToTheNearestCell) {
  for (int code = 0; code < normal_code::kCount; ++code) {
    const glm::vec3 d = normal_code::decode(std::uint16_t(code));
    const glm::vec3 back = normal_code::decode(normal_code::encode(d));
    ASSERT_GT(glm::dot(d, back), std::cos(1e-3f)) << code;
  }
  std::uint32_t seed = 7;
  auto uniform = [&] { return (seed = seed * 1664525u + 1013904223u) / 4294967296.0f * 2 - 1; };
  float worst = 1;
  for (int i = 0; i < 200000; ++i) {
    glm::vec3 n(uniform(), uniform(), uniform());
    if (glm::length(n) < 1e-3f) continue;
    n = glm::normalize(n);
    worst = std::min(worst, glm::dot(n, normal_code::decode(normal_code::encode(n))));
  }
  EXPECT_GT(worst, std::cos(1.0f * 3.14159265f / 180));
  EXPECT_EQ(normal_code::encode(glm::vec3(0)), normal_code::kZero);
}

// The normals kernels (simd.h's NormalFn) give the codes of the scalar
// encode for the gradients a volume has (differences of whole codes, halved
// or not, through a voxel-to-world matrix: a shear and unequal spacings
// here), for random ones, for zero and for directions on the cells' edges
// (where rounding half up decides).
TEST(NormalCode, LanesEncodeAsTheScalarEncode) {
  const glm::mat3 m(glm::vec3(1.0f / 0.7f, 0, 0), glm::vec3(0.2f, 1, 0), glm::vec3(0, -0.1f, 1.0f / 2.5f));
  std::vector<float> gx, gy, gz;
  for (int x = -6; x <= 6; ++x)
    for (int y = -6; y <= 6; ++y)
      for (int z = -6; z <= 6; ++z)
        for (float half : {1.0f, 0.5f}) gx.push_back(x * half), gy.push_back(y), gz.push_back(z * half);
  std::uint32_t seed = 11;
  auto uniform = [&] { return (seed = seed * 1664525u + 1013904223u) / 4294967296.0f * 2 - 1; };
  for (int i = 0; i < 20000; ++i) gx.push_back(300 * uniform()), gy.push_back(uniform()), gz.push_back(uniform() * 1e-3f);
  for (int i = 0; i < 254; ++i)  // x / l1 on a cell's edge: u = i + 0.5 before rounding
    gx.push_back(-((i + 0.5f) / 254 * 2 - 1)), gy.push_back(0), gz.push_back(-(1 - std::fabs((i + 0.5f) / 254 * 2 - 1)));
  while (gx.size() < std::size_t(simd::wholeGroups(int(gx.size())))) gx.push_back(0), gy.push_back(0), gz.push_back(0);
  const glm::mat3 identity(1.0f);
  int kernelsTried = 0;
  for (int lanes : {8, 16}) {
    const simd::Kernels* k = simd::kernels(lanes);
    if (!k) continue;
    ++kernelsTried;
    for (const glm::mat3* toWorld : {&m, &identity}) {
      std::vector<int> codes(gx.size());
      k->normals(&(*toWorld)[0][0], gx.data(), gy.data(), gz.data(), int(gx.size()), codes.data());
      for (std::size_t i = 0; i < gx.size(); ++i) {
        const glm::vec3 g(gx[i], gy[i], gz[i]);
        const int expected = g == glm::vec3(0) ? normal_code::kZero : normal_code::encode(-(*toWorld * g));
        ASSERT_EQ(codes[i], expected) << lanes << " lanes, gradient " << g.x << " " << g.y << " " << g.z;
      }
    }
  }
  if (kernelsTried == 0) GTEST_SKIP() << "this CPU has no AVX2";
}

TEST(ShadingTable, PacksTheLightOfEveryCodeWithinHalfAUnit) {
  const Lighting l = headlight({0.3f, -0.5f, 0.8f});
  const ShadingTable t = ShadingTable::build(l);
  ASSERT_EQ(t.packed.size(), 0x10000u);
  float top = ShadingTable::kNoGradientLight.x;  // (codes without a direction)
  for (int code = 0; code < normal_code::kCount; ++code) {
    glm::vec2 light = l.at(normal_code::decode(std::uint16_t(code)));
    top = std::max({top, light.x, light.y});
  }
  EXPECT_FLOAT_EQ(t.scale * 65535.0f, top);
  for (int code = 0; code < 0x10000; ++code) {
    const glm::vec2 light = code < normal_code::kCount ? l.at(normal_code::decode(std::uint16_t(code)))
                                                       : ShadingTable::kNoGradientLight;
    const float diffuse = float(t.packed[std::size_t(code)] & 0xFFFF) * t.scale;
    const float specular = float(t.packed[std::size_t(code)] >> 16) * t.scale;
    ASSERT_NEAR(diffuse, light.x, 0.5f * t.scale * 1.0001f) << code;
    ASSERT_NEAR(specular, light.y, 0.5f * t.scale * 1.0001f) << code;
  }
}

// The table is built in vector lanes where the CPU has them: the same
// float operations as Lighting::at, so the very same table, for one light or
// several, any whole shininess (0 too); a fractional one is lit one by one.
TEST(ShadingTable, BuiltInLanesTheSameAsOneByOne) {
  Lighting two(glm::normalize(glm::vec3(-0.2f, 0.7f, 0.4f)), 7);
  two.add(two.viewDir, 0.6f);
  two.add(glm::normalize(glm::vec3(1, -1, 0.5f)), 0.9f);
  const Lighting lightings[] = {headlight({0.3f, -0.5f, 0.8f}), headlight({0, 0, -1}, 0), headlight({1, 2, 3}, 1),
                                headlight({-1, 0.2f, 0}, 64), headlight({0.3f, 0.3f, 0.3f}, 7.5f), two};
  int compared = 0;
  for (int lanes : {8, 16}) {
    const simd::Kernels* k = simd::kernels(lanes);
    if (!k) continue;  // (AVX-512 where the CPU has it)
    for (const Lighting& l : lightings) {
      const ShadingTable inLanes = ShadingTable::build(l, k), oneByOne = ShadingTable::build(l, nullptr);
      EXPECT_EQ(inLanes.scale, oneByOne.scale) << lanes << " lanes, shininess " << l.shininess;
      EXPECT_TRUE(inLanes.packed == oneByOne.packed) << lanes << " lanes, shininess " << l.shininess;
      ++compared;
    }
  }
  if (compared == 0) GTEST_SKIP() << "this CPU has no AVX2";
}

TEST(ShadingTables, OneTableWhileTheLightsStayANewOneWhenTheyMove) {
  ShadingTables cache;
  const Lighting a = headlight({0, 0, 1}), b = headlight({0, 1, 1});
  auto first = cache.get(a);
  EXPECT_EQ(cache.get(a), first);  // the same view: the same table, not built again
  auto moved = cache.get(b);
  EXPECT_NE(moved, first);
  // the moved light shows in the table: the code facing the new light is brightest
  const std::uint16_t facingB = normal_code::encode(b.viewDir);
  EXPECT_GT(moved->packed[facingB] & 0xFFFF, first->packed[facingB] & 0xFFFF);
  EXPECT_EQ(cache.get(a)->packed, first->packed);  // and back
}

}  // namespace
}  // namespace vol2
