#pragma once
// Volumes the project makes itself: the default volume and analytic test data.
#include "vol2/volume.h"

namespace vol2 {

// The 3-D Shepp-Logan head phantom (Kak & Slaney's ten ellipsoids, with the
// contrast-enhanced densities so that soft tissue is visible), n^3 voxels on
// [-1,1]^3, uint8, 1 mm voxels.
Volume sheppLoganPhantom(int n = 256);
// Only its z-slices [zFirst, zLast], placed where they are in the whole (for
// an MPI rank that renders one slab); `whole` says what they are part of.
Volume sheppLoganPhantomSlices(int n, int zFirst, int zLast);
// Its dims and placement without voxels.
Volume sheppLoganPhantomHeader(int n);

}  // namespace vol2
