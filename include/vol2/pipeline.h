#pragma once
// The rendering pipeline of message-passing nodes (paper §4, Fig. 1): a
// master that synchronizes frames and hands out work, ray casters (one group
// per slab), compositors that own horizontal bands of the image, a resampler,
// and the front end that asked for the frame. Nodes share no memory; a
// transport carries their messages (threads of this process by default).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "vol2/camera.h"
#include "vol2/image.h"
#include "vol2/render_options.h"
#include "vol2/renderer.h"
#include "vol2/volume.h"

namespace vol2 {

enum class Balance : std::uint8_t { Rows, Squares };

// Stages that can run as by-pass code: compute removed, messages kept (§6.1).
enum class Stage : std::uint8_t { Master = 1, Casters = 2, Compositors = 4, Resampler = 8 };

struct PipelineShape {
  int casters = 0;      // 0: one per core (at least one per slab)
  int compositors = 8;  // the paper's eight horizontal bands
  int slabs = 1;
  Balance balance = Balance::Squares;
  std::uint8_t bypass = 0;  // Stage bits
  // Testing aid: caster `slowCaster` sleeps this long per work unit.
  int slowCaster = -1;
  double slowCasterSeconds = 0;
};

struct CasterLoad {
  int units = 0;
  int assignments = 0;  // how many times the master handed it units (several at a time where they are cheap)
  std::uint64_t rays = 0, samples = 0;
  double seconds = 0;  // casting time
};

struct PipelineStats {
  RenderStats render;                    // all casters together
  std::vector<CasterLoad> casters;       // per caster
  std::vector<std::vector<int>> handedOut;  // per slab: unit indices in the order handed out
  std::vector<double> unitCost;          // per unit: seconds over all slabs, this frame
  std::vector<int> unitCaster;           // per unit: the caster that cast it (slab 0)
  int units = 0;
  double compositeSeconds = 0, resampleSeconds = 0;
  double frameSeconds = 0;               // request to finished image, at the front end
  std::size_t bytesSent = 0;             // by all nodes during the frame
  // the same by the stage that sent them (over MPI: rank 0's nodes only)
  struct StageBytes {
    std::size_t frontEnd = 0, master = 0, casters = 0, compositors = 0, resampler = 0;
  } bytesByStage;
  // Adaptive sampling: rays one per sample of the level (every slab) would
  // have cast, less those cast (negative where the squares' replicated edges
  // cost more than subdivision saved); 0 without adaptive sampling.
  std::int64_t raysSaved = 0;
  std::string toJson() const;
};

// Adaptive sampling's threshold unless one is given: how far (in a colour
// or opacity channel) neighbouring samples may differ, or a sample peak
// (partial subdivision), before a square is refined there. With the peak
// test, 0.07 casts about as many rays as 0.05 did without it, for better
// images (adaptive_square.cpp, partialLevel).
inline constexpr float kDefaultAdaptiveThreshold = 0.07f;

// What one frame asks of the pipeline beyond camera and mode.
struct FrameRequest {
  int spacing = 1;        // pixels between samples (successive refinement level)
  int reuseSpacing = 0;   // this coarser level of the same view is on the compositors: not cast again
  // The frame just before was an adaptive one of the same view at this
  // spacing: what it cast is on the compositors, not cast again (this frame
  // casts what it filled in).
  bool reuseAdaptive = false;
  int partialPhases = 1;  // 1, 2 or 4: renew 100%, 50% or 25% of the samples (frameless rendering)
  int partialPhase = 0;
  std::string filter = "bilinear";  // resampling kernel: box, bilinear, biquadratic, pquadratic, bicubic, gaussian
  // Adaptive sampling inside squares (paper §6.2): "off", "full" or "partial"
  // subdivision, starting every `adaptiveFrom` pixels and refining to
  // `spacing` where neighbouring samples differ by more than `threshold` (or,
  // for isosurfaces, crossed different surfaces; with partial subdivision,
  // where a sample peaks by more than it).
  std::string adaptive = "off";
  float threshold = kDefaultAdaptiveThreshold;
  int adaptiveFrom = 16;
  // Isosurfaces: a difference in the sequence of surfaces two neighbouring
  // rays crossed forces refinement whatever the threshold (off to compare).
  bool surfaceCodes = true;
};

struct FrameResult {
  Image image;
  PipelineStats stats;
  FrameRequest request;
};

class Pipeline {
 public:
  // Starts the nodes (threads). `volume` is read while they start.
  Pipeline(const Volume& volume, const PipelineShape& shape);
  ~Pipeline();  // stops the nodes
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  // One frame with samples every `spacing` pixels, reconstructed at full size.
  FrameResult render(const Camera& camera, const RenderOptions& options, int spacing = 1);
  FrameResult render(const Camera& camera, const RenderOptions& options, const FrameRequest& request);
  const PipelineShape& shape() const;

  // Dynamic data update (paper §7.1: a new dose arrives while the user
  // looks): sends each caster its slab of `volume`, which replaces the data
  // from the next frame on. Safe to call from another thread while render()
  // runs: the frame in progress is abandoned and rendered again, every
  // sample cast anew, so what it returns shows only the new data.
  void update(const Volume& volume);

 private:
  std::vector<std::size_t> bytesByNode() const;
  PipelineStats::StageBytes bytesByStage(const std::vector<std::size_t>& before) const;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// On an MPI rank other than 0 (`mpirun -np N vol2 ...`): run the nodes this
// rank is given of each pipeline that rank 0 starts, until rank 0 is done.
// Rank 0 builds Pipeline objects as usual; they span every rank.
void runPipelineWorker(const Volume& volume);

// The test display (paper Plate 4): the work-unit layout and a bar graph of
// each caster's load normalized to the busiest, drawn over the image.
void drawLoadOverlay(Image& image, const FrameResult& frame, Balance balance);

}  // namespace vol2
