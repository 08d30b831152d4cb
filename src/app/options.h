#pragma once
// The `vol2` command's options (DESIGN.md §3), parsed into library settings.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "vol2/camera.h"
#include "vol2/io.h"
#include "vol2/pipeline.h"
#include "vol2/render_options.h"
#include "vol2/volume.h"

namespace vol2::app {

// --contours FILE:V1,V2,...: the second volume and its levels, read once
// by readGeometryFiles (no field without the option).
struct ContourSource {
  std::shared_ptr<const Volume> field;
  std::vector<float> levels;
};

struct CommandLine {
  std::string command;                // info, render, bench, serve
  std::string input;                  // file, folder or generated volume; empty: the default
  std::optional<RawLayout> raw;
  std::string output;                 // -o
  std::string statsFile, viewFile, writeViewFile;
  std::string tf;                     // preset, file or inline spec
  std::vector<std::string> isoSpecs;  // V[:colour[:opacity]]
  // geometry: --mesh FILE[:colour[:opacity]] and --lines FILE[:colour[:width]]
  // (repeatable, read by readGeometryFiles), --box (the volume's outline as
  // lines), --cut-plane px,py,pz,nx,ny,nz[:slice|clip|cap[:opacity]], --cut-tf,
  // --contours FILE:L1,L2,...
  std::vector<std::string> meshSpecs, lineSpecs;
  bool box = false;
  std::string cutPlaneSpec, cutTf, contoursSpec;
  ContourSource contours;  // contoursSpec's volume and levels, once read
  double azimuth = 0, elevation = 0, zoom = 1;
  bool json = false;
  int frames = 10;                    // bench
  double orbitStep = 5;               // bench: degrees of azimuth per frame
  std::vector<std::string> benchModes;
  RenderOptions render;
  bool modeGiven = false;
  PipelineShape shape;
  bool overlayLoad = false;           // --overlay load
  std::string benchPath = "both";     // bench: direct, pipeline or both
  bool bypassTables = false;          // bench: the paper's Fig. 4-6
  bool levelTable = false;            // bench: frames/s and PSNR per refinement level (Plate 1)
  // interaction: --refine FROM:TO, --partial, --rock N, --filter, --frames-out, --quality
  bool refine = false;
  int refineFrom = 16, refineTo = 1;
  int partialPhases = 1;
  int rockFrames = 0;
  double rockAmplitude = 5;
  std::string filter = "bilinear";
  std::string framesOut;
  bool quality = false;
  std::string adaptive;  // partial, full or off; empty: the command's default (off; vol2 serve: partial)
  std::string adaptiveOr(const std::string& commandDefault) const { return adaptive.empty() ? commandDefault : adaptive; }
  float threshold = kDefaultAdaptiveThreshold;
  // serve: where to listen, the page's folder, whether clients may reshape the pipeline
  std::string host = "127.0.0.1";
  int port = 8080;
  std::string webDir;
  bool fixedShape = false;
  double memoryPerRankMiB = 0;        // MPI: choose the slab count so that a rank's part fits
  // under MPI with slabs: what rank 0 read before running the command
  std::shared_ptr<const Volume> preloaded;
};

// Throws InputError for anything it cannot use.
CommandLine parseCommandLine(int argc, char** argv);
std::string usage();

// What of the input to read: all of it, or for an MPI rank that renders one
// slab only its header or a run of its z-slices.
struct InputPart {
  enum class Kind { All, Header, Slices } kind = Kind::All;
  int zFirst = 0, zLast = -1;
};
// The volume named on the command line (or the generated default); the
// preloaded one when set.
Volume loadInput(const CommandLine& cl, const InputPart& part = {});
// Reads the files of --lines and --mesh into cl.render.geometry and that of
// --contours into cl.contours (and forgets the specs, so that a second call
// reads nothing): after parsing, where the input
// is read (under MPI with the other ranks' input, so that all agree on failure).
void readGeometryFiles(CommandLine& cl);
// Settings that depend on the volume: value range for presets and iso values.
RenderOptions renderOptionsFor(const CommandLine& cl, const Volume& v, const std::string& mode);
Camera cameraFor(const CommandLine& cl, const Volume& v);

}  // namespace vol2::app
