// `mpirun -np N vol2 render|bench ...`: the same command across MPI ranks.
// Every rank parses the same command line and reads the input; if any rank
// cannot, rank 0 says why and all exit with status 2 (none waits for another).
// Rank 0 then runs the command as in one process: its pipelines span the
// ranks, whose nodes run in runPipelineWorker until rank 0 is done.
#include <iostream>
#include <new>

#include "app/commands.h"
#include "transport/mpi/world.h"
#include "vol2/error.h"
#include "vol2/pipeline.h"

namespace vol2::app {

int runCommand(const CommandLine& cl) {
  if (cl.command == "info") return runInfo(cl);
  if (cl.command == "render") return runRender(cl);
  return runBench(cl);
}

int runDistributed(const CommandLine& cl) {
  mpi::World& world = mpi::World::get();
  if (world.rank() == 0) {
    const std::string failure = world.firstFailure("");
    if (!failure.empty()) {
      std::cerr << "vol2: " << failure << "\n";  // "rank R: FILE: reason"
      return 2;
    }
    return runCommand(cl);
  }
  Volume volume;
  std::string problem;
  try {
    if (cl.command != "info") volume = loadInput(cl);
  } catch (const InputError& e) {
    problem = e.what();
  } catch (const std::bad_alloc&) {
    problem = "not enough memory on this rank";
  }
  if (!world.firstFailure(problem).empty()) return 2;
  runPipelineWorker(volume);
  return 0;
}

}  // namespace vol2::app
