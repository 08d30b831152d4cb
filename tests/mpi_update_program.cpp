// Run by mpi_test under mpirun: a dynamic data update across MPI ranks.
// Rank 0 renders with one slow caster (on another rank), sends a new volume
// while the frame is in flight, and exits 0 only if the frame it gets back
// shows the new data alone; the other ranks run their nodes.
#include <chrono>
#include <cstdio>
#include <future>
#include <thread>

#include "analytic_volumes.h"
#include "transport/mpi/world.h"
#include "vol2/vol2.h"

using namespace vol2;

static float maxDifference(const Image& a, const Image& b) {
  if (a.rgba.size() != b.rgba.size()) return 1e9f;
  float d = 0;
  for (std::size_t i = 0; i < a.rgba.size(); ++i)
    for (int c = 0; c < 4; ++c) d = std::max(d, std::abs(a.rgba[i][c] - b.rgba[i][c]));
  return d;
}

int main() {
  mpi::World& world = mpi::World::get();
  const Volume before = test::sphereDistance({40, 40, 40}, 15);
  if (world.rank() != 0) {
    runPipelineWorker(before);
    return 0;
  }
  const Volume after = test::sphereDistance({40, 40, 40}, 8, {1, 1, 1}, glm::dmat3(1.0), {6, -4, 3});
  RenderOptions o;
  o.mode = "dvr";
  o.width = 96, o.height = 80;
  o.tf = TransferFunction::preset("default", -30, 30);
  o.earlyTermination = false;
  const Camera cam = Camera::fit(before, 30, 20);
  const Image newImage = Renderer(after).render(cam, o);
  const int slabs = world.size() - 1;
  PipelineShape shape{slabs, 3, slabs, Balance::Rows};
  shape.slowCaster = 0, shape.slowCasterSeconds = 0.01;  // 80 rows: the frame stays in flight
  bool ok = true;
  {
    Pipeline p(before, shape);
    auto inFlight = std::async(std::launch::async, [&] { return p.render(cam, o); });
    std::this_thread::sleep_for(std::chrono::milliseconds(150));
    const bool wasInFlight = inFlight.wait_for(std::chrono::seconds(0)) == std::future_status::timeout;
    p.update(after);
    const float d = maxDifference(inFlight.get().image, newImage);
    const float next = maxDifference(p.render(cam, o).image, newImage);
    std::printf("in flight %d, preempted frame differs from the new data by %g, the next by %g\n", wasInFlight, d, next);
    ok = wasInFlight && d <= 1.0f / 255 && next <= 1.0f / 255;
  }
  return ok ? 0 : 1;
}
