#include "pipeline/node_host.h"

#include <pthread.h>

#include "pipeline/messages.h"
#include "pipeline/nodes.h"
#include "pipeline/volume_part.h"

namespace vol2 {

NodeHost::NodeHost(const Volume& v, const PipelineShape& shape, const NodeMap& map, Transport& t,
                   const std::vector<int>& rankOf, int rank)
    : transport_(t), map_(map) {
  auto here = [&](int node) { return rankOf.at(std::size_t(node)) == rank; };
  const std::vector<Slab> slabs = Slab::split(v.wholeDims(), shape.slabs);
  slabRenderers_.resize(slabs.size());
  for (int c = 0; c < map.casters; ++c) {
    auto& r = slabRenderers_.at(std::size_t(map.slabOf(c)));
    if (here(map.caster(c)) && !r) r = std::make_unique<Renderer>(v, slabInPart(v, slabs[std::size_t(map.slabOf(c))]));
  }
  if (here(NodeMap::kMaster)) start(NodeMap::kMaster, [&t, map] { runMaster(t, map); });
  if (here(NodeMap::kResampler)) start(NodeMap::kResampler, [&t, map] { runResampler(t, map); });
  for (int b = 0; b < map.compositors; ++b)
    if (here(map.compositor(b))) start(map.compositor(b), [&t, map, b] { runCompositor(t, map, b); });
  for (int c = 0; c < map.casters; ++c) {
    if (!here(map.caster(c))) continue;
    const double delay = c == shape.slowCaster ? shape.slowCasterSeconds : 0.0;
    const Renderer& r = *slabRenderers_[std::size_t(map.slabOf(c))];
    start(map.caster(c), [&t, map, c, &r, delay] { runCaster(t, map, c, r, delay); });
  }
}

template <class Body> void NodeHost::start(int node, Body body) {
  threads_.emplace_back([this, node, body, role = map_.role(node)] {
    pthread_setname_np(pthread_self(), role.substr(0, 15).c_str());  // what perf and top -H show
    try {
      body();
    } catch (const std::exception& e) {
      msg::post(transport_, node, NodeMap::kFrontEnd, msg::Error{node, e.what()});
    }
  });
}

NodeHost::~NodeHost() {
  for (auto& t : threads_) t.join();
}

}  // namespace vol2
