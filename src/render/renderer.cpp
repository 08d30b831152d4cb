#include "vol2/renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/parallel_for.h"
#include "render/core_function.h"
#include "render/line_drawing.h"
#include "render/prepared_frame.h"
#include "render/ray_blocks.h"
#include "render/render_field.h"

namespace vol2 {

using Clock = std::chrono::steady_clock;
static double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

RenderStats& RenderStats::operator+=(const RenderStats& o) {
  rays += o.rays;
  samples += o.samples;
  samplesSkipped += o.samplesSkipped;
  raysTerminatedEarly += o.raysTerminatedEarly;
  return *this;
}

std::string RenderStats::toJson() const {
  nlohmann::json j{{"rays", rays},
                   {"samples", samples},
                   {"samples_skipped", samplesSkipped},
                   {"rays_terminated_early", raysTerminatedEarly},
                   {"seconds", seconds},
                   {"prepare_seconds", prepareSeconds}};
  return j.dump();
}

Frame::Frame(std::shared_ptr<const PreparedFrame> p) : p_(std::move(p)) {}
Frame::~Frame() = default;
RaySegment Frame::cast(double x, double y, RenderStats& stats) const { return p_->cast(x, y, stats); }
void Frame::castMany(const double* x, const double* y, int n, RaySegment* out, RenderStats& stats) const {
  p_->castMany(x, y, n, out, stats);
}
const RenderOptions& Frame::options() const { return p_->options; }
const Camera& Frame::camera() const { return p_->camera; }
Compositing Frame::compositing() const { return p_->compositing; }

Renderer::Renderer(const Volume& volume, const Slab& slab)
    : field_(std::make_unique<RenderField>(volume, slab)) {}

std::vector<Slab> Slab::split(const glm::ivec3& dims, int count, int axis) {
  int planes = dims[axis] - 1;  // sample coordinates run over [0, planes]
  count = std::clamp(count, 1, std::max(1, planes));
  std::vector<Slab> out;
  for (int s = 0; s < count; ++s) {
    auto boundary = [&](int i) {
      int b = int(std::lround(double(i) * planes / count));
      int snapped = (b + Macrocells::kCell / 2) / Macrocells::kCell * Macrocells::kCell;
      // keep boundaries on macrocell planes unless that empties a slab
      return planes / count >= Macrocells::kCell ? std::min(snapped, planes) : b;
    };
    Slab slab;
    slab.axis = axis;
    slab.begin = boundary(s);
    slab.end = s + 1 == count ? -1 : boundary(s + 1);
    out.push_back(slab);
  }
  return out;
}
Renderer::~Renderer() = default;
Renderer::Renderer(Renderer&&) noexcept = default;
Renderer& Renderer::operator=(Renderer&&) noexcept = default;

std::size_t Renderer::bytes() const { return field_->bytes(); }
double Renderer::bytesPerVoxel() const { return double(bytes()) / double(field_->voxelCount()); }
std::vector<std::string> Renderer::modes() { return CoreRegistry::instance().names(); }
Compositing Renderer::compositingOf(const std::string& mode) {
  const CoreEntry* e = CoreRegistry::instance().find(mode);
  return e ? e->compositing : Compositing::Over;
}

Frame Renderer::prepare(const Camera& camera, const RenderOptions& options) const {
  return Frame(std::make_shared<const PreparedFrame>(*field_, camera, options));
}

Image Renderer::render(const Camera& camera, const RenderOptions& options, RenderStats* stats) const {
  auto t0 = Clock::now();
  PreparedFrame frame(*field_, camera, options);
  double prepared = since(t0);
  Image img(options.width, options.height);
  // Tiles of 64x64 pixels (the pipeline's squares) keep neighbouring rays,
  // and the bricks they read, together: against 16x16 ones, 2 threads at
  // 512x512, ml512 mip 102 -> 90 ms, ml512 dvr 35.5 -> 33.5, blobs256 dvr
  // 17.6 -> 16.0, ironProt dvr 10.3 -> 9.7 (the same rays: the same image).
  // Smaller ones (down to 16) where that leaves fewer than four a thread.
  std::vector<RenderStats> perThread(threadCount(options.threads));
  auto across = [](int pixels, int side) { return (pixels + side - 1) / side; };
  auto tiles = [&](int side) { return across(options.width, side) * across(options.height, side); };
  int side = 64;
  while (side > 16 && std::size_t(tiles(side)) < 4 * perThread.size()) side /= 2;
  const int tilesX = across(options.width, side);
  parallelFor(tiles(side), options.threads, [&](int tile, unsigned worker) {
    RenderStats st;  // on this thread's stack: the workers' counters share no cache line
    int x0 = (tile % tilesX) * side, y0 = (tile / tilesX) * side;
    castInBlocks(
        x0, y0, std::min(x0 + side, options.width), std::min(y0 + side, options.height), 1.0,
        [&](int x, int y) { return std::ptrdiff_t(y) * options.width + x; },
        [&](const double* px, const double* py, int n, RaySegment* out) {
          frame.castMany(px, py, n, out, st);
        },
        [&](std::ptrdiff_t at, const RaySegment& s) { img.rgba[std::size_t(at)] = s.rgba, img.depth[std::size_t(at)] = s.depth; });
    perThread[worker] += st;
  });
  drawLines(img, camera, options.geometry.lines);  // as the resampler does
  if (stats) {
    *stats = RenderStats{};
    for (auto& s : perThread) *stats += s;
    stats->prepareSeconds = prepared;
    stats->seconds = since(t0);
  }
  return img;
}

}  // namespace vol2
