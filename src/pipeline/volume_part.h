#pragma once
// The part of a volume that a caster's renderer holds: a slab of the whole
// volume and its ghost layer, as the caster read it (MPI ranks) or received
// it (a dynamic data update, paper §7.1).
#include "pipeline/messages.h"
#include "vol2/renderer.h"
#include "vol2/volume.h"

namespace vol2 {

// `slab` (of the whole volume) in the index space of `part`, which must hold
// the slab and its ghost layer; a whole volume is its own part. Throws
// InputError otherwise.
Slab slabInPart(const Volume& part, const Slab& slab);

// The update that carries `slab`'s planes of the new volume `whole`, and the
// part it gives back.
msg::VolumeUpdate updateFor(const Volume& whole, const Slab& slab);
Volume partOf(const msg::VolumeUpdate& update);

}  // namespace vol2
