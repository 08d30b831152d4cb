#pragma once
// The messages the pipeline's nodes exchange. Each is a plain value with a
// type tag and its field list (see wire.h); they travel as bytes, or within
// one process as they are (msg::post).
#include <cstdint>
#include <memory>
#include <vector>

#include "pipeline/cast_mask.h"
#include "pipeline/frame_spec.h"
#include "pipeline/work_units.h"
#include "pipeline/wire.h"
#include "vol2/renderer.h"

namespace vol2::msg {

enum class Type : std::uint8_t {
  RenderRequest, FrameBegin, WorkAssign, Segments, WorkDone, BandDone, FrameDone,
  FrameStats, Shutdown, Error, SquareRound, CastPositions, RefinedPart, RefinementCost, StartPipeline,
  VolumeUpdate, Preempt
};

// front end -> master: render this frame
struct RenderRequest {
  static constexpr Type kType = Type::RenderRequest;
  FrameSpec spec;
  template <class A> void fields(A& a) { a(spec); }
};

// master -> every caster, compositor and the resampler
struct FrameBegin {
  static constexpr Type kType = Type::FrameBegin;
  FrameSpec spec;
  template <class A> void fields(A& a) { a(spec); }
};

// master -> caster: cast these units, in this order (none: no more work in
// this frame); with FrameSpec::reuseCast, what the frame before cast of each
struct WorkAssign {
  static constexpr Type kType = Type::WorkAssign;
  std::uint64_t frame = 0;
  std::vector<std::int32_t> units;
  std::vector<CastMask> castBefore;  // per unit, or none
  template <class A> void fields(A& a) { a(frame, units, castBefore); }
};

// caster -> compositor: the ray segments of one slab for the samples this
// frame casts in parts of units inside the compositor's band: each of
// `rects` row by row, one rect after the other (the parts of several units)
struct Segments {
  static constexpr Type kType = Type::Segments;
  std::uint64_t frame = 0;
  int slab = 0;
  std::vector<SampleRect> rects;
  // One per position the frame casts in `rects` (in their order): 1 where
  // its segment was left out, as one the compositor would make nothing of
  // (Caster::omissible: most rays of a sparse volume's dvr frame); the
  // compositor takes RaySegment{} for it. `segments` holds the others'.
  std::vector<std::uint8_t> omitted;
  std::vector<RaySegment> segments;
  template <class A> void fields(A& a) { a(frame, slab, rects, omitted, segments); }
};

// Adaptive sampling with slabs (FrameSpec::refinesOnCompositors): every slab
// must sample a square at the same positions, so the compositor that owns the
// square's first row (its refiner) chooses them from the composited samples,
// one round at a time (SquareRefinement).
//
// The casting cost of a round, as the casters report it.
struct CastCost {
  double seconds = 0;
  std::uint64_t rays = 0, samples = 0, skipped = 0, early = 0;
  template <class A> void fields(A& a) { a(seconds, rays, samples, skipped, early); }
};
// caster -> master: the units of an assignment are done, each at its cost
// (and the caster wants more); squares it sampled adaptively on its own (one
// slab), with the samples it cast
struct WorkDone {
  static constexpr Type kType = Type::WorkDone;
  std::uint64_t frame = 0;
  int slab = 0;
  std::vector<std::int32_t> units;
  std::vector<CastCost> costs;  // per unit
  std::vector<CastMask> cast;   // per unit, or none
  template <class A> void fields(A& a) { a(frame, slab, units, costs, cast); }
};
// caster -> refiner: one slab's segments for the positions of one round
struct SquareRound {
  static constexpr Type kType = Type::SquareRound;
  std::uint64_t frame = 0;
  int unit = 0, slab = 0, round = 0;
  std::vector<RaySegment> segments;
  CastCost cost;
  template <class A> void fields(A& a) { a(frame, unit, slab, round, segments, cost); }
};
// refiner -> the caster of each slab that cast the square's first round:
// cast these positions (indices into the square's (side+1)^2 grid)
struct CastPositions {
  static constexpr Type kType = Type::CastPositions;
  std::uint64_t frame = 0;
  int unit = 0, round = 0;
  std::vector<std::int32_t> positions;
  template <class A> void fields(A& a) { a(frame, unit, round, positions); }
};
// refiner (or, with one slab, the square's caster: FrameSpec::deliversSquares)
// -> the compositor of each band a square covers: its finished samples there
// (every sample of each of `rects`, row by row, one rect after the other:
// the parts of several squares, or of one refined square)
struct RefinedPart {
  static constexpr Type kType = Type::RefinedPart;
  std::uint64_t frame = 0;
  std::vector<SampleRect> rects;
  std::vector<glm::vec4> rgba;
  std::vector<float> depth;
  std::vector<std::uint8_t> cast;  // 1 where the sample was cast, 0 where filled in
  template <class A> void fields(A& a) { a(frame, rects, rgba, depth, cast); }
};
// compositor -> master, once its band is done: what the rounds after the
// first cost (the first is in the casters' WorkDone), per caster and unit,
// and the samples cast of each square it refined
struct RefinementCost {
  static constexpr Type kType = Type::RefinementCost;
  std::uint64_t frame = 0;
  std::vector<CastCost> casters;
  std::vector<double> unitSeconds;
  std::vector<std::int32_t> units;  // the squares it refined
  std::vector<CastMask> cast;       // per square of `units`
  template <class A> void fields(A& a) { a(frame, casters, unitSeconds, units, cast); }
};

// compositor -> resampler: the finished samples of one band
struct BandDone {
  static constexpr Type kType = Type::BandDone;
  std::uint64_t frame = 0;
  int band = 0;
  SampleRect rect;
  std::vector<glm::vec4> rgba;
  std::vector<float> depth;
  double seconds = 0;
  template <class A> void fields(A& a) { a(frame, band, rect, rgba, depth, seconds); }
};

// resampler -> front end: the display image
struct FrameDone {
  static constexpr Type kType = Type::FrameDone;
  std::uint64_t frame = 0;
  int width = 0, height = 0;
  std::vector<glm::vec4> rgba;
  std::vector<float> depth;
  double compositeSeconds = 0, resampleSeconds = 0;
  template <class A> void fields(A& a) {
    a(frame, width, height, rgba, depth, compositeSeconds, resampleSeconds);
  }
};

// master -> front end: how the work went, once every unit is done
struct CasterReport {
  int units = 0, assignments = 0;
  std::uint64_t rays = 0, samples = 0;
  double seconds = 0;
  template <class A> void fields(A& a) { a(units, assignments, rays, samples, seconds); }
};
struct FrameStats {
  static constexpr Type kType = Type::FrameStats;
  std::uint64_t frame = 0;
  std::vector<CasterReport> casters;
  std::vector<std::vector<int>> handedOut;
  std::vector<double> unitCost;
  std::vector<int> unitCaster;
  std::uint64_t rays = 0, samples = 0, skipped = 0, early = 0;
  template <class A> void fields(A& a) {
    a(frame, casters, handedOut, unitCost, unitCaster, rays, samples, skipped, early);
  }
};

// any node -> front end: this node cannot go on
struct Error {
  static constexpr Type kType = Type::Error;
  int node = -1;
  std::string what;
  template <class A> void fields(A& a) { a(node, what); }
};

// front end -> each caster: new data (dynamic data update, paper §7.1): the
// z-slices of the caster's slab and ghost layer of a new volume
struct VolumeUpdate {
  static constexpr Type kType = Type::VolumeUpdate;
  glm::ivec3 dims{0}, wholeDims{0};
  int zBegin = 0;
  VoxelType type = VoxelType::UInt8;
  glm::dvec3 spacing{1}, origin{0};
  glm::dmat3 direction{1.0};
  double valueScale = 1, valueOffset = 0;
  double storedLo = 0, storedHi = 0;  // of the whole new volume
  std::string source;
  Bytes voxels;
  template <class A> void fields(A& a) {
    a(dims, wholeDims, zBegin, type, spacing, origin, direction, valueScale, valueOffset, storedLo, storedHi, source,
      voxels);
  }
};

// front end -> itself: new data went out; the frame in progress is abandoned
// and rendered again
struct Preempt {
  static constexpr Type kType = Type::Preempt;
  template <class A> void fields(A&) {}
};

// rank 0 -> every other MPI rank: start your nodes of a pipeline of this shape
struct StartPipeline {
  static constexpr Type kType = Type::StartPipeline;
  int casters = 0, compositors = 0, slabs = 0;
  Balance balance = Balance::Squares;
  std::uint8_t bypass = 0;
  int slowCaster = -1;
  double slowCasterSeconds = 0;
  static StartPipeline of(const PipelineShape& s) {
    return {s.casters, s.compositors, s.slabs, s.balance, s.bypass, s.slowCaster, s.slowCasterSeconds};
  }
  PipelineShape shape() const { return {casters, compositors, slabs, balance, bypass, slowCaster, slowCasterSeconds}; }
  template <class A> void fields(A& a) { a(casters, compositors, slabs, balance, bypass, slowCaster, slowCasterSeconds); }
};

struct Shutdown {
  static constexpr Type kType = Type::Shutdown;
  template <class A> void fields(A&) {}
};

inline Type typeOf(const Bytes& b) {
  if (b.empty()) throw std::runtime_error("empty message");
  return Type(b[0]);
}

template <class M> M decode(const Bytes& b) {
  wire::Reader r(b);
  Type t;
  M m;
  r(t, m);
  if (t != M::kType || !r.atEnd()) throw std::runtime_error("malformed message");
  return m;
}

// A message handed over in its typed form (see Letter).
template <class M>
class Posted : public Letter {
 public:
  explicit Posted(M m) : m_(std::move(m)) {}
  std::uint8_t type() const override { return std::uint8_t(M::kType); }
  std::size_t size() const override { return wire::encodedSize(m_); }
  Bytes encode() const override { return wire::encode(m_); }
  M take() { return std::move(m_); }

 private:
  M m_;
};

// Sends one message to one node; the same encoded bytes for several nodes
// go with Transport::send.
template <class M> void post(Transport& t, int from, int to, M m) {
  t.post(from, to, std::make_unique<Posted<M>>(std::move(m)));
}

inline Type typeOf(const Envelope& e) { return e.letter ? Type(e.letter->type()) : typeOf(e.bytes); }

// The message in an envelope, whether it came as bytes or as a letter.
template <class M> M open(Envelope& e) {
  if (!e.letter) return decode<M>(e.bytes);
  auto* posted = dynamic_cast<Posted<M>*>(e.letter.get());
  if (!posted) throw std::runtime_error("malformed message");
  return posted->take();
}

}  // namespace vol2::msg
