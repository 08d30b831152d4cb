#pragma once
// A finished adaptive square (paper §6.2) goes to the compositors of the
// bands it covers, each getting its part's colours and depths row by row
// (msg::RefinedPart): sent by the compositor that refined it (several slabs)
// or by the caster that sampled it (one slab).
#include <cstdint>

#include "pipeline/node_map.h"
#include "pipeline/work_units.h"
#include "sampling/adaptive_square.h"
#include "transport/transport.h"

namespace vol2 {

// `rect`: the square's samples in the frame's grid (unit `unit`). `square`
// holds them and its far edge too (the next square's first samples), which
// is not sent.
void sendSquareParts(Transport& t, int from, const NodeMap& map, const SampleGrid& grid, std::uint64_t frame,
                     int unit, const SampleRect& rect, const AdaptiveSquare& square);

}  // namespace vol2
