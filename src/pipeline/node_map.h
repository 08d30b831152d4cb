#pragma once
// Which node number plays which part. Node 0 is the front end (the caller),
// 1 the master, 2 the resampler, then the compositors, then the casters;
// caster i belongs to the group of slab i mod slabs.
#include <string>
#include <vector>

#include "vol2/pipeline.h"

namespace vol2 {

struct NodeMap {
  int compositors = 1, casters = 1, slabs = 1;

  static constexpr int kFrontEnd = 0, kMaster = 1, kResampler = 2;
  int compositor(int band) const { return 3 + band; }
  int caster(int i) const { return 3 + compositors + i; }
  int casterIndex(int node) const { return node - caster(0); }
  int slabOf(int casterIndex) const { return casterIndex % slabs; }
  int count() const { return 3 + compositors + casters; }
  // What the node does, as its thread is named (at most 15 characters).
  std::string role(int node) const {
    if (node == kFrontEnd) return "front end";
    if (node == kMaster) return "master";
    if (node == kResampler) return "resampler";
    if (node < caster(0)) return "compositor " + std::to_string(node - compositor(0));
    return "caster " + std::to_string(casterIndex(node));
  }

  // Which rank runs each node across `ranks` MPI ranks: the front end,
  // master and resampler on rank 0; rank r > 0 holds casters of slab
  // (r - 1) mod slabs only (so it needs only that slab's data) and takes
  // compositors in turn. One rank runs everything. Needs ranks > slabs
  // when ranks > 1.
  std::vector<int> ranks(int ranks) const {
    std::vector<int> at(std::size_t(count()), 0);
    if (ranks <= 1) return at;
    const int workers = ranks - 1;
    for (int b = 0; b < compositors; ++b) at[std::size_t(compositor(b))] = 1 + b % workers;
    for (int i = 0; i < casters; ++i) {
      const int slab = slabOf(i), ranksOfSlab = (workers - 1 - slab) / slabs + 1;
      at[std::size_t(caster(i))] = 1 + slab + slabs * ((i / slabs) % ranksOfSlab);
    }
    return at;
  }
  // The slab whose data rank r > 0 holds.
  int slabOfRank(int rank) const { return (rank - 1) % slabs; }
};

}  // namespace vol2
