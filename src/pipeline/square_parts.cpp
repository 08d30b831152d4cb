#include "pipeline/square_parts.h"

namespace vol2 {

void addSquareParts(BandMail<msg::RefinedPart>& mail, const SampleGrid& grid, const SampleRect& rect,
                    const AdaptiveSquare& square) {
  for (int band = 0; band < mail.bands(); ++band) {
    const SampleRect part = rect.intersect(bandRect(grid, band, mail.bands()));
    if (part.empty()) continue;
    msg::RefinedPart& out = mail.to(band);
    out.rects.push_back(part);
    std::size_t at = out.rgba.size();
    out.rgba.resize(at + std::size_t(part.count()));
    out.depth.resize(out.rgba.size());
    out.cast.resize(out.rgba.size());
    for (int y = part.y0; y < part.y1; ++y)
      for (int x = part.x0; x < part.x1; ++x, ++at) {
        const SquareSample& q = square.at(x - rect.x0, y - rect.y0);
        out.rgba[at] = q.rgba;
        out.depth[at] = q.depth;
        out.cast[at] = square.wasCast(x - rect.x0, y - rect.y0);
      }
  }
}

CastMask castOf(const SampleRect& rect, const AdaptiveSquare& square) {
  CastMask m = CastMask::over(rect);
  for (int y = rect.y0; y < rect.y1; ++y)
    for (int x = rect.x0; x < rect.x1; ++x)
      if (square.wasCast(x - rect.x0, y - rect.y0)) m.set(x, y);
  return m;
}

}  // namespace vol2
