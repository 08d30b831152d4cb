#include "server/viewer_session.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>

#include "server/image_encoding.h"
#include "server/mesh_upload.h"
#include "server/protocol.h"
#include "vol2/error.h"
#include "vol2/io.h"
#include "vol2/pipeline.h"

namespace vol2::server {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

// Counts of the values in `bins` bins over the range, log-scaled to 0..1 so
// that a large background does not flatten the rest. Sampled on a stride
// for big volumes: the editor needs the shape, not the exact counts.
json valueHistogram(const Volume& v, int bins) {
  auto [lo, hi] = v.range();
  std::vector<double> counts(bins, 0);
  // under mpirun with slabs rank 0 holds the header only: no histogram
  if (!v.hasVoxels()) return counts;
  std::size_t n = v.voxelCount(), stride = std::max<std::size_t>(1, n / 4'000'000);
  double scale = hi > lo ? bins / (hi - lo) : 0;
  for (std::size_t i = 0; i < n; i += stride)
    counts[std::clamp(int((v.value(i) - lo) * scale), 0, bins - 1)] += 1;
  double top = std::log1p(*std::max_element(counts.begin(), counts.end()));
  for (double& c : counts) c = top > 0 ? std::log1p(c) / top : 0;
  return counts;
}

json casterLoads(const PipelineStats& stats) {
  json loads = json::array();
  for (const CasterLoad& c : stats.casters)
    loads.push_back({{"units", c.units}, {"rays", c.rays}, {"seconds", c.seconds}});
  return loads;
}

double slowestCaster(const PipelineStats& stats) {
  double s = 0;
  for (const CasterLoad& c : stats.casters) s = std::max(s, c.seconds);
  return s;
}

// Frames while the view moves are small and quick; a converged view's are fine.
int jpegQuality(bool fine) { return fine ? 92 : 70; }

}  // namespace

struct ViewerSession::RenderState {
  std::unique_ptr<Pipeline> pipeline;
  std::unique_ptr<RefinementSchedule> schedule;
  std::vector<std::pair<json, std::string>> cine;  // the rocking loop's frames, kept to cycle
  std::size_t cineNext = 0;
  bool scheduleDone = false;
  std::uint64_t seq = 0;
  Clock::time_point lastFrame = Clock::now();
};

ViewerSession::ViewerSession(Volume volume, const ViewerSettings& initial, const ServerLimits& limits)
    : volume_(std::move(volume)), limits_(limits), settings_(initial), render_(std::make_unique<RenderState>()) {
  auto [lo, hi] = volume_.range();
  settings_.outline = volumeOutline(volume_);
  if (settings_.options.geometry.cut.colormap.colors.empty()) {
    settings_.options.geometry.cut.colormap = TransferFunction::preset("grey", lo, hi);
    settings_.cutColormap = "grey";
  }
  glm::dvec3 center;
  double radius;
  outlineBounds(settings_.outline, center, radius);
  const Volume& contoured = settings_.contourField ? *settings_.contourField : volume_;
  auto [contourLo, contourHi] = contoured.range();
  info_ = {{"source", volume_.source},
           {"dims", {volume_.dims.x, volume_.dims.y, volume_.dims.z}},
           {"range", {lo, hi}},
           // what the cut plane's isocontours are of, and its values' range
           {"contours", {{"source", contoured.source}, {"range", {contourLo, contourHi}}}},
           {"histogram", valueHistogram(volume_, 128)},
           {"modes", {"iso", "dvr", "dvr-shaded", "mip"}},
           {"presets", TransferFunction::presetNames()},
           {"filters", {"box", "bilinear", "biquadratic", "pquadratic", "bicubic", "gaussian"}},
           {"limits",
            {{"size", {limits.minSize, limits.maxSize}},
             {"casters", limits.maxCasters},
             {"compositors", limits.maxCompositors},
             {"isos", limits.maxIsos},
             {"reshape", limits.reshape},
             {"mesh_bytes", limits.maxMeshBytes},
             {"meshes", limits.maxMeshes}}},
           // the world box of the volume: where the cut plane's sliders reach
           {"bounds", {{"center", {center.x, center.y, center.z}}, {"radius", radius}}}};
  // the nodes start before the server says where it is, so that the first frame comes at once
  render_->pipeline = std::make_unique<Pipeline>(volume_, initial.shape);
  thread_ = std::thread([this] { renderLoop(); });
}

ViewerSession::~ViewerSession() { stop(); }

