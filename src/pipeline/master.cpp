// The master (paper §4, §6.2): starts each frame on every node and hands out
// work units first come, first served — sample rows top to bottom, or sample
// squares in descending order of what each cost in the previous frame — a
// few at a time where they are cheap (see takeAssignment).
#include <algorithm>
#include <deque>
#include <numeric>

#include "pipeline/messages.h"
#include "pipeline/nodes.h"

namespace vol2 {

namespace {

class Master {
 public:
  Master(Transport& t, const NodeMap& map) : t_(t), map_(map) {}

  void run() {
    for (;;) {
      Envelope e = t_.receive(NodeMap::kMaster);
      switch (msg::typeOf(e)) {
        case msg::Type::RenderRequest: begin(msg::open<msg::RenderRequest>(e).spec); break;
        case msg::Type::WorkDone: {
          auto d = msg::open<msg::WorkDone>(e);
          record(e.from, d);
          handOut(e.from, d.slab);
          break;
        }
        case msg::Type::RefinementCost: {
          auto r = msg::open<msg::RefinementCost>(e);
          record(r);
          break;
        }
        case msg::Type::Shutdown:
          for (int n = 2; n < map_.count(); ++n) msg::post(t_, NodeMap::kMaster, n, msg::Shutdown{});
          return;
        default: break;
      }
    }
  }

 private:
  void begin(FrameSpec spec) {
    const std::vector<SampleRect> rects = workUnits(spec);
    const int units = int(rects.size());
    // what the frame before cast: only if it is this frame's grid, and every square's mask came in
    castBefore_.clear();
    if (spec.reuseCast && castFrame_ + 1 == spec.frame && cast_.size() == rects.size() &&
        std::equal(rects.begin(), rects.end(), cast_.begin(), [](const SampleRect& r, const CastMask& m) {
          return m.rect == r && m.whole();
        }))
      castBefore_ = std::move(cast_);
    else
      spec.reuseCast = 0;  // every sample cast, but for a coarser level's (reuseSpacing)
    cast_.assign(spec.deliversSquares(map_.slabs) ? rects.size() : 0, CastMask{});
    spec_ = spec;
    // costs carry over from the previous frame while the units stay the same
    if (int(lastCost_.size()) != units) lastCost_.assign(units, 0.0);
    std::vector<int> order(units);
    std::iota(order.begin(), order.end(), 0);
    if (spec.balance == Balance::Squares && !spec.bypassed(Stage::Master))
      std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return lastCost_[a] > lastCost_[b]; });
    queues_.assign(map_.slabs, std::deque<int>(order.begin(), order.end()));
    queuedCost_.assign(map_.slabs, std::accumulate(lastCost_.begin(), lastCost_.end(), 0.0));
    outstanding_ = units * map_.slabs;
    // with adaptive sampling on the compositors, each reports what its later rounds cost
    refinementReports_ = spec.refinesOnCompositors(map_.slabs) ? map_.compositors : 0;
    stats_ = msg::FrameStats{};
    stats_.frame = spec.frame;
    stats_.casters.assign(map_.casters, {});
    stats_.handedOut.assign(map_.slabs, {});
    stats_.unitCost.assign(units, 0.0);
    stats_.unitCaster.assign(units, -1);
    // The casters start first, the compositors and the resampler after
    // (what reaches those before their start waits there: EarlyMail): on a
    // machine with few cores each wake-up can take the master's core, and
    // starting the resampler (its new image) and the compositors first kept
    // the casters waiting up to half of a coarse frame.
    const Bytes bytes = wire::encode(msg::FrameBegin{spec});
    for (int c = 0; c < map_.casters; ++c) t_.send(NodeMap::kMaster, map_.caster(c), bytes);
    // Each caster's first two assignments go out behind the frame's start
    // (the largest first, one to each caster in turn): from then on a caster
    // finds the next one queued when it reports one done. It never idles for
    // an answer; asking for the first cost a round trip and two wake-ups a
    // caster at the start of every frame.
    for (int round = 0; round < 2; ++round)
      for (int c = 0; c < map_.casters; ++c) {
        const int slab = map_.slabOf(c);
        if (round == 0 || !queues_.at(std::size_t(slab)).empty()) handOut(map_.caster(c), slab);
      }
    for (int n = NodeMap::kResampler; n < map_.caster(0); ++n) t_.send(NodeMap::kMaster, n, bytes);
    if (outstanding_ == 0 && refinementReports_ == 0) finish();
  }

  void handOut(int node, int slab) {
    msg::WorkAssign a{spec_.frame, takeAssignment(slab), {}};
    if (spec_.reuseCast)
      for (int unit : a.units) a.castBefore.push_back(castBefore_.at(std::size_t(unit)));
    auto& handed = stats_.handedOut[std::size_t(slab)];
    handed.insert(handed.end(), a.units.begin(), a.units.end());
    if (!a.units.empty() && !spec_.bypassed(Stage::Master)) ++stats_.casters.at(map_.casterIndex(node)).assignments;
    msg::post(t_, NodeMap::kMaster, node, std::move(a));
  }

