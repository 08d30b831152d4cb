// A ray caster (paper §4): for each assignment of units the master gives it,
// casts the units' rays through its slab and sends the ray segments to the
// compositors that own those rows, then reports each unit's cost and asks for
// more.
#include <algorithm>
#include <chrono>
#include <memory>
#include <optional>
#include <stdexcept>
#include <thread>

#include "pipeline/band_mail.h"
#include "pipeline/messages.h"
#include "pipeline/nodes.h"
#include "pipeline/square_parts.h"
#include "pipeline/volume_part.h"
#include "render/ray_blocks.h"
#include "vol2/error.h"
#include "sampling/adaptive_square.h"

namespace vol2 {

namespace {

using Clock = std::chrono::steady_clock;

class Caster {
 public:
  Caster(Transport& t, const NodeMap& map, int index, const Renderer& r, double delay)
      : t_(t), map_(map), index_(index), node_(map.caster(index)), slab_(map.slabOf(index)),
        renderer_(&r), delay_(delay), segments_(map, {}), squares_(map, {}) {}

  void run() {
    for (;;) {
      Envelope e = t_.receive(node_);
      switch (msg::typeOf(e)) {
        case msg::Type::FrameBegin: begin(msg::open<msg::FrameBegin>(e).spec); break;
        case msg::Type::WorkAssign: {
          auto a = msg::open<msg::WorkAssign>(e);
          if (a.frame != spec_.frame) break;
          if (a.units.empty()) sendMail();  // no more work in this frame
          else cast(a.units, a.castBefore);
          break;
        }
        case msg::Type::CastPositions: {
          auto c = msg::open<msg::CastPositions>(e);
          if (c.frame == spec_.frame) castRound(e.from, c.unit, c.round, c.positions);
          break;
        }
        case msg::Type::VolumeUpdate: takeNewData(msg::open<msg::VolumeUpdate>(e)); break;
        case msg::Type::Shutdown: return;
        default: break;
      }
    }
  }

 private:
  // New data for this caster's slab: its own renderer from now on (the one
  // shared with the slab's other casters on this rank stays as it was for
  // them until their update arrives); the next frame is prepared with it.
  void takeNewData(const msg::VolumeUpdate& u) {
    Volume part = partOf(u);
    const std::vector<Slab> slabs = Slab::split(part.wholeDims(), map_.slabs);
    if (int(slabs.size()) != map_.slabs) throw InputError(part.source, "the new volume is too thin for the slabs");
    own_ = std::make_unique<Renderer>(part, slabInPart(part, slabs[std::size_t(slab_)]));
    renderer_ = own_.get();
    frame_.reset();
    spec_.frame = 0;  // what is still queued of the frame in progress is stale: dropped
  }

  void begin(FrameSpec spec) {
    // the meshes of this frame: those it brings, or those kept from the first frame of its generation
    std::vector<TriangleMesh>& meshes = spec.options.geometry.meshes;
    if (!meshes.empty()) meshes_ = std::move(meshes), meshGeneration_ = spec.meshGeneration;
    else if (spec.meshGeneration != meshGeneration_ && spec.meshGeneration != 0)
      throw std::runtime_error("a frame's meshes never came");
    spec_ = spec;
    units_ = workUnits(spec);
    grid_ = SampleGrid::of(spec);
    frame_.reset();
    if (!spec.bypassed(Stage::Casters)) {
      // the kept meshes are lent to the frame's options while it is prepared,
      // not copied (the frame keeps their faces, the renderer's field the
      // meshes they came from), and given back however preparing ends
      struct Lend {
        std::vector<TriangleMesh>&to, &kept;
        bool lent;
        ~Lend() {
          if (lent) to.swap(kept);
        }
      } lend{spec.options.geometry.meshes, meshes_, spec.meshGeneration != 0};
      if (lend.lent) lend.to.swap(lend.kept);
      frame_.emplace(renderer_->prepare(spec.camera, spec.options));
    }
    // what an abandoned frame left unsent is dropped with it
    segments_ = BandMail(map_, msg::Segments{spec.frame, slab_, {}, {}, {}});
    squares_ = BandMail(map_, msg::RefinedPart{spec.frame, {}, {}, {}, {}});
  }

