// The transfer tables a renderer keeps from frame to frame: the frames of a
// moving camera share them, a change of what they are made from makes new
// ones, and whichever frame made them, the cells they mark active are those a
// brute-force look at each cell's codes finds.
#include <gtest/gtest.h>

#include "analytic_volumes.h"
#include "render/prepared_frame.h"
#include "render/render_field.h"

namespace vol2 {
namespace {

RenderOptions rampFrom(double opaqueFrom, const std::string& mode = "dvr") {
  RenderOptions o;
  o.mode = mode;
  o.width = o.height = 32;
  o.tf.colors = {{0, {1, 1, 1}}, {255, {1, 1, 1}}};
  o.tf.opacity = {{0, 0}, {opaqueFrom, 0}, {255, 0.5f}};
  return o;
}

// cell i may contribute: some bin between its lowest and highest code has opacity
bool activeByBruteForce(const PreparedFrame& f, std::size_t i) {
  const Macrocells& c = f.field.cells();
  for (int b = f.lutBin(c.lo[i]); b <= f.lutBin(c.hi[i]); ++b)
    if (f.lut[b].a > 0) return true;
  return false;
}

std::size_t cellsJudgedWrong(const PreparedFrame& f) {
  std::size_t wrong = 0;
  for (std::size_t i = 0; i < f.field.cells().lo.size(); ++i) wrong += f.cellActive(i) != activeByBruteForce(f, i);
  return wrong;
}

TEST(TransferTables, SharedWhileOnlyTheCameraMovesNewForANewTransferFunctionStepOrMode) {
  // values rise along x: cells at low x are transparent under a ramp from 128
  const Volume v = test::sampleFunction({64, 24, 24}, VoxelType::UInt8,
                                        [](glm::dvec3 p) { return 4.0 * (p.x + 32); });
  const RenderField field(v, Slab{});
  const Camera cam = Camera::fit(v);
  const PreparedFrame first(field, cam, rampFrom(128));
  const PreparedFrame moved(field, Camera::fit(v, 40, 10), rampFrom(128));
  EXPECT_EQ(moved.lut, first.lut);  // the same tables, not made again

  // each frame below follows one that differs from it in a single input
  const PreparedFrame lower(field, cam, rampFrom(40));  // the transfer function
  EXPECT_NE(lower.lut, moved.lut);
  const PreparedFrame back(field, cam, rampFrom(128));
  RenderOptions finer = rampFrom(128);
  finer.stepVoxels = RenderOptions{}.stepVoxels / 2;
  const PreparedFrame stepped(field, cam, finer);  // the step
  EXPECT_NE(stepped.lut, back.lut);
  EXPECT_LT(stepped.lut[4000].a, back.lut[4000].a);  // less opacity per shorter step
  const PreparedFrame again(field, cam, rampFrom(128));
  const PreparedFrame mip(field, cam, rampFrom(128, "mip"));  // the mode
  EXPECT_NE(mip.lut, again.lut);

  // each frame's cells follow its own transfer function, made or reused
  for (const PreparedFrame* f : {&first, &moved, &lower, &back, &stepped, &again}) EXPECT_EQ(cellsJudgedWrong(*f), 0u);
  std::size_t activeFirst = 0, activeLower = 0;
  for (std::size_t i = 0; i < field.cells().lo.size(); ++i)
    activeFirst += first.cellActive(i), activeLower += lower.cellActive(i);
  EXPECT_LT(activeFirst, activeLower);  // the lower ramp shows more of the volume
  EXPECT_GT(activeFirst, 0u);
  for (std::size_t i = 0; i < field.cells().lo.size(); ++i) EXPECT_TRUE(mip.cellActive(i));
}

}  // namespace
}  // namespace vol2
