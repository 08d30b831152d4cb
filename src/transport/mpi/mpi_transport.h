#pragma once
// The distributed transport: the same interface as the in-process one, over
// MPI. Nodes on this rank exchange messages through local mailboxes; a
// message for a node on another rank is sent there (tag: the node) and a
// receiving thread puts what arrives into the local node's mailbox, so the
// node code cannot tell the difference. Each pipeline gets a communicator of
// its own, so its messages never mix with another's or with control traffic.
#include <mpi.h>

#include <atomic>
#include <thread>
#include <vector>

#include "transport/in_process_transport.h"

namespace vol2 {

class MpiTransport : public Transport {
 public:
  // rankOfNode: where each node of the pipeline runs. Collective: every rank
  // builds it for the same pipeline, and destroys it once its nodes ended.
  explicit MpiTransport(std::vector<int> rankOfNode);
  ~MpiTransport() override;
  int nodeCount() const override { return int(rankOf_.size()); }
  void send(int from, int to, Bytes message) override;
  // a letter for a node of this rank is handed over as it is; for another rank, encoded
  void post(int from, int to, std::unique_ptr<Letter> letter) override;
  Envelope receive(int node) override { return local_.receive(node); }  // nodes of this rank only
  std::size_t bytesSent() const override { return sent_.load(); }  // by this rank's nodes
  std::size_t bytesSentBy(int node) const override { return sentBy_.at(std::size_t(node)).load(); }

 private:
  void receiveLoop();

  std::vector<int> rankOf_;
  int rank_ = 0;
  MPI_Comm comm_ = MPI_COMM_NULL;
  InProcessTransport local_;
  std::atomic<std::size_t> sent_{0};
  std::vector<std::atomic<std::size_t>> sentBy_;  // by each node of this rank
  std::thread receiver_;
};

}  // namespace vol2
