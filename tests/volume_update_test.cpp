// Dynamic data update (paper §7.1): new data sent to the casters while a
// frame is in flight preempts it, goes to each caster by the slab scheme,
// and the next complete frame shows only the new data.
#include <gtest/gtest.h>

#include <chrono>
#include <future>
#include <thread>

#include "analytic_volumes.h"
#include "reference_integrator.h"
#include "vol2/vol2.h"

namespace {

using namespace vol2;

RenderOptions options() {
  RenderOptions o;
  o.mode = "dvr";
  o.width = 96, o.height = 80;
  o.tf = TransferFunction::preset("default", -30, 30);
  o.earlyTermination = false;  // each slab stops on its own opacity otherwise
  return o;
}

TEST(VolumeUpdate, TheFrameInFlightIsPreemptedAndShowsOnlyTheNewData) {
  const Volume before = test::sphereDistance({40, 40, 40}, 15);
  const Volume after = test::sphereDistance({40, 40, 40}, 8, {1, 1, 1}, glm::dmat3(1.0), {6, -4, 3});
  const RenderOptions o = options();
  const Camera cam = Camera::fit(before, 30, 20);
  const Image oldImage = Renderer(before).render(cam, o), newImage = Renderer(after).render(cam, o);
  ASSERT_GT(ref::maxChannelDifference(oldImage, newImage), 0.2) << "the two volumes look different";
  for (int slabs : {1, 3}) {
    SCOPED_TRACE(std::to_string(slabs) + " slabs");
    // slab 0's only caster, slow on each of its 80 rows, keeps the frame in
    // flight long enough to update during it
    PipelineShape shape{slabs, 3, slabs, Balance::Rows};
    shape.slowCaster = 0, shape.slowCasterSeconds = 0.01;
    Pipeline p(before, shape);
    EXPECT_LE(ref::maxChannelDifference(p.render(cam, o).image, oldImage), 1.0 / 255);
    auto inFlight = std::async(std::launch::async, [&] { return p.render(cam, o); });
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    ASSERT_EQ(inFlight.wait_for(std::chrono::seconds(0)), std::future_status::timeout) << "the frame is still in flight";
    p.update(after);
    FrameResult preempted = inFlight.get();
    EXPECT_LE(ref::maxChannelDifference(preempted.image, newImage), 1.0 / 255) << "only the new data";
    EXPECT_LE(ref::maxChannelDifference(p.render(cam, o).image, newImage), 1.0 / 255) << "and the frames after";
  }
}

TEST(VolumeUpdate, ANewVolumeOfOtherDimensionsAndRefusedOnes) {
  const Volume first = test::sphereDistance({40, 40, 40}, 15);
  const Volume bigger = test::sphereDistance({56, 48, 64}, 20);
  const RenderOptions o = options();
  const Camera cam = Camera::fit(bigger, 10, 10);
  Pipeline p(first, {3, 2, 2, Balance::Rows});
  p.update(bigger);
  EXPECT_LE(ref::maxChannelDifference(p.render(cam, o).image, Renderer(bigger).render(cam, o)), 1.0 / 255);
  Volume thin = Volume::allocate({8, 8, 2}, VoxelType::UInt8);
  EXPECT_THROW(p.update(thin), InputError) << "too thin for 2 slabs";
  EXPECT_LE(ref::maxChannelDifference(p.render(cam, o).image, Renderer(bigger).render(cam, o)), 1.0 / 255)
      << "a refused update changes nothing";
}

}  // namespace
