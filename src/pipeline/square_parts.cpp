#include "pipeline/square_parts.h"

#include "pipeline/messages.h"

namespace vol2 {

void sendSquareParts(Transport& t, int from, const NodeMap& map, const SampleGrid& grid, std::uint64_t frame,
                     int unit, const SampleRect& rect, const AdaptiveSquare& square) {
  for (int band = 0; band < map.compositors; ++band) {
    const SampleRect part = rect.intersect(bandRect(grid, band, map.compositors));
    if (part.empty()) continue;
    msg::RefinedPart out{frame, unit, part, {}, {}};
    out.rgba.reserve(std::size_t(part.count()));
    out.depth.reserve(std::size_t(part.count()));
    for (int y = part.y0; y < part.y1; ++y)
      for (int x = part.x0; x < part.x1; ++x) {
        const SquareSample& q = square.at(x - rect.x0, y - rect.y0);
        out.rgba.push_back(q.rgba);
        out.depth.push_back(q.depth);
      }
    t.send(from, map.compositor(band), wire::encode(out));
  }
}

}  // namespace vol2
