#pragma once
// The embedded default: one mailbox per node, each a queue guarded by a
// mutex, between threads of this process. No launcher needed.
#include <atomic>
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>

#include "transport/transport.h"

namespace vol2 {

class InProcessTransport : public Transport {
 public:
  explicit InProcessTransport(int nodes);
  int nodeCount() const override { return int(boxes_.size()); }
  void send(int from, int to, Bytes message) override;
  void post(int from, int to, std::unique_ptr<Letter> letter) override;
  Envelope receive(int node) override;
  std::size_t bytesSent() const override { return bytes_.load(); }
  std::size_t bytesSentBy(int node) const override { return boxes_.at(std::size_t(node))->sentBy.load(); }

 private:
  void deliver(int to, Envelope e, std::size_t bytes);
  struct Mailbox {
    std::mutex mutex;
    std::condition_variable ready;
    std::deque<Envelope> queue;
    std::atomic<std::size_t> sentBy{0};  // by this box's node
  };
  std::vector<std::unique_ptr<Mailbox>> boxes_;
  std::atomic<std::size_t> bytes_{0};
};

}  // namespace vol2
