// The front end of the pipeline in this process: starts every node on its
// own thread over the in-process transport, asks the master for frames and
// collects the finished image and the master's account of the work.
#include "vol2/pipeline.h"

#include <malloc.h>

#include <algorithm>
#include <mutex>
#include <chrono>
#include <thread>

#include <nlohmann/json.hpp>

#include "core/parallel_for.h"
#include "pipeline/messages.h"
#include "pipeline/nodes.h"
#include "pipeline/reconstruction.h"
#include "pipeline/node_host.h"
#include "pipeline/volume_part.h"
#include "transport/in_process_transport.h"
#include "transport/mpi/mpi_transport.h"
#include "transport/mpi/world.h"
#include "vol2/error.h"

namespace vol2 {

static NodeMap mapOf(const PipelineShape& s) { return {s.compositors, s.casters, s.slabs}; }

struct Pipeline::Impl {
  PipelineShape shape;
  NodeMap map;
  std::unique_ptr<Transport> transport;
  std::unique_ptr<NodeHost> nodes;
  std::uint64_t nextFrame = 1;
  std::vector<TriangleMesh> sentMeshes;  // of generation meshGeneration
  std::uint64_t meshGeneration = 0;

  // The meshes go out when they differ from those the casters have (a
  // large mesh costs the messages of every frame, and every node's decoding)
  void sendMeshesOnce(FrameSpec& spec) {
    std::vector<TriangleMesh>& meshes = spec.options.geometry.meshes;
    if (meshes.empty()) return;
    if (meshGeneration == 0 || meshes != sentMeshes) {
      sentMeshes = meshes;
      spec.meshGeneration = ++meshGeneration;
      return;
    }
    spec.meshGeneration = meshGeneration;
    meshes.clear();
  }

  Impl(const Volume& v, PipelineShape s) : shape(normalized(v, s)), map(mapOf(shape)) {
    keepLargeBuffersMapped();
    if (mpi::World::distributed()) {
      mpi::World& world = mpi::World::get();
      Bytes start = wire::encode(msg::StartPipeline::of(shape));
      for (int r = 1; r < world.size(); ++r) world.sendControl(r, start);
      const std::vector<int> ranks = map.ranks(world.size());
      transport = std::make_unique<MpiTransport>(ranks);
      nodes = std::make_unique<NodeHost>(v, shape, map, *transport, ranks, 0);
    } else {
      transport = std::make_unique<InProcessTransport>(map.count());
      nodes = std::make_unique<NodeHost>(v, shape, map, *transport, std::vector<int>(map.count(), 0), 0);
    }
  }

  ~Impl() {
    msg::post(*transport, NodeMap::kFrontEnd, NodeMap::kMaster, msg::Shutdown{});
    nodes.reset();  // the master passes Shutdown on to every node
    transport.reset();
  }

  static PipelineShape normalized(const Volume& v, PipelineShape s) {
    if (s.slabs < 1 || s.slabs > 64) throw InputError("--slabs", "must be 1 to 64");
    s.slabs = int(Slab::split(v.wholeDims(), s.slabs).size());  // a thin volume has fewer
    if (s.casters < 0 || s.casters > 256) throw InputError("--casters", "must be 1 to 256");
    if (s.compositors < 1 || s.compositors > 64) throw InputError("--compositors", "must be 1 to 64");
    if (mpi::World::distributed()) {
      const int workers = mpi::World::get().size() - 1;
      if (workers < s.slabs)
        throw InputError("--slabs", std::to_string(s.slabs) + " slabs need at least " + std::to_string(s.slabs + 1) +
                                        " MPI ranks (rank 0 and one per slab)");
      if (s.casters == 0) s.casters = workers;
    }
    if (s.casters == 0) s.casters = int(threadCount(0));
    s.casters = std::max(s.casters, s.slabs);  // every slab needs a caster
    return s;
  }

