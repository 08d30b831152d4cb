#pragma once
// The order of frames a user sees (paper §3, §6.3): while the view changes,
// coarse frames — with partial updating, each renewing a fraction of the
// samples; in a pause, finer levels that reuse the coarser samples; once the
// finest level is done, the frames of the rocking cine loop.
#include <algorithm>
#include <optional>
#include <string>

#include "vol2/pipeline.h"

namespace vol2 {

struct InteractionSettings {
  int coarsest = 16, finest = 1;  // pixel spacings, powers of two
  int partialPhases = 1;          // 1, 2 or 4 (100%, 50%, 25% per frame)
  int rockFrames = 7;             // 0: no cine loop
  double rockAmplitude = 5;       // degrees of azimuth either way
  std::string filter = "bilinear";
  // Adaptive sampling (off, full, partial): each level is then sampled from
  // adaptiveStart() down to its own spacing, the frames while moving refine
  // down to a quarter of the coarsest (the paper's 16 -> 4), and a pause goes
  // straight to the finest level (one between would reuse nothing).
  std::string adaptive = "off";
  float threshold = kDefaultAdaptiveThreshold;
  // With adaptive sampling, once the finest level is shown: that level again
  // with every pixel cast, and the cine loop so. Adaptive sampling fills in
  // where neighbouring samples agree and can miss what lies between them;
  // it gives sharper moving frames and a quick first frame in a pause, and
  // then the user at rest sees the image itself. Off, the finest adaptive
  // frame is the last (`vol2 render --adaptive` writes what it gives).
  bool exactAtRest = true;
};

// The spacing an adaptive frame at `spacing` starts from: four times its
// own, at most the coarsest (the paper's Plate 1: every 16th pixel down to
// every 4th while the view moves, every 4th down to every pixel at rest). A
// feature narrower than the first lattice can fall between its rays and is
// then missed, however fine the frame ends.
inline int adaptiveStart(int spacing, int coarsest) { return std::min(coarsest, 4 * spacing); }
// Whether a frame so sampled at `spacing` casts every pixel of its level
// (an adaptive one that starts at its own spacing has nothing to fill in).
inline bool castsEveryPixel(const std::string& adaptive, int spacing, int coarsest) {
  return adaptive == "off" || adaptiveStart(spacing, coarsest) <= spacing;
}

class RefinementSchedule {
 public:
  struct Step {
    FrameRequest request;
    int rockFrame = -1;      // >= 0: a frame of the cine loop
    double rockAzimuth = 0;  // its turn from the user's view, degrees
    // The view as it stays: the finest level, every pixel cast (or, without
    // exactAtRest, the finest adaptive frame, which nothing follows).
    bool converged = false;
  };

  explicit RefinementSchedule(const InteractionSettings& s);
  void viewChanged();  // the next frame starts over at the coarsest level
  // The next frame to render, or nothing once the cine loop is complete.
  std::optional<Step> next();
  // How long the frame of `step` took to render (a viewer reports each). With
  // adaptive sampling and exactAtRest, a pause then weighs its adaptive frame
  // against the finest frame cast whole: on data whose refined rays carry
  // most of the samples (a noisy CT) the adaptive frame is no sooner than the
  // whole one and only delays it, and the pause goes to the whole frame.
  void took(const Step& step, double seconds);
  void costsChanged() { costs_ = {}; }  // what it learnt of them no longer holds (new colours, size, nodes)
  bool converged() const { return state_ == State::Rocking || state_ == State::Done; }
  const InteractionSettings& settings() const { return settings_; }

 private:
  enum class State { Moving, Filling, Refining, Completing, Rocking, Done };
  // what follows the finest level's frame, sampled so (off: every pixel cast)
  State afterFinest(const std::string& sampling) const;
  bool adaptiveAtRest();  // whether this pause's finest frame is sampled adaptively
  InteractionSettings settings_;
  State state_ = State::Moving;
  int level_ = 0;       // current spacing
  int phaseFrames_ = 0; // coarse frames since the view changed
  int frameCounter_ = 0;
  int rock_ = 0;
  // Seconds the last pause's frames took (0: not seen yet): its adaptive
  // finest frame, the exact frame that completed it, and the finest frame
  // cast whole where a pause went straight to it; pauses since the choice
  // not made was last tried (it is tried again now and then, as a view's
  // cost changes).
  struct PauseCosts {
    double adaptive = 0, completion = 0, whole = 0;
    int sinceOtherTried = 0;
  } costs_;
};

}  // namespace vol2