  // The units in order, then their costs to the master. What they give each
  // band is gathered (BandMail) and sent once it covers kMailSamples or the
  // frame has no more work for this caster: each message wakes a compositor,
  // which on a machine with few cores takes the time from the casters.
  // Checked after each unit: an assignment may be a quarter of the frame,
  // and the compositors should not wait for all of it.
  void cast(const std::vector<std::int32_t>& units, const std::vector<CastMask>& castBefore) {
    if (spec_.reuseCast && castBefore.size() != units.size()) throw std::runtime_error("work without its cast masks");
    msg::WorkDone done{spec_.frame, slab_, {}, {}, {}};
    for (std::size_t i = 0; i < units.size(); ++i) {
      const int unit = units[i];
      done.units.push_back(unit);
      if (spec_.refinesOnCompositors(map_.slabs)) done.costs.push_back(castFirstRound(unit));
      else cast(unit, spec_.reuseCast ? &castBefore[i] : nullptr, done);
      if (segments_.positions() + squares_.positions() >= kMailSamples) sendMail();
    }
    msg::post(t_, node_, NodeMap::kMaster, std::move(done));
  }

  void sendMail() {
    segments_.send(t_, node_);
    squares_.send(t_, node_);
  }

  // One unit, its cost (and with adaptive sampling the samples it cast) added
  // to `done`. `castBefore`: what the frame before cast of it (reuseCast).
  void cast(int unit, const CastMask* castBefore, msg::WorkDone& done) {
    auto t0 = Clock::now();
    const SampleRect& rect = units_.at(unit);
    RenderStats stats;
    std::uint64_t rays = 0;
    if (spec_.deliversSquares(map_.slabs)) {
      const AdaptiveSquare square = sampleAdaptively(rect, stats);
      addSquareParts(squares_, grid_, rect, square);
      done.cast.push_back(castOf(rect, square));
      rays = std::uint64_t(square.raysCast);
    } else {
      if (castBefore && !(castBefore->rect == rect && castBefore->whole()))
        throw std::runtime_error("a cast mask that does not fit its unit");
      rays = castSegments(rect, stats, segments_, castBefore);
    }
    if (delay_ > 0) std::this_thread::sleep_for(std::chrono::duration<double>(delay_));
    done.costs.push_back({std::chrono::duration<double>(Clock::now() - t0).count(), frame_ ? rays : 0,
                          stats.samples, stats.samplesSkipped, stats.raysTerminatedEarly});
  }

  // Every sample of the unit this frame casts, as this slab's segments for
  // the compositors of the bands it covers; returns how many.
  std::uint64_t castSegments(const SampleRect& rect, RenderStats& stats, BandMail<msg::Segments>& mail,
                             const CastMask* castBefore) {
    std::uint64_t rays = 0;
    for (int band = 0; band < map_.compositors; ++band) {
      SampleRect part = rect.intersect(bandRect(grid_, band, map_.compositors));
      if (part.empty()) continue;
      msg::Segments& m = mail.to(band);
      if (const std::size_t n = castPart(part, stats, m, castBefore); n > 0) m.rects.push_back(part), rays += n;
    }
    return rays;
  }

  // The samples of `part` this frame casts, in row-major order (as a
  // Segments message holds them), cast a block of 4x4 positions at a time
  // (castInBlocks) into `cast_`, then added to `m`: each position's omitted
  // flag, and its segment unless omissible; returns how many positions.
  std::size_t castPart(const SampleRect& part, RenderStats& stats, msg::Segments& m, const CastMask* castBefore) {
    const int width = part.x1 - part.x0;
    const auto count = std::size_t(castSlots(spec_, part, slot_, castBefore));
    if (!frame_) {  // by-passed: the messages as large as they would be without omissions
      m.omitted.resize(m.omitted.size() + count, 0);
      m.segments.resize(m.segments.size() + count);
      return count;
    }
    cast_.resize(std::max(cast_.size(), count));
    castInBlocks(
        part.x0, part.y0, part.x1, part.y1, grid_.spacing,
        [&](int x, int y) { return std::ptrdiff_t(slot_[std::size_t(y - part.y0) * width + (x - part.x0)]); },
        [&](const double* px, const double* py, int n, RaySegment* segments) {
          frame_->castMany(px, py, n, segments, stats);
        },
        [&](std::ptrdiff_t to, const RaySegment& segment) { cast_[std::size_t(to)] = segment; });
    for (std::size_t k = 0; k < count; ++k) {
      const bool omit = omissible(cast_[k]);
      m.omitted.push_back(omit);
      if (!omit) m.segments.push_back(cast_[k]);
    }
    return count;
  }

