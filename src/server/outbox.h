#pragma once
// What waits to be sent to one client. Text messages (state, errors, replies)
// wait in a short queue; frames in a one-slot mailbox that keeps only the
// newest: a client that reads slowly gets fewer frames, never older ones,
// and nothing piles up for it. This is the viewer's backpressure.
#include <cstddef>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

namespace vol2::server {

// A frame as it goes on the wire: its "frame" JSON message, then the image.
struct EncodedFrame {
  std::string header;  // JSON text
  std::string image;   // JPEG bytes
};

class Outbox {
 public:
  struct Item {
    std::string text;                           // a text message, or
    std::shared_ptr<const EncodedFrame> frame;  // a frame (header and image)
  };

  // Returns true when the outbox was empty (the writer may be idle).
  bool offerFrame(std::shared_ptr<const EncodedFrame> frame) {
    std::lock_guard lock(mutex_);
    bool wasEmpty = empty();
    if (latest_) ++framesDropped_;
    latest_ = std::move(frame);
    return wasEmpty;
  }
  bool pushText(std::string text) {
    std::lock_guard lock(mutex_);
    bool wasEmpty = empty();
    // a client that never reads would otherwise grow this without bound
    if (texts_.size() >= kMaxTexts) texts_.pop_front(), ++textsDropped_;
    texts_.push_back(std::move(text));
    return wasEmpty;
  }
  // Texts first (they are small and say what the frames mean), then the frame.
  std::optional<Item> take() {
    std::lock_guard lock(mutex_);
    if (!texts_.empty()) {
      Item item{std::move(texts_.front()), nullptr};
      texts_.pop_front();
      return item;
    }
    if (latest_) return Item{{}, std::exchange(latest_, nullptr)};
    return std::nullopt;
  }
  std::size_t framesDropped() const {
    std::lock_guard lock(mutex_);
    return framesDropped_;
  }

  static constexpr std::size_t kMaxTexts = 64;

 private:
  bool empty() const { return texts_.empty() && !latest_; }
  mutable std::mutex mutex_;
  std::deque<std::string> texts_;
  std::shared_ptr<const EncodedFrame> latest_;
  std::size_t framesDropped_ = 0, textsDropped_ = 0;
};

}  // namespace vol2::server
