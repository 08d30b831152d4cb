// A compositor (paper §4): owns a horizontal band of the image, gathers the
// ray segments of every slab for each sample cast in it, merges them front to
// back, and passes the finished band on. Its sample array persists from frame
// to frame at display resolution: successive refinement adds to it, partial
// updating renews a part of it per frame (paper §6.3: the array lives here
// because the casters' work is fragmented by load balancing).
#include <algorithm>
#include <chrono>
#include <map>
#include <stdexcept>
#include <utility>

#include "pipeline/band_mail.h"
#include "pipeline/early_mail.h"
#include "pipeline/messages.h"
#include "pipeline/nodes.h"
#include "pipeline/square_parts.h"

namespace vol2 {

namespace {

using Clock = std::chrono::steady_clock;

class Compositor {
 public:
  Compositor(Transport& t, const NodeMap& map, int band)
      : t_(t), map_(map), band_(band), node_(map.compositor(band)) {}

  void run() {
    auto handler = [this](int from, auto& m) { handle(from, m); };
    for (;;) {
      Envelope e = t_.receive(node_);
      switch (msg::typeOf(e)) {
        case msg::Type::FrameBegin:
          begin(msg::open<msg::FrameBegin>(e).spec);
          early_.release(spec_.frame, handler);
          break;
        case msg::Type::Segments: early_.deliver(spec_.frame, e.from, msg::open<msg::Segments>(e), handler); break;
        case msg::Type::SquareRound:
          early_.deliver(spec_.frame, e.from, msg::open<msg::SquareRound>(e), handler);
          break;
        case msg::Type::RefinedPart:
          early_.deliver(spec_.frame, e.from, msg::open<msg::RefinedPart>(e), handler);
          break;
        case msg::Type::Shutdown: return;
        default: break;
      }
    }
  }

 private:
  void handle(int, const msg::Segments& m) { take(m); }
  void handle(int from, const msg::SquareRound& m) { refine(from, m); }
  void handle(int, const msg::RefinedPart& m) { take(m); }

  void begin(const FrameSpec& spec) {
    if (spec.options.width != width_ || spec.options.height != height_) resize(spec);
    spec_ = spec;
    grid_ = SampleGrid::of(spec);
    rect_ = bandRect(grid_, band_, map_.compositors);
    compositing_ = Renderer::compositingOf(spec.options.mode);
    refining_.clear();
    // what the frame before cast of the band; this frame's, if it is adaptive
    const CastMask before = std::exchange(cast_, CastMask{});
    if (spec.reuseCast && !(castFrame_ + 1 == spec.frame && before.rect == rect_))
      throw std::runtime_error("no record of what the frame before cast");
    // one slab: each segment is its ray's sample, composited as it comes (no
    // copy of them all to composite at the end)
    direct_ = map_.slabs == 1 && !spec.bypassed(Stage::Compositors);
    if (spec.deliversSquares(map_.slabs)) {
      // one finished part of each square that covers the band (no segments)
      cast_ = CastMask::over(rect_);
      slot_.clear();
      parts_.clear();
      missing_ = 0;
      units_ = workUnits(spec);
      for (const SampleRect& u : units_) missing_ += u.intersect(rect_).empty() ? 0 : 1;
      if (spec.refinesOnCompositors(map_.slabs))  // what this compositor's later rounds cost, for the master
        refinementCost_ = msg::RefinementCost{spec.frame, std::vector<msg::CastCost>(std::size_t(map_.casters)),
                                              std::vector<double>(units_.size(), 0.0), {}, {}};
    } else {
      const int casts = castSlots(spec_, rect_, slot_, spec.reuseCast ? &before : nullptr);
      parts_.assign(direct_ ? 0 : std::size_t(casts) * map_.slabs, RaySegment{});
      missing_ = std::size_t(casts) * map_.slabs;
    }
    if (missing_ == 0) finish();
  }

  void resize(const FrameSpec& spec) {
    width_ = spec.options.width, height_ = spec.options.height;
    top_ = int(long(height_) * band_ / map_.compositors);
    int bottom = int(long(height_) * (band_ + 1) / map_.compositors);
    samples_.assign(std::size_t(width_) * (bottom - top_), glm::vec4(0));
    depth_.assign(samples_.size(), std::numeric_limits<float>::infinity());
  }

  std::size_t local(int x, int y) const { return std::size_t(y - rect_.y0) * (rect_.x1 - rect_.x0) + (x - rect_.x0); }
  // where sample (x, y) of this frame's grid lives in the display-resolution array
  std::size_t pixel(int x, int y) const {
    return std::size_t(y * grid_.spacing - top_) * width_ + std::size_t(x * grid_.spacing);
  }

