#pragma once
// What a node has for each compositor's band, gathered and sent as one
// message per band: a caster gathers what its units give each band and sends
// it once it holds enough or the frame has no more work for it. Each message
// wakes a compositor, and a coarse frame's units are small (tens of
// microseconds of casting), so one message per unit and band cost more than
// the casting.
#include <cstddef>
#include <vector>

#include "pipeline/node_map.h"
#include "pipeline/messages.h"

namespace vol2 {

// M: a message with `rects`, the parts it carries (msg::Segments,
// msg::RefinedPart); `empty` is the message to start each band from.
template <class M>
class BandMail {
 public:
  BandMail(const NodeMap& map, const M& empty) : map_(map), empty_(empty), to_(std::size_t(map.compositors), empty) {}
  M& to(int band) { return to_.at(std::size_t(band)); }
  int bands() const { return map_.compositors; }
  // the sample positions its parts cover, over every band (what it would send)
  std::size_t positions() const {
    std::size_t n = 0;
    for (const M& m : to_)
      for (const auto& r : m.rects) n += std::size_t(r.count());
    return n;
  }
  // Every band's message that carries something, then empty again.
  void send(Transport& t, int from) {
    for (int band = 0; band < map_.compositors; ++band) {
      M& m = to_[std::size_t(band)];
      if (m.rects.empty()) continue;
      msg::post(t, from, map_.compositor(band), std::move(m));
      m = empty_;
    }
  }

 private:
  NodeMap map_;
  M empty_;
  std::vector<M> to_;
};

}  // namespace vol2
