// vol2 render: one image of a volume, or with --refine / --rock the sequence
// of frames a user would see for this view (each level, the cine loop).
#include <filesystem>
#include <fstream>
#include <iostream>

#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "sampling/refinement.h"
#include "vol2/pipeline.h"

namespace vol2::app {

namespace {

nlohmann::json shapeJson(const PipelineShape& shape) {
  return {{"casters", shape.casters}, {"compositors", shape.compositors}, {"slabs", shape.slabs},
          {"balance", shape.balance == Balance::Rows ? "rows" : "squares"}};
}

void writeJson(const nlohmann::json& j, const std::string& path) {
  std::ofstream f(path);
  if (!f) throw InputError(path, "cannot write stats file");
  f << j.dump(1) << "\n";
}

std::string framePath(const std::string& dir, int index, const RefinementSchedule::Step& step) {
  char name[64];
  if (step.rockFrame >= 0) std::snprintf(name, sizeof name, "%03d-rock-%d.png", index, step.rockFrame);
  else std::snprintf(name, sizeof name, "%03d-level-%d.png", index, step.request.spacing);
  return (std::filesystem::path(dir) / name).string();
}

// The frames of a static view from the first coarse one to the cine loop.
int renderSequence(const CommandLine& cl, const Volume& v, Pipeline& pipeline, const Camera& camera,
                   const RenderOptions& options) {
  InteractionSettings settings;
  settings.coarsest = cl.refine ? cl.refineFrom : 1;
  settings.finest = cl.refine ? cl.refineTo : 1;
  settings.partialPhases = cl.partialPhases;
  settings.rockFrames = cl.rockFrames;
  settings.rockAmplitude = cl.rockAmplitude;
  settings.filter = cl.filter;
  settings.adaptive = cl.adaptiveOr("off");
  settings.threshold = cl.threshold;
  settings.exactAtRest = false;  // the image written is the one adaptive sampling gives
  RefinementSchedule schedule(settings);
  if (!cl.framesOut.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(cl.framesOut, ec);
    if (ec) throw InputError(cl.framesOut, "cannot create the folder: " + ec.message());
  }
  Image converged;
  if (cl.quality) converged = Renderer(v).render(camera, options);  // the same image the pipeline converges to
  nlohmann::json frames = nlohmann::json::array();
  Image last;
  int index = 0;
  while (auto step = schedule.next()) {
    Camera cam = camera;
    if (step->rockFrame >= 0) cam.azimuth(step->rockAzimuth);
    FrameResult f = pipeline.render(cam, options, step->request);
    if (!cl.framesOut.empty()) writePng(f.image, framePath(cl.framesOut, index, *step));
    nlohmann::json j{{"frame", index},
                     {"spacing", step->request.spacing},
                     {"partial_phase", step->request.partialPhase},
                     {"rays", f.stats.render.rays},
                     {"rays_saved", f.stats.raysSaved},
                     {"samples", f.stats.render.samples},
                     {"ms", f.stats.frameSeconds * 1000}};
    if (step->rockFrame >= 0) j["rock_frame"] = step->rockFrame, j["rock_azimuth"] = step->rockAzimuth;
    else last = f.image;
    if (cl.quality && step->rockFrame < 0) j["psnr"] = psnr(f.image, converged);
    frames.push_back(j);
    ++index;
  }
  writePng(last, cl.output);
  if (!cl.statsFile.empty())
    writeJson({{"mode", options.mode}, {"shape", shapeJson(pipeline.shape())}, {"frames", frames}}, cl.statsFile);
  std::cerr << "vol2: wrote " << cl.output << " after " << index << " frames"
            << (cl.framesOut.empty() ? "" : ", each in " + cl.framesOut) << "\n";
  return 0;
}

}  // namespace

int runRender(const CommandLine& cl) {
  Volume v = loadInput(cl);
  Camera camera = cameraFor(cl, v);
  RenderOptions options = renderOptionsFor(cl, v, cl.render.mode);
  Pipeline pipeline(v, cl.shape);
  if (!cl.writeViewFile.empty()) writeCamera(camera, cl.writeViewFile);
  if (cl.refine || cl.rockFrames > 0 || cl.partialPhases > 1 || cl.adaptiveOr("off") != "off")
    return renderSequence(cl, v, pipeline, camera, options);
  FrameRequest request;
  request.filter = cl.filter;
  FrameResult frame = pipeline.render(camera, options, request);
  if (cl.overlayLoad) drawLoadOverlay(frame.image, frame, pipeline.shape().balance);
  writePng(frame.image, cl.output);
  if (!cl.statsFile.empty()) {
    nlohmann::json j = nlohmann::json::parse(frame.stats.toJson());
    j["mode"] = options.mode;
    j["size"] = {options.width, options.height};
    j["shape"] = shapeJson(pipeline.shape());
    writeJson(j, cl.statsFile);
  }
  std::cerr << "vol2: wrote " << cl.output << " (" << options.width << "x" << options.height << ", "
            << options.mode << ", " << frame.stats.frameSeconds * 1000 << " ms)\n";
  return 0;
}

}  // namespace vol2::app