void ViewerSession::stop() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void ViewerSession::attach(const std::shared_ptr<ViewerClient>& client) {
  std::shared_ptr<const EncodedFrame> current;
  {
    std::lock_guard lock(mutex_);
    clients_.push_back(client);
    current = lastFrame_;
  }
  if (current) client->deliverFrame(current);
}

std::string ViewerSession::stateMessage() const {
  std::lock_guard lock(mutex_);
  return json{{"type", "state"}, {"version", version_}, {"settings", settingsJson(settings_)}, {"info", info_}}
      .dump();
}

std::string ViewerSession::viewJson() const {
  std::lock_guard lock(mutex_);
  return settings_.camera.toJson();
}

std::string ViewerSession::snapshotPng() const {
  Image image;
  {
    std::lock_guard lock(mutex_);
    image = lastImage_;
  }
  return image.width > 0 ? encodePng(image) : std::string();
}

std::string ViewerSession::handleMessage(const std::string& text) {
  try {
    json m = parseClientMessage(text);
    std::string type = m["type"];
    if (type == "hello") return stateMessage();
    if (type == "save-view") return json{{"type", "view"}, {"camera", json::parse(viewJson())}}.dump();
    if (type == "load-mesh") return loadMesh(m);
    if (type != "view" && type != "set")
      throw ProtocolError("unknown message type '" + type + "' (hello, view, set, load-mesh, save-view)");
    {
      std::lock_guard lock(mutex_);
      auto [lo, hi] = volume_.range();
      changes_ |= type == "view" ? applyView(m, settings_) : applySet(m, settings_, limits_, lo, hi);
      refreshContours(settings_, volume_);
      ++version_;
    }
    wake_.notify_all();
    if (type == "view") return {};  // the camera is not echoed: it moves with every drag
    // every page shows the same settings; the sender also learns that its
    // change is in them (its own controls wait for that before following)
    broadcastText(stateMessage());
    return json{{"type", "ack"}}.dump();
  } catch (const std::exception& e) {
    return json{{"type", "error"}, {"message", e.what()}}.dump();
  }
}

// Read and checked before the lock is taken: a big file does not hold up
// the render thread or the other pages.
std::string ViewerSession::loadMesh(const json& m) {
  std::size_t dropped = 0;
  TriangleMesh mesh = meshFromUpload(m, limits_, dropped);
  json loaded{{"name", mesh.name}, {"triangles", mesh.triangles.size()}, {"dropped", dropped}};
  {
    std::lock_guard lock(mutex_);
    Geometry& g = settings_.options.geometry;
    if (int(g.meshes.size()) >= limits_.maxMeshes)
      throw ProtocolError(mesh.name + ": already " + std::to_string(g.meshes.size()) +
                          " meshes loaded, as many as this server holds; remove one first");
    if (g.triangleCount() + mesh.triangles.size() > limits_.maxTriangles)
      throw ProtocolError(mesh.name + ": with it the meshes would hold more than " +
                          std::to_string(limits_.maxTriangles) + " triangles, as many as this server holds");
    g.meshes.push_back(std::move(mesh));
    changes_ |= RenderChange;
    ++version_;
  }
  wake_.notify_all();
  broadcastText(stateMessage());
  return json{{"type", "ack"}, {"mesh", loaded}}.dump();
}

std::vector<std::shared_ptr<ViewerClient>> ViewerSession::liveClients() {
  std::lock_guard lock(mutex_);
  std::vector<std::shared_ptr<ViewerClient>> live;
  std::erase_if(clients_, [&](const std::weak_ptr<ViewerClient>& w) {
    auto c = w.lock();
    if (!c) return true;
    live.push_back(std::move(c));
    return false;
  });
  return live;
}

void ViewerSession::broadcastText(const std::string& text) {
  for (auto& c : liveClients()) c->deliverText(text);
}

std::optional<unsigned> ViewerSession::takeChanges(ViewerSettings& current, std::uint64_t& version) {
  std::unique_lock lock(mutex_);
  RenderState& r = *render_;
  // Idle once the schedule is done, except to cycle the cine loop.
  auto ready = [&] { return stopping_ || changes_ || !r.scheduleDone; };
  if (r.scheduleDone && !r.cine.empty()) wake_.wait_for(lock, std::chrono::milliseconds(120), ready);
  else wake_.wait(lock, [&] { return ready() || (r.scheduleDone && !r.cine.empty()); });
  if (stopping_) return std::nullopt;
  unsigned c = std::exchange(changes_, 0u);
  if (c) current = settings_, version = version_;
  return c;
}

