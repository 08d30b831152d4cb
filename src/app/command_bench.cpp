// vol2 bench: frame times of an orbiting camera, one JSON object per
// measurement: the renderer called directly and through the pipeline, and
// with --bypass-tables the paper's by-pass measurements (Fig. 4-6).
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <iostream>
#include <thread>

#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "sampling/refinement.h"
#include "transport/mpi/world.h"
#include "vol2/pipeline.h"
#include "vol2/renderer.h"

namespace vol2::app {

double peakMemoryMiB() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;  // kilobytes on Linux
}

namespace {

struct Timing {
  std::vector<double> ms;
  RenderStats total;
  std::size_t bytes = 0;
  int warmUpFrames = 0;  // untimed, before ms
  double median() const {
    std::vector<double> s = ms;
    std::sort(s.begin(), s.end());
    return s[s.size() / 2];
  }
};

// A fresh process on this 2-core machine renders its first half second up to
// twice as slow (directly and through the pipeline alike; a pause of a second
// before rendering removes it too), which one warm-up frame does not cover.
constexpr std::chrono::milliseconds kWarmUp{500};

// (The levels table: untimed frames of the first level before its levels.)
void warmUp(const std::function<void()>& frame) {
  const auto start = std::chrono::steady_clock::now();
  do frame();
  while (std::chrono::steady_clock::now() - start < kWarmUp);
}

// `frames` timed frames, the camera orbiting by `step` degrees, after
// untimed ones along the same orbit: one, or with `warm` as many as fill
// kWarmUp (Timing::warmUpFrames says how many, so that the peer can be timed
// on the same views after as many of its own).
Timing orbit(Camera camera, int frames, double step,
             const std::function<void(const Camera&, RenderStats&, std::size_t&)>& frame, bool warm = false) {
  Timing t;
  const auto start = std::chrono::steady_clock::now();
  for (int f = 0; t.ms.size() < std::size_t(frames); ++f) {
    if (f > 0) camera.azimuth(step);
    RenderStats s;
    std::size_t bytes = 0;
    frame(camera, s, bytes);
    if (t.ms.empty() && (f == 0 || (warm && std::chrono::steady_clock::now() - start < kWarmUp))) {
      ++t.warmUpFrames;
      continue;
    }
    t.ms.push_back(s.seconds * 1000);
    t.total += s;
    t.total.seconds += s.seconds;
    t.bytes += bytes;
  }
  return t;
}

nlohmann::json describe(const Timing& t, const Volume& v, const RenderOptions& o, unsigned threads) {
  double samplesPerS = double(t.total.samples) / t.total.seconds;
  return {{"file", v.source},
          {"dims", {v.dims.x, v.dims.y, v.dims.z}},
          {"mode", o.mode},
          {"size", {o.width, o.height}},
          {"frames", t.ms.size()},
          {"ms_all", t.ms},  // each frame's, in order: a warm-up or a bimodal machine shows here
          {"warmup_frames", t.warmUpFrames},
          {"threads", threads},
          {"ms_median", t.median()},
          {"ms_min", *std::min_element(t.ms.begin(), t.ms.end())},
          {"ms_max", *std::max_element(t.ms.begin(), t.ms.end())},
          {"fps", 1000.0 / t.median()},
          {"rays_per_s", double(t.total.rays) / t.total.seconds},
          {"samples_per_s", samplesPerS},
          {"samples_per_s_per_core", samplesPerS / threads},
          {"samples_per_frame", double(t.total.samples) / t.ms.size()},
          {"skipped_per_frame", double(t.total.samplesSkipped) / t.ms.size()},
          {"peak_rss_mib", peakMemoryMiB()}};
}

// Frames per second of a pipeline of `shape` at sample spacing `spacing`.
double pipelineFps(const Volume& v, PipelineShape shape, const RenderOptions& o, int spacing, int frames,
                   std::size_t* bytesPerFrame = nullptr) {
  Pipeline p(v, shape);
  Camera cam = Camera::fit(v);
  Timing t = orbit(cam, frames, 5, [&](const Camera& c, RenderStats& s, std::size_t& bytes) {
    FrameResult f = p.render(c, o, spacing);
    s = f.stats.render;
    bytes = f.stats.bytesSent;
  });
  if (bytesPerFrame) *bytesPerFrame = t.bytes / t.ms.size();
  return 1000.0 / t.median();
}

constexpr std::uint8_t kAll = 0xF;

// Where the pipeline ran: over MPI a rank counts only its own nodes' bytes.
void addRanks(nlohmann::json& j) {
  const int ranks = mpi::World::distributed() ? mpi::World::get().size() : 1;
  j["ranks"] = ranks;
  if (ranks > 1 && j.contains("bytes_per_frame")) j["bytes_counted"] = "sent by rank 0's nodes (master, resampler) only";
}

// The paper's by-pass measurements as tables, one JSON object per row.
void bypassTables(const CommandLine& cl, const Volume& v) {
  RenderOptions o = renderOptionsFor(cl, v, cl.render.mode);
  PipelineShape base = cl.shape;
  auto row = [](const char* table, nlohmann::json fields) {
    fields["bench"] = table;
    addRanks(fields);
    std::cout << fields.dump() << std::endl;
  };
  // Fig. 4: every stage by-passed: the message-passing framework's own limit
  for (int spacing : {1, 2, 4, 8, 16}) {
    PipelineShape s = base;
    s.bypass = kAll;
    std::size_t bytes = 0;
    double fps = pipelineFps(v, s, o, spacing, cl.frames, &bytes);
    row("fig4_pipeline_throughput", {{"spacing", spacing}, {"fps", fps}, {"bytes_per_frame", bytes},
                                     {"size", {o.width, o.height}}});
  }
  // Fig. 5: all but the master by-passed, more and more casters
  for (int casters : {1, 2, 4, 8, 16}) {
    PipelineShape s = base;
    s.casters = casters;
    s.bypass = kAll & ~std::uint8_t(Stage::Master);
    row("fig5_master", {{"casters", casters}, {"fps", pipelineFps(v, s, o, 4, cl.frames)}});
  }
  // Fig. 6: casters and master by-passed: the compositing-resampling back end
  for (int size : {128, 256, 512, 1024})
    for (int slabs : {1, 2, 4}) {
      PipelineShape s = base;
      s.slabs = slabs;
      s.bypass = std::uint8_t(Stage::Casters) | std::uint8_t(Stage::Master);
      RenderOptions sized = o;
      sized.width = sized.height = size;
      row("fig6_back_end", {{"size", size}, {"slabs", slabs}, {"fps", pipelineFps(v, s, sized, 1, cl.frames)}});
    }
}

// The paper's Plate 1 trade-off: for each refinement level (pixel spacing)
// of --refine, sampled on its own or adaptively (from where the viewer's
// schedule starts that level, adaptiveStart: 16 -> 4, 4 -> 1), the
// frame rate through the pipeline and the PSNR against the converged
// full-resolution image, over an orbit. One JSON object per level.
void levelTable(const CommandLine& cl, const Volume& v, const std::vector<std::string>& modes) {
  const int from = cl.refine ? cl.refineFrom : 16, to = cl.refine ? cl.refineTo : 1;
  Pipeline pipeline(v, cl.shape);
  Renderer reference(v);
  warmUp([&] { pipeline.render(cameraFor(cl, v), renderOptionsFor(cl, v, modes.at(0)), from); });
  for (const auto& mode : modes) {
    RenderOptions options = renderOptionsFor(cl, v, mode);
    // The converged image of each view of the orbit, rendered before any
    // level is timed: a level's frames then follow one another as while the
    // user drags, not each after a converged frame of another renderer (whose
    // copy of the volume took the caches).
    std::vector<Image> converged;
    orbit(cameraFor(cl, v), cl.frames, cl.orbitStep, [&](const Camera& c, RenderStats& s, std::size_t&) {
      converged.push_back(reference.render(c, options, &s));
    });
    for (const char* adaptive : {"off", "full", "partial"})
      for (int level = from; level >= to; level /= 2) {
        if (level == from && std::string(adaptive) != "off") continue;  // nothing to refine at the first level
        if (!cl.adaptive.empty() && cl.adaptive != adaptive) continue;  // --adaptive: that sampling's rows only
        FrameRequest request;
        request.spacing = level, request.adaptive = adaptive, request.adaptiveFrom = adaptiveStart(level, from);
        request.threshold = cl.threshold, request.filter = cl.filter;
        double mse = 0;
        std::uint64_t rays = 0, samples = 0;
        std::int64_t saved = 0;
        double castingSeconds = 0, resampleSeconds = 0;  // summed over the casters, and the resampler's
        int index = 0;
        Timing t = orbit(cameraFor(cl, v), cl.frames, cl.orbitStep, [&](const Camera& c, RenderStats& s, std::size_t&) {
          FrameResult f = pipeline.render(c, options, request);
          s = f.stats.render;
          if (index++ == 0) {
            if (!cl.framesOut.empty())
              writePng(f.image, cl.framesOut + "/level-" + mode + "-" + adaptive + "-" + std::to_string(level) + ".png");
            return;  // the warm-up frame
          }
          rays += f.stats.render.rays;
          samples += f.stats.render.samples;
          saved += f.stats.raysSaved;
          for (const CasterLoad& c : f.stats.casters) castingSeconds += c.seconds;
          resampleSeconds += f.stats.resampleSeconds;
          mse += std::pow(10.0, -psnr(f.image, converged.at(std::size_t(index - 1))) / 10);  // 0 where identical
        });
        const double frames = double(t.ms.size());
        nlohmann::json j{{"bench", "levels"}, {"file", v.source}, {"mode", mode}, {"size", {options.width, options.height}},
                         {"level", level}, {"adaptive", adaptive},
                         {"adaptive_from", request.adaptive == "off" ? nlohmann::json() : nlohmann::json(request.adaptiveFrom)},
                         {"threshold", cl.threshold}, {"frames", t.ms.size()}, {"ms_median", t.median()},
                         {"fps", 1000.0 / t.median()}, {"rays_per_frame", double(rays) / frames},
                         {"samples_per_frame", double(samples) / frames},
                         {"rays_saved_per_frame", double(saved) / frames},
                         {"casting_ms_per_frame", 1000 * castingSeconds / frames},
                         {"resample_ms_per_frame", 1000 * resampleSeconds / frames},
                         {"psnr", mse > 0 ? nlohmann::json(-10 * std::log10(mse / frames)) : nlohmann::json()}};  // null: identical
        std::cout << j.dump() << std::endl;
      }
  }
}

}  // namespace

