#pragma once
// A transport delivers messages (bytes) between the nodes of the pipeline.
// Nodes never share memory: whatever one node tells another goes through
// here, so the same node code runs on threads of one process or on MPI ranks.
#include <cstddef>
#include <vector>

namespace vol2 {

using Bytes = std::vector<std::byte>;

struct Envelope {
  int from = -1;
  Bytes bytes;
};

class Transport {
 public:
  virtual ~Transport() = default;
  virtual int nodeCount() const = 0;
  // Never blocks for long: messages queue at the receiver.
  virtual void send(int from, int to, Bytes message) = 0;
  // Blocks until a message for `node` arrives.
  virtual Envelope receive(int node) = 0;
  // Bytes sent so far, all nodes together, and by one node (for the
  // benchmarks; over MPI, by the nodes of this rank only).
  virtual std::size_t bytesSent() const = 0;
  virtual std::size_t bytesSentBy(int node) const = 0;
};

}  // namespace vol2
