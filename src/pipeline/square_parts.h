#pragma once
// A finished adaptive square (paper §6.2) goes to the compositors of the
// bands it covers, each getting its part's colours and depths row by row and
// which of them were cast (msg::RefinedPart): sent by the compositor that
// refined it (several slabs) or by the caster that sampled it (one slab).
#include "pipeline/band_mail.h"
#include "pipeline/messages.h"
#include "sampling/adaptive_square.h"

namespace vol2 {

// Adds the square's part in each band to that band's message. `rect`: the
// square's samples in the frame's grid. `square` holds them and its far edge
// too (the next square's first samples), which is not sent.
void addSquareParts(BandMail<msg::RefinedPart>& mail, const SampleGrid& grid, const SampleRect& rect,
                    const AdaptiveSquare& square);
// The samples of `rect` the square cast (for the master, which hands it out
// with the unit when the next frame casts the rest).
CastMask castOf(const SampleRect& rect, const AdaptiveSquare& square);

}  // namespace vol2