void ViewerSession::renderLoop() {
  ViewerSettings current;
  std::uint64_t version = 0;
  while (auto changes = takeChanges(current, version)) {
    try {
      if (*changes) restart(*changes, current);
      if (render_->scheduleDone) replayCine();
      else renderNext(current, version);
    } catch (const std::exception& e) {
      // keep serving: say what failed and wait for the next change
      render_->scheduleDone = true;
      render_->cine.clear();
      broadcastText(json{{"type", "error"}, {"message", std::string("rendering failed: ") + e.what()}}.dump());
    }
  }
}

void ViewerSession::restart(unsigned changes, const ViewerSettings& current) {
  RenderState& r = *render_;
  if (!r.pipeline || (changes & ShapeChange)) {  // also after a failed start of new nodes
    r.pipeline.reset();  // the old nodes stop before the new ones start
    r.pipeline = std::make_unique<Pipeline>(volume_, current.shape);
  }
  if (!r.schedule || (changes & ScheduleChange))
    r.schedule = std::make_unique<RefinementSchedule>(current.interaction);
  if (changes & (RenderChange | ShapeChange)) r.schedule->costsChanged();
  r.schedule->viewChanged();
  r.cine.clear();
  r.cineNext = 0;
  r.scheduleDone = false;
}

void ViewerSession::renderNext(const ViewerSettings& current, std::uint64_t version) {
  RenderState& r = *render_;
  auto step = r.schedule->next();
  if (!step) {
    r.scheduleDone = true;
    return;
  }
  Camera camera = current.camera;
  if (step->rockFrame >= 0) camera.azimuth(step->rockAzimuth);
  FrameResult f = r.pipeline->render(camera, current.options, step->request);
  r.schedule->took(*step, f.stats.frameSeconds);
  if (current.overlay) drawLoadOverlay(f.image, f, current.shape.balance);
  const InteractionSettings& in = current.interaction;
  const bool fine = step->request.spacing == in.finest;
  auto t0 = Clock::now();
  std::string jpeg = encodeJpeg(f.image, jpegQuality(fine));
  double encodeMs = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  const PipelineStats& s = f.stats;
  json header{{"type", "frame"},
              {"version", version},
              {"format", "jpeg"},
              {"width", f.image.width},
              {"height", f.image.height},
              {"spacing", step->request.spacing},
              {"coarsest", in.coarsest},
              {"finest", in.finest},
              {"converged", step->converged},
              {"adaptive", step->request.adaptive},
              {"partial_phase", step->request.partialPhase},
              {"partial_phases", step->request.partialPhases},
              {"rock_frame", step->rockFrame},
              {"rock_frames", in.rockFrames},
              {"rays", s.render.rays},
              {"samples", s.render.samples},
              {"ms",
               {{"prepare", s.render.prepareSeconds * 1000},
                {"cast", slowestCaster(s) * 1000},
                {"composite", s.compositeSeconds * 1000},
                {"resample", s.resampleSeconds * 1000},
                {"frame", s.frameSeconds * 1000},
                {"encode", encodeMs}}},
              {"casters", casterLoads(s)},
              {"units", s.units},
              {"balance", current.shape.balance == Balance::Rows ? "rows" : "squares"},
              {"overlay", current.overlay},
              // the page maps drags of the cut plane through the camera it shows
              {"camera", json::parse(current.camera.toJson())}};
  if (step->rockFrame >= 0) r.cine.emplace_back(header, jpeg);
  // the saved image is the user's view, not a turn of the cine loop
  publish(header, jpeg, step->rockFrame < 0 ? &f.image : nullptr);
}

void ViewerSession::replayCine() {
  RenderState& r = *render_;
  if (r.cine.empty()) return;
  auto& [header, jpeg] = r.cine[r.cineNext++ % r.cine.size()];
  json h = header;
  h["replay"] = true;
  publish(h, jpeg, nullptr);
}

void ViewerSession::publish(const json& header, const std::string& image, const Image* shown) {
  RenderState& r = *render_;
  json h = header;
  h["seq"] = ++r.seq;
  auto now = Clock::now();
  h["interval_ms"] = std::chrono::duration<double, std::milli>(now - r.lastFrame).count();
  r.lastFrame = now;
  auto clients = liveClients();
  h["clients"] = clients.size();  // pages sharing this session
  auto frame = std::make_shared<const EncodedFrame>(EncodedFrame{h.dump(), image});
  {
    std::lock_guard lock(mutex_);
    lastFrame_ = frame;
    if (shown) lastImage_ = *shown;
  }
  for (auto& c : clients) c->deliverFrame(frame);
}

}  // namespace vol2::server
