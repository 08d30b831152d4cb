#include "transport/mpi/world.h"

#include <mpi.h>

#include <chrono>
#include <cstdlib>
#include <thread>
#include <stdexcept>
#include <vector>

#include "pipeline/messages.h"

namespace vol2::mpi {

namespace {
constexpr int kControlTag = 1;
World* instance = nullptr;
}  // namespace

bool launched() {
  // OpenMPI's launcher and the PMI-based ones (a singleton run has neither)
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
    if (std::getenv(v)) return true;
  return false;
}

World& World::get() {
  static World world;
  return world;
}

bool World::distributed() { return instance && instance->size_ > 1; }

World::World() {
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_MULTIPLE, &provided);
  if (provided < MPI_THREAD_MULTIPLE) {
    MPI_Finalize();
    throw std::runtime_error("this MPI library cannot be called from several threads (MPI_THREAD_MULTIPLE)");
  }
  // a failing rank ends the whole run (rather than leaving the others waiting)
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_ARE_FATAL);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  instance = this;
}

World::~World() {
  releaseWorkers();
  instance = nullptr;
  MPI_Finalize();
}

void World::sendControl(int rank, const Bytes& message) {
  MPI_Send(message.data(), int(message.size()), MPI_BYTE, rank, kControlTag, MPI_COMM_WORLD);
}

Bytes World::receiveControl() {
  // polled, not MPI_Probe: a blocking probe spins, and an idle rank would
  // take a core from the ranks that work (see mpi_transport.cpp)
  MPI_Status status;
  int arrived = 0;
  for (MPI_Iprobe(0, kControlTag, MPI_COMM_WORLD, &arrived, &status); !arrived;
       MPI_Iprobe(0, kControlTag, MPI_COMM_WORLD, &arrived, &status))
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  int n = 0;
  MPI_Get_count(&status, MPI_BYTE, &n);
  Bytes message(static_cast<std::size_t>(n));
  MPI_Recv(message.data(), n, MPI_BYTE, 0, kControlTag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return message;
}

void World::releaseWorkers() {
  if (rank_ != 0 || released_) return;
  released_ = true;
  Bytes exit = wire::encode(msg::Shutdown{});
  for (int r = 1; r < size_; ++r) sendControl(r, exit);
}

std::string World::firstFailure(const std::string& mine) {
  // lengths first, then the texts, gathered on rank 0
  int length = int(mine.size());
  std::vector<int> lengths(static_cast<std::size_t>(size_));
  MPI_Gather(&length, 1, MPI_INT, lengths.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  std::vector<int> offsets(static_cast<std::size_t>(size_), 0);
  int total = 0;
  for (int r = 0; r < size_; ++r) offsets[std::size_t(r)] = total, total += lengths[std::size_t(r)];
  std::string all(std::size_t(total), '\0');
  MPI_Gatherv(mine.data(), length, MPI_CHAR, all.data(), lengths.data(), offsets.data(), MPI_CHAR, 0,
              MPI_COMM_WORLD);
  int failed = 0;
  if (rank_ == 0) {
    for (int r = 0; r < size_; ++r)
      if (lengths[std::size_t(r)] > 0) {
        all = "rank " + std::to_string(r) + ": " + all.substr(std::size_t(offsets[std::size_t(r)]),
                                                              std::size_t(lengths[std::size_t(r)]));
        failed = 1;
        break;
      }
  }
  MPI_Bcast(&failed, 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (!failed) return {};
  return rank_ == 0 ? all : std::string("failed elsewhere");
}

std::vector<double> World::gather(double mine) {
  std::vector<double> all(rank_ == 0 ? static_cast<std::size_t>(size_) : 0);
  MPI_Gather(&mine, 1, MPI_DOUBLE, all.data(), 1, MPI_DOUBLE, 0, MPI_COMM_WORLD);
  return all;
}

std::array<double, 2> World::reduceRange(std::array<double, 2> mine) {
  std::array<double, 2> out{};
  MPI_Allreduce(&mine[0], &out[0], 1, MPI_DOUBLE, MPI_MIN, MPI_COMM_WORLD);
  MPI_Allreduce(&mine[1], &out[1], 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  return out;
}

}  // namespace vol2::mpi