  // Frames move tens of megabytes of messages. By default glibc gives each
  // large buffer fresh pages from the kernel and returns them on free, so
  // every frame pays page faults for all of it; keeping freed memory for
  // reuse instead made the by-passed pipeline several times faster.
  static void keepLargeBuffersMapped() {
    static std::once_flag once;
    std::call_once(once, [] {
      mallopt(M_MMAP_THRESHOLD, 512 << 20);
      mallopt(M_TRIM_THRESHOLD, 1 << 30);
    });
  }
};

void runPipelineWorker(const Volume& volume) {
  mpi::World& world = mpi::World::get();
  for (;;) {
    Bytes control = world.receiveControl();
    if (msg::typeOf(control) != msg::Type::StartPipeline) return;  // rank 0 is done
    const PipelineShape shape = msg::decode<msg::StartPipeline>(control).shape();
    const NodeMap map = mapOf(shape);
    const std::vector<int> ranks = map.ranks(world.size());
    MpiTransport transport(ranks);
    NodeHost nodes(volume, shape, map, transport, ranks, world.rank());
  }  // the nodes end on the master's Shutdown, then the transport
}

Pipeline::Pipeline(const Volume& volume, const PipelineShape& shape)
    : impl_(std::make_unique<Impl>(volume, shape)) {}
Pipeline::~Pipeline() = default;
const PipelineShape& Pipeline::shape() const { return impl_->shape; }

std::vector<std::size_t> Pipeline::bytesByNode() const {
  std::vector<std::size_t> sent(std::size_t(impl_->map.count()));
  for (int n = 0; n < impl_->map.count(); ++n) sent[std::size_t(n)] = impl_->transport->bytesSentBy(n);
  return sent;
}

PipelineStats::StageBytes Pipeline::bytesByStage(const std::vector<std::size_t>& before) const {
  const NodeMap& m = impl_->map;
  auto since = [&](int node) { return impl_->transport->bytesSentBy(node) - before[std::size_t(node)]; };
  PipelineStats::StageBytes b;
  b.frontEnd = since(NodeMap::kFrontEnd), b.master = since(NodeMap::kMaster), b.resampler = since(NodeMap::kResampler);
  for (int c = 0; c < m.compositors; ++c) b.compositors += since(m.compositor(c));
  for (int c = 0; c < m.casters; ++c) b.casters += since(m.caster(c));
  return b;
}

void Pipeline::update(const Volume& volume) {
  const std::vector<Slab> slabs = Slab::split(volume.dims, impl_->shape.slabs);
  if (int(slabs.size()) != impl_->shape.slabs)
    throw InputError(volume.source, "too thin for the pipeline's " + std::to_string(impl_->shape.slabs) + " slabs");
  if (!volume.hasVoxels())
    throw InputError(volume.source, "an update needs the voxels");
  const NodeMap& map = impl_->map;
  std::vector<Bytes> perSlab;
  for (const Slab& slab : slabs) perSlab.push_back(wire::encode(updateFor(volume, slab)));
  for (int c = 0; c < map.casters; ++c)
    impl_->transport->send(NodeMap::kFrontEnd, map.caster(c), perSlab[std::size_t(map.slabOf(c))]);
  msg::post(*impl_->transport, NodeMap::kFrontEnd, NodeMap::kFrontEnd, msg::Preempt{});
}

FrameResult Pipeline::render(const Camera& camera, const RenderOptions& options, int spacing) {
  FrameRequest r;
  r.spacing = spacing;
  return render(camera, options, r);
}

static void validate(const FrameRequest& r) {
  auto powerOfTwo = [](int v) { return v > 0 && (v & (v - 1)) == 0; };
  if (!powerOfTwo(r.spacing) || r.spacing > 64)
    throw InputError("sample spacing", "must be a power of two from 1 to 64 pixels");
  if (r.reuseSpacing != 0 && (!powerOfTwo(r.reuseSpacing) || r.reuseSpacing <= r.spacing))
    throw InputError("reuse spacing", "must be a coarser power of two than the spacing");
  if (r.partialPhases != 1 && r.partialPhases != 2 && r.partialPhases != 4)
    throw InputError("--partial", "must be 100, 50 or 25 (percent of the samples per frame)");
  if (r.partialPhase < 0 || r.partialPhase >= r.partialPhases) throw InputError("partial phase", "out of range");
  parseFilter(r.filter);
  if (r.adaptive != "off" && r.adaptive != "full" && r.adaptive != "partial")
    throw InputError("--adaptive", "expected partial, full or off, got '" + r.adaptive + "'");
  if (r.adaptive != "off" && (!powerOfTwo(r.adaptiveFrom) || r.adaptiveFrom < r.spacing || r.adaptiveFrom > 64))
    throw InputError("--refine", "adaptive sampling starts at a power of two no finer than the spacing");
  if (!(r.threshold >= 0 && r.threshold <= 1)) throw InputError("--threshold", "must be between 0 and 1");
}

FrameResult Pipeline::render(const Camera& camera, const RenderOptions& options, const FrameRequest& request) {
  validate(options);  // refuse here what the casters would refuse later
  validate(request);
  const int spacing = request.spacing;
  auto t0 = std::chrono::steady_clock::now();
  std::size_t bytes0 = impl_->transport->bytesSent();
  std::vector<std::size_t> sentBefore = bytesByNode();
  FrameSpec spec;
  spec.frame = impl_->nextFrame++;
  spec.camera = camera;
  spec.options = options;
  spec.spacing = spacing;
  spec.reuseSpacing = request.reuseSpacing;
  spec.partialPhases = request.partialPhases;
  spec.partialPhase = request.partialPhase;
  spec.filter = request.filter;
  spec.adaptive = request.adaptive == "full" ? 1 : request.adaptive == "partial" ? 2 : 0;
  spec.threshold = request.threshold;
  spec.adaptiveFrom = request.adaptiveFrom;
  spec.surfaceCodes = request.surfaceCodes;
  spec.reuseCast = request.reuseAdaptive;
  if (spec.adaptive) spec.reuseSpacing = 0, spec.reuseCast = 0, spec.partialPhases = 1, spec.partialPhase = 0;
  // adaptive sampling needs squares, and so does reusing what it cast (its masks are the squares')
  spec.balance = spec.adaptive || spec.reuseCast ? Balance::Squares : impl_->shape.balance;
  spec.bypass = impl_->shape.bypass;
  impl_->sendMeshesOnce(spec);
  msg::post(*impl_->transport, NodeMap::kFrontEnd, NodeMap::kMaster, msg::RenderRequest{spec});

  FrameResult result;
  result.request = request;
  bool haveImage = false, haveStats = false;
  while (!haveImage || !haveStats) {
    Envelope e = impl_->transport->receive(NodeMap::kFrontEnd);
    if (msg::typeOf(e) == msg::Type::FrameDone) {
      auto d = msg::open<msg::FrameDone>(e);
      if (d.frame != spec.frame) continue;
      result.image.width = d.width, result.image.height = d.height;
      result.image.rgba = std::move(d.rgba);
      result.image.depth = std::move(d.depth);
      result.stats.compositeSeconds = d.compositeSeconds;
      result.stats.resampleSeconds = d.resampleSeconds;
      haveImage = true;
    } else if (msg::typeOf(e) == msg::Type::Preempt) {
      // new data is on its way to the casters, ahead of this request: start
      // the frame over with every sample cast anew
      spec.frame = impl_->nextFrame++;
      spec.reuseSpacing = 0, spec.reuseCast = 0, spec.partialPhases = 1, spec.partialPhase = 0;
      haveImage = haveStats = false;
      result = FrameResult{};
      result.request = request;
      msg::post(*impl_->transport, NodeMap::kFrontEnd, NodeMap::kMaster, msg::RenderRequest{spec});
    } else if (msg::typeOf(e) == msg::Type::Error) {
      auto err = msg::open<msg::Error>(e);
      throw std::runtime_error("pipeline node " + std::to_string(err.node) + " failed: " + err.what);
    } else if (msg::typeOf(e) == msg::Type::FrameStats) {
      auto s = msg::open<msg::FrameStats>(e);
      if (s.frame != spec.frame) continue;
      PipelineStats& p = result.stats;
      p.render.rays = s.rays, p.render.samples = s.samples;
      p.render.samplesSkipped = s.skipped, p.render.raysTerminatedEarly = s.early;
      for (auto& c : s.casters) p.casters.push_back({c.units, c.assignments, c.rays, c.samples, c.seconds});
      p.handedOut = std::move(s.handedOut);
      p.unitCost = std::move(s.unitCost);
      p.unitCaster = std::move(s.unitCaster);
      p.units = int(p.unitCost.size());
      haveStats = true;
    }
  }
  result.stats.frameSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  result.stats.render.seconds = result.stats.frameSeconds;
  result.stats.bytesSent = impl_->transport->bytesSent() - bytes0;
  result.stats.bytesByStage = bytesByStage(sentBefore);
  if (spec.adaptive) {
    SampleGrid g = SampleGrid::of(spec);
    const auto everySample = std::int64_t(g.columns()) * g.rows() * impl_->shape.slabs;
    result.stats.raysSaved = everySample - std::int64_t(result.stats.render.rays);
  }
  return result;
}

std::string PipelineStats::toJson() const {
  nlohmann::json casterLoads = nlohmann::json::array();
  for (const auto& c : casters)
    casterLoads.push_back({{"units", c.units}, {"assignments", c.assignments}, {"rays", c.rays},
                           {"samples", c.samples}, {"seconds", c.seconds}});
  nlohmann::json j = nlohmann::json::parse(render.toJson());
  j["casters"] = casterLoads;
  j["units"] = units;
  j["composite_seconds"] = compositeSeconds;
  j["resample_seconds"] = resampleSeconds;
  j["frame_seconds"] = frameSeconds;
  j["bytes_sent"] = bytesSent;
  j["rays_saved"] = raysSaved;
  j["bytes_by_stage"] = {{"front_end", bytesByStage.frontEnd}, {"master", bytesByStage.master},
                         {"casters", bytesByStage.casters}, {"compositors", bytesByStage.compositors},
                         {"resampler", bytesByStage.resampler}};
  return j.dump();
}

}  // namespace vol2
