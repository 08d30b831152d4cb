#pragma once
// The MPI session of this process, when it was started by an MPI launcher
// (`mpirun -np N vol2 ...`). Rank 0 runs the command, its front end, master
// and resampler; every other rank waits for the pipelines rank 0 starts and
// runs the compositors and casters it is given (runPipelineWorker). Without a
// launcher nothing here is used and MPI is never initialised.
#include <array>
#include <string>
#include <vector>

#include "transport/transport.h"

namespace vol2::mpi {

// Whether an MPI launcher started this process.
bool launched();

class World {
 public:
  // Initialises MPI (threads may call it concurrently) on first use.
  static World& get();
  // Initialised and more than one rank.
  static bool distributed();
  int rank() const { return rank_; }
  int size() const { return size_; }

  // Control messages between rank 0 and the other ranks: which pipeline to
  // start, and when to exit. They travel apart from the nodes' messages.
  void sendControl(int rank, const Bytes& message);
  Bytes receiveControl();  // on a rank other than 0, from rank 0
  // Rank 0 at exit: tells the other ranks to leave their loop.
  void releaseWorkers();
  // Every rank reports whether it is ready; rank 0 learns the first failure
  // (empty when all succeeded). Collective.
  std::string firstFailure(const std::string& mine);
  // The smallest low and largest high over all ranks. Collective.
  std::array<double, 2> reduceRange(std::array<double, 2> mine);
  // Every rank's value, on rank 0 (empty elsewhere). Collective.
  std::vector<double> gather(double mine);

  ~World();

 private:
  World();
  int rank_ = 0, size_ = 1;
  bool released_ = false;
};

}  // namespace vol2::mpi
