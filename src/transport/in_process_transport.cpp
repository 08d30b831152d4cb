#include "transport/in_process_transport.h"

namespace vol2 {

InProcessTransport::InProcessTransport(int nodes) {
  for (int i = 0; i < nodes; ++i) boxes_.push_back(std::make_unique<Mailbox>());
}

void InProcessTransport::send(int from, int to, Bytes message) {
  const std::size_t n = message.size();
  deliver(to, {from, std::move(message), nullptr}, n);
}

void InProcessTransport::post(int from, int to, std::unique_ptr<Letter> letter) {
  const std::size_t n = letter->size();
  deliver(to, {from, {}, std::move(letter)}, n);
}

void InProcessTransport::deliver(int to, Envelope e, std::size_t bytes) {
  bytes_ += bytes;
  boxes_.at(std::size_t(e.from))->sentBy += bytes;
  Mailbox& box = *boxes_.at(std::size_t(to));
  {
    std::lock_guard<std::mutex> lock(box.mutex);
    box.queue.push_back(std::move(e));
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