int runBench(const CommandLine& cl) {
  Volume v = loadInput(cl);
  if (cl.bypassTables) {
    bypassTables(cl, v);
    return 0;
  }
  std::vector<std::string> modes = cl.benchModes;
  if (modes.empty()) modes = cl.modeGiven ? std::vector<std::string>{cl.render.mode}
                                          : std::vector<std::string>{"dvr", "dvr-shaded", "mip", "iso"};
  if (cl.levelTable) {
    levelTable(cl, v, modes);
    return 0;
  }
  unsigned threads = cl.render.threads > 0 ? unsigned(cl.render.threads)
                                           : std::max(1u, std::thread::hardware_concurrency());
  std::unique_ptr<Renderer> renderer;
  std::unique_ptr<Pipeline> pipeline;
  if (cl.benchPath != "pipeline") renderer = std::make_unique<Renderer>(v);
  if (cl.benchPath != "direct") pipeline = std::make_unique<Pipeline>(v, cl.shape);
  for (const auto& mode : modes) {
    RenderOptions options = renderOptionsFor(cl, v, mode);
    Camera camera = cameraFor(cl, v);
    if (renderer) {
      Timing t = orbit(camera, cl.frames, cl.orbitStep, [&](const Camera& c, RenderStats& s, std::size_t&) {
        renderer->render(c, options, &s);
      }, true);
      nlohmann::json j = describe(t, v, options, threads);
      j["bench"] = "frame";
      j["path"] = "direct";
      j["render_bytes_per_voxel"] = renderer->bytesPerVoxel();
      std::cout << j.dump() << std::endl;
    }
    if (pipeline) {
      nlohmann::json stages;
      Timing t = orbit(camera, cl.frames, cl.orbitStep, [&](const Camera& c, RenderStats& s, std::size_t& bytes) {
        FrameResult f = pipeline->render(c, options);
        s = f.stats.render;
        bytes = f.stats.bytesSent;
        stages = nlohmann::json::parse(f.stats.toJson())["bytes_by_stage"];  // alike from frame to frame
      }, true);
      nlohmann::json j = describe(t, v, options, threads);
      const PipelineShape& shape = pipeline->shape();
      j["bench"] = "frame";
      j["path"] = "pipeline";
      j["shape"] = {{"casters", shape.casters}, {"compositors", shape.compositors}, {"slabs", shape.slabs},
                    {"balance", shape.balance == Balance::Rows ? "rows" : "squares"}};
      j["bytes_per_frame"] = t.bytes / t.ms.size();
      j["bytes_by_stage_last_frame"] = stages;
      addRanks(j);
      std::cout << j.dump() << std::endl;
    }
  }
  return 0;
}

}  // namespace vol2::app
