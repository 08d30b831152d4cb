#pragma once
// Messages that reach a node before the frame they belong to has begun
// there. The master starts a frame on the casters first, so that they cast
// at once, and on the compositors and the resampler after: a caster's first
// parts can then overtake a compositor's FrameBegin (they come from another
// sender), and a compositor's band the resampler's. Such a message is held
// and handed on once its frame begins; one of a frame already over is
// dropped as before. Frames are numbered upwards, so "not begun" is a
// number above the current one.
#include <cstdint>
#include <utility>
#include <variant>
#include <vector>

namespace vol2 {

template <class... M>
class EarlyMail {
 public:
  // Keeps `m` (from node `from`) if its frame comes after `begun`; false
  // when it is for now (or for the past) and the caller handles it.
  template <class T> bool hold(std::uint64_t begun, int from, T& m) {
    if (m.frame <= begun) return false;
    held_.push_back({from, std::move(m)});
    return true;
  }
  // Hands `m` to handle(from, m) now, or holds it for its frame.
  template <class T, class F> void deliver(std::uint64_t begun, int from, T m, F&& handle) {
    if (!hold(begun, from, m)) handle(from, m);
  }
  // Hands each held message of frame `begun` to handle(from, message), in
  // the order they came; drops those of earlier frames.
  template <class F> void release(std::uint64_t begun, F&& handle) {
    std::vector<Held> held = std::exchange(held_, {});
    for (Held& h : held) {
      const std::uint64_t frame = std::visit([](const auto& m) { return m.frame; }, h.message);
      if (frame > begun) held_.push_back(std::move(h));
      else if (frame == begun) std::visit([&](auto& m) { handle(h.from, m); }, h.message);
    }
  }

 private:
  struct Held {
    int from;
    std::variant<M...> message;
  };
  std::vector<Held> held_;
};

}  // namespace vol2
