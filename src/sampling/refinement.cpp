#include "sampling/refinement.h"

#include <algorithm>
#include <cmath>

#include "vol2/error.h"

namespace vol2 {

static bool powerOfTwo(int v) { return v > 0 && (v & (v - 1)) == 0; }

RefinementSchedule::RefinementSchedule(const InteractionSettings& s) : settings_(s) {
  if (!powerOfTwo(s.coarsest) || !powerOfTwo(s.finest) || s.finest > s.coarsest || s.coarsest > 64)
    throw InputError("--refine", "expected FROM:TO pixel spacings, powers of two with 64 >= FROM >= TO >= 1");
  if (s.partialPhases != 1 && s.partialPhases != 2 && s.partialPhases != 4)
    throw InputError("--partial", "must be 100, 50 or 25");
  if (s.rockFrames < 0 || s.rockFrames > 64) throw InputError("--rock", "must be 0 to 64 frames");
  viewChanged();
}

void RefinementSchedule::viewChanged() {
  state_ = State::Moving;
  level_ = settings_.adaptive == "off" ? settings_.coarsest : std::max(settings_.finest, settings_.coarsest / 4);
  phaseFrames_ = 0;
  rock_ = 0;
}

RefinementSchedule::State RefinementSchedule::afterFinest(const std::string& sampling) const {
  if (settings_.exactAtRest && !castsEveryPixel(sampling, settings_.finest, settings_.coarsest))
    return State::Completing;
  return settings_.rockFrames > 0 ? State::Rocking : State::Done;
}

void RefinementSchedule::took(const Step& step, double seconds) {
  const FrameRequest& q = step.request;
  if (step.rockFrame >= 0 || q.spacing != settings_.finest || settings_.adaptive == "off") return;
  if (q.adaptive != "off") costs_.adaptive = seconds;
  else if (q.reuseAdaptive) costs_.completion = seconds;
  else costs_.whole = seconds;
}

// Until a pause's adaptive frame and its completion have been seen, it is
// sampled adaptively. Then while the adaptive frame took less than the
// completion (which casts the other two thirds of the rays or more); once a
// pause went to the whole frame, while it takes less than kSooner of that
// (a quicker first image is worth the completion after it). Where both have
// been seen, the choice not made is tried again every kRetry pauses.
bool RefinementSchedule::adaptiveAtRest() {
  constexpr double kSooner = 0.75;
  constexpr int kRetry = 8;
  PauseCosts& c = costs_;
  if (!settings_.exactAtRest || c.adaptive == 0 || (c.whole == 0 && c.completion == 0)) return true;
  if (c.whole == 0) return c.adaptive < c.completion;
  const bool adaptive = c.adaptive < kSooner * c.whole;
  if (++c.sinceOtherTried < kRetry) return adaptive;
  c.sinceOtherTried = 0;
  return !adaptive;
}

std::optional<RefinementSchedule::Step> RefinementSchedule::next() {
  Step step;
  step.request.filter = settings_.filter;
  step.request.adaptive = settings_.adaptive;
  step.request.threshold = settings_.threshold;
  switch (state_) {
    case State::Moving:
    case State::Filling:
    {
      // coarse frames; with partial updating, one phase of the grid each, so
      // that the coarsest level has filled in after `partialPhases` frames
      // (an adaptive frame renews its whole level: one fills it)
      const int phases = settings_.adaptive == "off" ? settings_.partialPhases : 1;
      step.request.spacing = level_;
      step.request.partialPhases = phases;
      step.request.partialPhase = frameCounter_ % phases;
      ++phaseFrames_;
      state_ = phaseFrames_ >= phases ? State::Refining : State::Filling;
      break;
    }
    case State::Refining:
      if (level_ > settings_.finest) {
        // an adaptive frame samples its squares anew whatever came before
        // (it reuses nothing), so a level between would only delay the
        // finest: it comes next
        const bool adaptive = settings_.adaptive != "off";
        step.request.reuseSpacing = adaptive ? 0 : level_;
        level_ = adaptive ? settings_.finest : level_ / 2;
        step.request.spacing = level_;
        // or the whole frame, where the adaptive one proved no sooner (the
        // moving frames' samples are partly filled in: nothing to reuse)
        if (adaptive && !adaptiveAtRest()) step.request.adaptive = "off";
        if (level_ == settings_.finest) state_ = afterFinest(step.request.adaptive);
        break;
      }
      state_ = afterFinest(settings_.adaptive);
      return next();
    case State::Completing:
      // what the adaptive frame before cast (its squares' first lattice
      // whole, and where they were refined) is on the compositors, not cast
      // again: this frame casts what it filled in. Where the master cannot
      // reuse those (it lacks a square's mask of that frame), the lattice
      // alone is reused (reuseSpacing)
      step.request.spacing = settings_.finest;
      step.request.adaptive = "off";
      step.request.reuseAdaptive = true;
      step.request.reuseSpacing = adaptiveStart(settings_.finest, settings_.coarsest);
      state_ = settings_.rockFrames > 0 ? State::Rocking : State::Done;
      break;
    case State::Rocking:
      // an oscillating turn, one period over the loop's frames
      step.request.spacing = settings_.finest;
      if (settings_.exactAtRest) step.request.adaptive = "off";
      step.rockFrame = rock_;
      step.rockAzimuth = settings_.rockAmplitude * std::sin(2 * M_PI * rock_ / settings_.rockFrames);
      if (++rock_ == settings_.rockFrames) state_ = State::Done;
      break;
    case State::Done:
      return std::nullopt;
  }
  const FrameRequest& q = step.request;
  step.request.adaptiveFrom = adaptiveStart(q.spacing, settings_.coarsest);
  step.converged = q.spacing == settings_.finest &&
                   (castsEveryPixel(q.adaptive, q.spacing, settings_.coarsest) || !settings_.exactAtRest);
  ++frameCounter_;
  return step;
}

}  // namespace vol2
