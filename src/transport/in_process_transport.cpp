#include "transport/in_process_transport.h"

namespace vol2 {

InProcessTransport::InProcessTransport(int nodes) {
  for (int i = 0; i < nodes; ++i) boxes_.push_back(std::make_unique<Mailbox>());
}

void InProcessTransport::send(int from, int to, Bytes message) {
  bytes_ += message.size();
  boxes_.at(std::size_t(from))->sentBy += message.size();
  Mailbox& box = *boxes_.at(std::size_t(to));
  {
    std::lock_guard<std::mutex> lock(box.mutex);
    box.queue.push_back({from, std::move(message)});
  }
  box.ready.notify_one();
}

Envelope InProcessTransport::receive(int node) {
  Mailbox& box = *boxes_.at(std::size_t(node));
  std::unique_lock<std::mutex> lock(box.mutex);
  box.ready.wait(lock, [&] { return !box.queue.empty(); });
  Envelope e = std::move(box.queue.front());
  box.queue.pop_front();
  return e;
}

}  // namespace vol2
