// vol2 serve: the viewer in the browser, driving the live pipeline
// (README, "The viewer"). One shared viewing session for every page.
#include <unistd.h>

#include <filesystem>
#include <iostream>
#include <thread>

#include "app/commands.h"
#include "server/http_server.h"

namespace vol2::app {

namespace {

namespace fs = std::filesystem;

// The page's folder: --web, else installed beside the command
// (PREFIX/share/vol2/web), else the source tree's web/ (a build tree).
std::string findWebRoot(const CommandLine& cl) {
  auto usable = [](const fs::path& p) {
    std::error_code ec;
    return fs::is_regular_file(p / "index.html", ec);
  };
  if (!cl.webDir.empty()) {
    if (!usable(cl.webDir)) throw InputError("--web " + cl.webDir, "no index.html in this folder");
    return cl.webDir;
  }
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec && usable(exe.parent_path().parent_path() / "share/vol2/web"))
    return (exe.parent_path().parent_path() / "share/vol2/web").string();
  if (usable(VOL2_SOURCE_WEB_DIR)) return VOL2_SOURCE_WEB_DIR;
  throw InputError("web folder", "the viewer page was not found; give it with --web DIR");
}

server::ViewerSettings initialSettings(const CommandLine& cl, const Volume& v) {
  server::ViewerSettings s;
  s.camera = s.home = cameraFor(cl, v);
  s.options = renderOptionsFor(cl, v, cl.render.mode);
  s.contourField = cl.contours.field;  // the plane's contours follow it from the page
  s.tfPreset = cl.tf.empty() ? (cl.render.mode == "mip" ? "grey" : "default") : "";
  s.interaction.coarsest = cl.refine ? cl.refineFrom : 16;
  s.interaction.finest = cl.refine ? cl.refineTo : 1;
  s.interaction.partialPhases = cl.partialPhases;
  s.interaction.rockFrames = cl.rockFrames > 0 ? cl.rockFrames : 7;  // the viewer rocks by default
  s.interaction.rockAmplitude = cl.rockAmplitude;
  s.interaction.filter = cl.filter;
  // while the view moves, every 16th pixel refined to every 4th where the
  // image changes (the paper's Plate 1), sharper than every 16th alone; at
  // rest a quick adaptive frame, then the image itself (exactAtRest)
  s.interaction.adaptive = cl.adaptiveOr("partial");
  s.interaction.threshold = cl.threshold;
  s.shape = cl.shape;
  if (s.shape.casters == 0) s.shape.casters = int(std::max(1u, std::thread::hardware_concurrency()));
  s.overlay = cl.overlayLoad;
  RefinementSchedule check(s.interaction);  // refuses a bad --refine or --partial here, not in the page
  return s;
}

}  // namespace

int runServe(const CommandLine& cl) {
  std::string webRoot = findWebRoot(cl);
  Volume v = loadInput(cl);
  server::ServeOptions options;
  options.host = cl.host;
  options.port = cl.port;
  options.webRoot = webRoot;
  options.limits.reshape = !cl.fixedShape;
  options.limits.maxCasters = int(std::max(4u, 4 * std::thread::hardware_concurrency()));
  std::string source = v.source.empty() ? (cl.input.empty() ? "shepp-logan" : cl.input) : v.source;
  server::ViewerSettings initial = initialSettings(cl, v);
  server::ViewerServer server(std::move(v), initial, options);
  std::cout << "vol2: serving " << source << " at http://" << cl.host << ":" << server.port()
            << "/ (one view shared by every page; Ctrl-C stops)" << std::endl;
  server.wait();
  return 0;
}

}  // namespace vol2::app
