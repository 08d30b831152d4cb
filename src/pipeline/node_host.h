#pragma once
// The nodes of one pipeline that run in this process, each on a thread of
// its own: all of them in the embedded default, or those that the placement
// gives this MPI rank. The front end is the caller's thread, never started
// here. A node that fails tells the front end instead of taking the process
// down.
#include <memory>
#include <thread>
#include <vector>

#include "pipeline/node_map.h"
#include "transport/transport.h"
#include "vol2/renderer.h"

namespace vol2 {

class NodeHost {
 public:
  // rankOf: the rank of each node (map.ranks(...)); `rank`: this process's.
  // Builds a renderer for each slab that a caster here casts, shared by them.
  NodeHost(const Volume& volume, const PipelineShape& shape, const NodeMap& map, Transport& transport,
           const std::vector<int>& rankOf, int rank);
  ~NodeHost();  // waits for the nodes, which end on Shutdown
  NodeHost(const NodeHost&) = delete;
  NodeHost& operator=(const NodeHost&) = delete;

 private:
  template <class Body> void start(int node, Body body);

  Transport& transport_;
  NodeMap map_;
  std::vector<std::unique_ptr<Renderer>> slabRenderers_;  // null where no caster here casts the slab
  std::vector<std::thread> threads_;
};

}  // namespace vol2
