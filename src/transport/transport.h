#pragma once
// A transport delivers messages between the nodes of the pipeline. Nodes
// never share memory: whatever one node tells another goes through here, so
// the same node code runs on threads of one process or on MPI ranks.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace vol2 {

using Bytes = std::vector<std::byte>;

// A message still in its typed form, handed over whole: the sender gives it
// up, so between threads of one process it needs no encoding and none of its
// arrays is copied (a full-resolution frame's segments, bands and image are
// 5 MB each). A transport that crosses processes encodes it.
class Letter {
 public:
  virtual ~Letter() = default;
  virtual std::uint8_t type() const = 0;  // the first byte of its encoding
  virtual std::size_t size() const = 0;   // bytes of its encoding
  virtual Bytes encode() const = 0;
};

// What a node receives: encoded bytes, or a letter (never both).
struct Envelope {
  int from = -1;
  Bytes bytes;
  std::unique_ptr<Letter> letter;
};

class Transport {
 public:
  virtual ~Transport() = default;
  virtual int nodeCount() const = 0;
  // Never blocks for long: messages queue at the receiver.
  virtual void send(int from, int to, Bytes message) = 0;
  virtual void post(int from, int to, std::unique_ptr<Letter> letter) = 0;
  // Blocks until a message for `node` arrives.
  virtual Envelope receive(int node) = 0;
  // Bytes sent so far (a letter counts as its encoding), all nodes together,
  // and by one node (for the benchmarks; over MPI, by the nodes of this rank
  // only).
  virtual std::size_t bytesSent() const = 0;
  virtual std::size_t bytesSentBy(int node) const = 0;
};

}  // namespace vol2
