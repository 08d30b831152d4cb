// `mpirun -np N vol2 render|bench ...`: the same command across MPI ranks.
// Every rank parses the same command line and reads the input; if any rank
// cannot, rank 0 says why and all exit with status 2 (none waits for another).
// Rank 0 then runs the command as in one process: its pipelines span the
// ranks, whose nodes run in runPipelineWorker until rank 0 is done.
//
// With slabs (--slabs S > 1, or chosen by --memory-per-rank) each rank reads
// only what it renders: rank 0 the header, rank r the z-slices of slab
// (r - 1) mod S and its ghost layer; the ranks agree on the whole's value
// range. Otherwise every rank reads the whole volume.
#include <cmath>
#include <iostream>
#include <limits>
#include <new>

#include "app/commands.h"
#include "transport/mpi/world.h"
#include "vol2/error.h"
#include "vol2/pipeline.h"

namespace vol2::app {

namespace {

// What a rank holds per voxel of its part: the voxels as read, and the
// renderer's codes, normals and bricking (about 3 bytes for 8-bit data,
// 4.5 for wider types; see `vol2 bench`'s render_bytes_per_voxel).
double bytesPerVoxel(VoxelType t) { return double(voxelTypeSize(t)) + (t == VoxelType::UInt8 ? 3.0 : 4.5); }

// The fewest slabs whose largest part fits `mib`, at most one per worker rank.
int slabsFor(const Volume& header, double mib, int workers) {
  const glm::ivec3 d = header.dims;
  const double slice = double(d.x) * d.y * bytesPerVoxel(header.type) / (1 << 20);
  for (int s = 1; s <= workers; ++s) {
    int thickest = 0;
    for (const Slab& slab : Slab::split(d, s)) {
      auto [first, last] = slab.storedPlanes(d);
      thickest = std::max(thickest, last - first + 1);
    }
    if (thickest * slice <= mib) return s;
  }
  throw InputError("--memory-per-rank", "the volume does not fit " + std::to_string(int(mib)) + " MiB per rank on " +
                                            std::to_string(workers) + " worker ranks");
}

// The z-slices that rank `rank` renders: its slab and the ghost layer.
InputPart slicesOf(const Volume& header, int slabs, int rank) {
  const std::vector<Slab> all = Slab::split(header.dims, slabs);
  auto [first, last] = all[std::size_t((rank - 1) % int(all.size()))].storedPlanes(header.dims);
  return {InputPart::Kind::Slices, first, last};
}

}  // namespace

// With --memory-per-rank: what each rank's memory grew by while it ran (its
// peak resident size above what it had before reading the input).
void reportMemory(mpi::World& world, double atStart) {
  std::vector<double> growth = world.gather(peakMemoryMiB() - atStart);
  if (world.rank() != 0) return;
  std::cerr << "vol2: memory per rank, MiB above its start:";
  for (double g : growth) std::cerr << " " << std::lround(g * 10) / 10.0;
  std::cerr << "\n";
}

int runDistributed(const CommandLine& given) {
  mpi::World& world = mpi::World::get();
  const double atStart = peakMemoryMiB();
  CommandLine cl = given;
  // --threads N: N casters on each worker rank (one each by default)
  if (cl.shape.casters == 0 && cl.render.threads > 0) cl.shape.casters = (world.size() - 1) * cl.render.threads;
  const bool byParts = cl.command != "info" && (cl.shape.slabs > 1 || cl.memoryPerRankMiB > 0);
  Volume part;
  std::string problem;
  try {
    if (byParts) {
      Volume header = loadInput(cl, {InputPart::Kind::Header});
      if (cl.memoryPerRankMiB > 0) {
        cl.shape.slabs = slabsFor(header, cl.memoryPerRankMiB, world.size() - 1);
        if (world.rank() == 0)
          std::cerr << "vol2: --memory-per-rank " << cl.memoryPerRankMiB << " MiB: " << cl.shape.slabs
                    << " slab" << (cl.shape.slabs > 1 ? "s" : "") << " over " << world.size() - 1
                    << " worker ranks\n";
      }
      part = world.rank() == 0 ? std::move(header) : loadInput(cl, slicesOf(header, cl.shape.slabs, world.rank()));
    } else if (world.rank() != 0 && cl.command != "info") {
      part = loadInput(cl);
    }
    if (world.rank() == 0) readGeometryFiles(cl);  // --lines: rank 0 owns the resampler
  } catch (const InputError& e) {
    problem = e.what();
  } catch (const std::bad_alloc&) {
    problem = "not enough memory on this rank";
  }
  const std::string failure = world.firstFailure(problem);
  if (!failure.empty()) {
    if (world.rank() == 0) std::cerr << "vol2: " << failure << "\n";  // "rank R: FILE: reason"
    return 2;
  }
  if (byParts) {
    constexpr double inf = std::numeric_limits<double>::infinity();
    part.whole->storedRange = world.reduceRange(world.rank() == 0 ? std::array<double, 2>{inf, -inf}
                                                                  : part.whole->storedRange);
  }
  int status = 0;
  if (world.rank() == 0) {
    if (byParts) cl.preloaded = std::make_shared<const Volume>(std::move(part));
    status = runCommand(cl);
    world.releaseWorkers();
  } else {
    runPipelineWorker(part);
  }
  if (cl.memoryPerRankMiB > 0) reportMemory(world, atStart);
  return status;
}

}  // namespace vol2::app