  // The next units of the slab's queue for one caster: as many as make up a
  // share 1 / (2 casters of the slab) of the queue's predicted work (guided
  // self-scheduling: large assignments first, smaller ones as the queue
  // empties, so that the last ones still balance), at least one; one unit
  // where the costs are not known yet (the first frame, or new units). Each
  // assignment costs two messages and their wake-ups, which take the
  // casters' time on a machine with few cores: a coarse level's 64-pixel
  // square casts in tens of microseconds, less than that; a full-resolution
  // frame went out in 50 assignments of one or two units under a 0.5 ms cap,
  // and in 15-20 without it.
  std::vector<std::int32_t> takeAssignment(int slab) {
    auto& q = queues_.at(std::size_t(slab));
    std::vector<std::int32_t> units;
    if (q.empty()) return units;
    double& left = queuedCost_.at(std::size_t(slab));
    const int casters = (map_.casters - slab - 1) / map_.slabs + 1;
    const double most = left / (2.0 * casters);
    double taken = 0;
    do {
      taken += lastCost_[std::size_t(q.front())];
      units.push_back(q.front());
      q.pop_front();
    } while (!q.empty() && lastCost_[std::size_t(q.front())] > 0 && taken + lastCost_[std::size_t(q.front())] <= most);
    left -= taken;
    return units;
  }

  void record(int node, msg::WorkDone& d) {
    if (d.frame != spec_.frame || d.costs.size() != d.units.size()) return;
    keepCast(d.units, d.cast);
    for (std::size_t i = 0; i < d.units.size(); ++i) record(node, d.slab, d.units[i], d.costs[i]);
  }
  // the samples each of `units` cast, for the frame after (a unit's mask
  // comes once: from its caster, or with slabs from its refiner)
  void keepCast(const std::vector<std::int32_t>& units, std::vector<CastMask>& cast) {
    if (cast.size() != units.size()) return;
    for (std::size_t i = 0; i < units.size(); ++i)
      if (std::size_t(units[i]) < cast_.size()) cast_[std::size_t(units[i])] = std::move(cast[i]);
  }

  void record(int node, int slab, int unit, const msg::CastCost& cost) {
    if (!spec_.bypassed(Stage::Master)) {
      auto& c = stats_.casters.at(map_.casterIndex(node));
      ++c.units;
      c.rays += cost.rays, c.samples += cost.samples, c.seconds += cost.seconds;
      stats_.unitCost.at(unit) += cost.seconds;
      if (slab == 0) stats_.unitCaster[unit] = map_.casterIndex(node);
      stats_.rays += cost.rays, stats_.samples += cost.samples;
      stats_.skipped += cost.skipped, stats_.early += cost.early;
    }
    if (--outstanding_ == 0 && refinementReports_ == 0) finish();
  }

  void record(msg::RefinementCost& r) {
    if (r.frame != spec_.frame) return;
    keepCast(r.units, r.cast);
    if (!spec_.bypassed(Stage::Master)) {
      for (std::size_t c = 0; c < r.casters.size() && c < stats_.casters.size(); ++c) {
        const msg::CastCost& k = r.casters[c];
        stats_.casters[c].rays += k.rays, stats_.casters[c].samples += k.samples;
        stats_.casters[c].seconds += k.seconds;
        stats_.rays += k.rays, stats_.samples += k.samples, stats_.skipped += k.skipped, stats_.early += k.early;
      }
      for (std::size_t u = 0; u < r.unitSeconds.size() && u < stats_.unitCost.size(); ++u)
        stats_.unitCost[u] += r.unitSeconds[u];
    }
    if (--refinementReports_ == 0 && outstanding_ == 0) finish();
  }

  void finish() {
    lastCost_ = stats_.unitCost;  // 0th-order prediction of the next frame's costs
    castFrame_ = spec_.frame;
    msg::post(t_, NodeMap::kMaster, NodeMap::kFrontEnd, stats_);
  }

  Transport& t_;
  NodeMap map_;
  FrameSpec spec_;
  std::vector<std::deque<int>> queues_;  // per slab
  std::vector<double> queuedCost_;       // per slab: the last frame's cost of the units still queued
  std::vector<double> lastCost_;
  // adaptive frames: what each square cast (of frame castFrame_ once it is
  // finished), and in the frame after, what the frame before cast
  std::vector<CastMask> cast_, castBefore_;
  std::uint64_t castFrame_ = 0;
  int outstanding_ = 0;
  int refinementReports_ = 0;
  msg::FrameStats stats_;
};

}  // namespace

void runMaster(Transport& t, const NodeMap& map) { Master(t, map).run(); }

}  // namespace vol2