  // Whether a segment can stay out of the compositor's mail, which then
  // takes RaySegment{} for it, to the same effect: with one slab the
  // compositor keeps of each ray's only segment its colour and depth, and
  // one of no colour and no depth composites to what RaySegment{} does
  // (nothing); with several, those that compositeSegments passes over.
  bool omissible(const RaySegment& s) const {
    if (map_.slabs > 1) return isEmpty(s);
    return s.rgba == glm::vec4(0) && s.depth == std::numeric_limits<float>::infinity();
  }

  // The square with its replicated far edges (shared with the neighbours, so
  // no seams), sampled coarsely and refined where samples differ, each
  // round's rays cast together.
  AdaptiveSquare sampleAdaptively(const SampleRect& rect, RenderStats& stats) {
    SquareRefinement refinement = squareSampling(spec_).start();
    std::vector<RaySegment> segments;
    std::vector<SquareSample> samples;
    while (!refinement.complete()) {
      castPositions(rect, refinement.wanted(), stats, segments);
      samples.clear();
      for (const RaySegment& r : segments) samples.push_back(sampleOf(r));
      refinement.supply(samples);
    }
    return std::move(refinement).result();
  }
  // The rays at positions of a square (indices into its (side+1)^2 grid), as
  // one batch in Z order.
  void castPositions(const SampleRect& rect, const std::vector<int>& positions, RenderStats& stats,
                     std::vector<RaySegment>& out) const {
    const int row = squareSampling(spec_).side + 1;  // positions per row of the square
    const int n = int(positions.size());
    std::vector<int> x(positions.size()), y(positions.size());
    for (int i = 0; i < n; ++i) x[i] = rect.x0 + positions[i] % row, y[i] = rect.y0 + positions[i] / row;
    out.resize(positions.size());
    castInZOrder(x.data(), y.data(), n, grid_.spacing, out.data(),
                 [&](const double* px, const double* py, int m, RaySegment* segments) {
                   frame_->castMany(px, py, m, segments, stats);
                 });
  }
  // The square's first round (its coarse lattice) goes to the square's
  // refiner; the master hears of it as of any unit, so that it hands out
  // more while the compositor decides on the rest of this one.
  msg::CastCost castFirstRound(int unit) {
    const SquareRefinement first = squareSampling(spec_).start();
    const SampleRect& rect = units_.at(unit);
    return castRound(map_.compositor(bandOfRow(grid_, rect.y0, map_.compositors)), unit, 0, first.wanted());
  }

  // Cast positions of a square (indices into its (side+1)^2 grid) and send
  // the segments to `refiner`.
  msg::CastCost castRound(int refiner, int unit, int round, const std::vector<int>& positions) {
    auto t0 = Clock::now();
    const SampleRect& rect = units_.at(unit);
    RenderStats stats;
    msg::SquareRound out{spec_.frame, unit, slab_, round, {}, {}};
    castPositions(rect, positions, stats, out.segments);
    if (delay_ > 0) std::this_thread::sleep_for(std::chrono::duration<double>(delay_));
    out.cost = {std::chrono::duration<double>(Clock::now() - t0).count(), out.segments.size(), stats.samples,
                stats.samplesSkipped, stats.raysTerminatedEarly};
    const msg::CastCost cost = out.cost;
    msg::post(t_, node_, refiner, std::move(out));
    return cost;
  }

  Transport& t_;
  NodeMap map_;
  int index_, node_, slab_;
  const Renderer* renderer_;
  std::unique_ptr<Renderer> own_;  // after a data update
  double delay_;
  FrameSpec spec_;
  std::vector<SampleRect> units_;
  SampleGrid grid_;
  std::optional<Frame> frame_;
  std::vector<TriangleMesh> meshes_;  // of generation meshGeneration_
  std::uint64_t meshGeneration_ = 0;
  static constexpr std::size_t kMailSamples = 16384;  // 512 KB of segments: four full-resolution squares
  BandMail<msg::Segments> segments_;  // what this frame's units gave each band, not sent yet
  BandMail<msg::RefinedPart> squares_;
  // castPart's, kept from part to part: where each position's segment goes,
  // and the part's segments before they go to the mail
  std::vector<int> slot_;
  std::vector<RaySegment> cast_;
};

}  // namespace

void runCaster(Transport& t, const NodeMap& map, int index, const Renderer& renderer, double delay) {
  Caster(t, map, index, renderer, delay).run();
}

}  // namespace vol2
