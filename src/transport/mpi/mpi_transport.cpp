#include "transport/mpi/mpi_transport.h"

#include <cstdint>
#include <chrono>
#include <cstring>
#include <thread>

namespace vol2 {

namespace {
// A message to the receiving thread itself: the pipeline is over.
constexpr int kStopTag = 0x7fff;

// MPI's blocking calls spin while they wait; with more ranks than cores
// (and the casters beside them) that spinning takes the cores from the
// work. Waiting here polls, yielding at first and then sleeping briefly, so
// an idle rank costs next to nothing and a message waits at most ~0.2 ms.
void pause(int& idle) {
  if (++idle < 32) std::this_thread::yield();
  else std::this_thread::sleep_for(std::chrono::microseconds(200));
}

void wait(MPI_Request& request) {
  int done = 0, idle = 0;
  for (MPI_Test(&request, &done, MPI_STATUS_IGNORE); !done; MPI_Test(&request, &done, MPI_STATUS_IGNORE)) pause(idle);
}
}  // namespace

MpiTransport::MpiTransport(std::vector<int> rankOfNode)
    : rankOf_(std::move(rankOfNode)), local_(int(rankOf_.size())), sentBy_(rankOf_.size()) {
  MPI_Comm_dup(MPI_COMM_WORLD, &comm_);
  MPI_Comm_rank(comm_, &rank_);
  receiver_ = std::thread([this] { receiveLoop(); });
}

MpiTransport::~MpiTransport() {
  MPI_Request stop;
  MPI_Isend(nullptr, 0, MPI_BYTE, rank_, kStopTag, comm_, &stop);
  wait(stop);
  receiver_.join();
  // every rank's nodes have stopped sending before it frees the communicator
  MPI_Barrier(comm_);
  MPI_Comm_free(&comm_);
}

void MpiTransport::send(int from, int to, Bytes message) {
  const int rank = rankOf_.at(std::size_t(to));
  sent_ += message.size();
  sentBy_.at(std::size_t(from)) += message.size();
  if (rank == rank_) return local_.send(from, to, std::move(message));
  // the sending node travels in front of the message
  const auto sender = std::int32_t(from);
  Bytes framed(sizeof sender + message.size());
  std::memcpy(framed.data(), &sender, sizeof sender);
  if (!message.empty()) std::memcpy(framed.data() + sizeof sender, message.data(), message.size());
  MPI_Request request;
  MPI_Isend(framed.data(), int(framed.size()), MPI_BYTE, rank, to, comm_, &request);
  wait(request);
}

void MpiTransport::post(int from, int to, std::unique_ptr<Letter> letter) {
  if (rankOf_.at(std::size_t(to)) != rank_) return send(from, to, letter->encode());
  const std::size_t n = letter->size();
  sent_ += n;
  sentBy_.at(std::size_t(from)) += n;
  local_.post(from, to, std::move(letter));
}

void MpiTransport::receiveLoop() {
  for (int idle = 0;;) {
    MPI_Status status;
    int arrived = 0;
    MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, comm_, &arrived, &status);
    if (!arrived) {
      pause(idle);
      continue;
    }
    idle = 0;
    int n = 0;
    MPI_Get_count(&status, MPI_BYTE, &n);
    Bytes framed(static_cast<std::size_t>(n));
    MPI_Recv(framed.data(), n, MPI_BYTE, status.MPI_SOURCE, status.MPI_TAG, comm_, MPI_STATUS_IGNORE);
    if (status.MPI_TAG == kStopTag) return;
    std::int32_t from = -1;
    if (framed.size() < sizeof from || status.MPI_TAG < 0 || status.MPI_TAG >= nodeCount()) continue;
    std::memcpy(&from, framed.data(), sizeof from);
    local_.send(from, status.MPI_TAG, Bytes(framed.begin() + sizeof from, framed.end()));
  }
}

}  // namespace vol2