  void take(const msg::Segments& m) {
    if (m.frame != spec_.frame) return;
    // checked once, so that the loops below need no check per sample
    if (m.slab < 0 || m.slab >= map_.slabs ||
        !std::all_of(m.rects.begin(), m.rects.end(), [&](const SampleRect& r) { return r.inside(rect_); }))
      throw std::runtime_error("segments outside the band");
    if (slot_.empty()) throw std::runtime_error("segments in a frame whose squares arrive finished");
    if (std::size_t(std::count(m.omitted.begin(), m.omitted.end(), 0)) != m.segments.size())
      throw std::runtime_error("segments miscounted");
    std::size_t k = 0, i = 0;  // the position among those cast, its segment
    for (const SampleRect& r : m.rects)
      for (int y = r.y0; y < r.y1 && k < m.omitted.size(); ++y)
        for (int x = r.x0; x < r.x1 && k < m.omitted.size(); ++x) {
          int slot = slot_[local(x, y)];
          if (slot < 0) continue;
          RaySegment segment = m.omitted[k++] ? RaySegment{} : m.segments[i++];
          if (!direct_) {
            parts_[std::size_t(slot) * map_.slabs + m.slab] = segment;
            continue;
          }
          const RaySegment c = compositeSegments({&segment, 1}, compositing_);
          samples_[pixel(x, y)] = c.rgba, depth_[pixel(x, y)] = c.depth;
        }
    missing_ -= std::min(missing_, m.omitted.size());
    if (missing_ == 0) finish();
  }

  // Adaptive sampling with slabs, on the compositor that owns the square's
  // first row: gather one round from every slab, composite it, and either
  // ask the same casters for the next round's positions or hand the finished
  // square to the bands it covers.
  void refine(int caster, const msg::SquareRound& m) {
    if (m.frame != spec_.frame || m.slab < 0 || m.slab >= map_.slabs) return;
    auto it = refining_.find(m.unit);
    if (it == refining_.end()) it = refining_.try_emplace(m.unit, squareSampling(spec_).start(), map_.slabs).first;
    Refining& r = it->second;
    const std::size_t n = r.refinement.wanted().size();
    if (m.round != r.round || m.segments.size() != n) throw std::runtime_error("refinement round out of step");
    r.casters[std::size_t(m.slab)] = caster;
    for (std::size_t k = 0; k < n; ++k) r.parts[k * map_.slabs + m.slab] = m.segments[k];
    if (m.round > 0) addCost(caster, m.unit, m.cost);
    if (++r.received < map_.slabs) return;
    std::vector<SquareSample> composited(n);
    for (std::size_t k = 0; k < n; ++k)
      composited[k] = sampleOf(compositeSegments({&r.parts[k * map_.slabs], std::size_t(map_.slabs)}, compositing_));
    r.refinement.supply(composited);
    r.received = 0;
    ++r.round;
    if (r.refinement.complete()) {
      BandMail<msg::RefinedPart> mail(map_, msg::RefinedPart{spec_.frame, {}, {}, {}, {}});
      const SampleRect& square = units_.at(std::size_t(m.unit));
      addSquareParts(mail, grid_, square, r.refinement.square());
      mail.send(t_, node_);
      refinementCost_.units.push_back(m.unit);
      refinementCost_.cast.push_back(castOf(square, r.refinement.square()));
      refining_.erase(it);
      return;
    }
    r.parts.assign(r.refinement.wanted().size() * map_.slabs, RaySegment{});
    msg::CastPositions next{spec_.frame, m.unit, r.round,
                            {r.refinement.wanted().begin(), r.refinement.wanted().end()}};
    Bytes bytes = wire::encode(next);
    for (int node : r.casters) t_.send(node_, node, bytes);
  }

  void addCost(int caster, int unit, const msg::CastCost& c) {
    msg::CastCost& sum = refinementCost_.casters.at(std::size_t(map_.casterIndex(caster)));
    sum.seconds += c.seconds, sum.rays += c.rays, sum.samples += c.samples;
    sum.skipped += c.skipped, sum.early += c.early;
    refinementCost_.unitSeconds.at(std::size_t(unit)) += c.seconds;
  }

  void take(const msg::RefinedPart& m) {
    if (m.frame != spec_.frame) return;
    std::size_t samples = 0;
    for (const SampleRect& part : m.rects) {
      if (!part.inside(rect_)) throw std::runtime_error("refined part outside the band");
      samples += std::size_t(part.count());
    }
    if (m.rgba.size() != samples || m.depth.size() != samples || m.cast.size() != samples)
      throw std::runtime_error("refined part's samples miscounted");
    if (m.rects.size() > missing_) throw std::runtime_error("more refined parts than squares in the band");
    // an adaptive frame casts every sample of its level (no reuse, no partial updating)
    std::size_t i = 0;
    for (const SampleRect& part : m.rects)
      for (int y = part.y0; y < part.y1; ++y)
        for (int x = part.x0; x < part.x1; ++x, ++i) {
          const std::size_t at = pixel(x, y);
          samples_[at] = m.rgba[i], depth_[at] = m.depth[i];
          if (m.cast[i]) cast_.set(x, y);
        }
    missing_ -= m.rects.size();
    if (missing_ == 0) finish();
  }

  void finish() {
    auto t0 = Clock::now();
    castFrame_ = spec_.frame;
    if (spec_.refinesOnCompositors(map_.slabs)) msg::post(t_, node_, NodeMap::kMaster, refinementCost_);
    // segments kept (several slabs, or this stage by-passed) are composited now, unless by-passed
    if (!parts_.empty() && !spec_.bypassed(Stage::Compositors)) compositeParts();
    msg::BandDone out{spec_.frame, band_, rect_, {}, {}};
    const std::size_t n = rect_.empty() ? 0 : std::size_t(rect_.count());
    out.rgba.reserve(n), out.depth.reserve(n);
    for (int y = rect_.y0; y < rect_.y1; ++y) {
      const std::size_t first = pixel(rect_.x0, y), end = first + std::size_t(rect_.x1 - rect_.x0) * grid_.spacing;
      if (grid_.spacing == 1) {  // the row as it lies
        out.rgba.insert(out.rgba.end(), samples_.begin() + first, samples_.begin() + end);
        out.depth.insert(out.depth.end(), depth_.begin() + first, depth_.begin() + end);
        continue;
      }
      for (std::size_t at = first; at < end; at += grid_.spacing) {
        out.rgba.push_back(samples_[at]);
        out.depth.push_back(depth_[at]);
      }
    }
    out.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    msg::post(t_, node_, NodeMap::kResampler, std::move(out));
  }

  // several slabs: each sample this frame casts, from its slabs' segments front to back
  void compositeParts() {
    for (int y = rect_.y0; y < rect_.y1; ++y)
      for (int x = rect_.x0; x < rect_.x1; ++x)
        if (const int slot = slot_[local(x, y)]; slot >= 0) {
          RaySegment r = compositeSegments({&parts_[std::size_t(slot) * map_.slabs], std::size_t(map_.slabs)},
                                           compositing_);
          samples_[pixel(x, y)] = r.rgba;
          depth_[pixel(x, y)] = r.depth;
        }
  }

  Transport& t_;
  NodeMap map_;
  int band_, node_;
  FrameSpec spec_;
  SampleGrid grid_;
  SampleRect rect_;
  Compositing compositing_ = Compositing::Over;
  std::vector<int> slot_;          // per band sample of this frame: its index among the cast ones, or -1
  std::vector<RaySegment> parts_;  // per cast sample, one segment per slab (none if direct_)
  bool direct_ = false;            // one slab: segments go straight to the sample array
  std::size_t missing_ = 0;
  // adaptive sampling with slabs: the squares this compositor refines
  struct Refining {
    Refining(SquareRefinement r, int slabs)
        : refinement(std::move(r)), parts(refinement.wanted().size() * std::size_t(slabs)),
          casters(std::size_t(slabs), -1) {}
    SquareRefinement refinement;
    std::vector<RaySegment> parts;  // per wanted position, one segment per slab
    std::vector<int> casters;       // per slab, the node that casts this square
    int round = 0, received = 0;
  };
  std::vector<SampleRect> units_;
  std::map<int, Refining> refining_;
  // the samples of the band an adaptive frame cast (the others it filled
  // in), for the exact frame after it; of frame castFrame_ once it finished
  CastMask cast_;
  std::uint64_t castFrame_ = 0;
  msg::RefinementCost refinementCost_;
  // the persistent sample array, display resolution, rows [top_, top_ + rows)
  int width_ = 0, height_ = 0, top_ = 0;
  std::vector<glm::vec4> samples_;
  std::vector<float> depth_;
  EarlyMail<msg::Segments, msg::SquareRound, msg::RefinedPart> early_;  // parts of a frame not begun here yet
};

}  // namespace

void runCompositor(Transport& t, const NodeMap& map, int band) { Compositor(t, map, band).run(); }

}  // namespace vol2
