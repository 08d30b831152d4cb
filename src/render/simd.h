#pragma once
// Runs of samples along one ray taken eight (AVX2) or sixteen (AVX-512) at a
// time (four gathers of two-voxel pairs for the eight corner reads, the
// trilinear blend in lanes), with the same float operations in the same
// order as the scalar code, so the image is the same bit for bit. Plain data
// only: the vector code lives in files of its own, each compiled for its
// instruction set, and is called only where the CPU has it.
#include <cstdint>

namespace vol2::simd {

// What a run reads, gathered once per frame.
struct FrameData {
  const void* codes;  // 8- or 16-bit codes, padded so that a 4-byte read at any address stays inside
  // BrickLayout's tables as arithmetic, per axis: the address part of index i is
  // (l / 8) * brickStride + (l % 8) * voxelStride with l = clamp(i, first, last) - first;
  // a voxel's +x neighbour is the next address (the layout's aprons)
  int first[3], last[3];
  int brickStride[3], voxelStride[3];
  const float* lut;                         // premultiplied rgba per bin, 4 floats
  float lutScale;
  int opaqueFirst, opaqueLast;  // the first and last bins with an opacity above zero (first > last: none)
  const std::uint16_t* normals;  // padded like codes
  const std::uint32_t* shading;  // diffuse, specular per normal code (PreparedFrame::shadingTable)
  float shadingScale;
  float ambient, diffuse, specular;
  float transmittanceFloor;  // a ray stops when its transmittance falls to this
  float maxCode;
  // The frame's active macrocells (one byte each), or null: the kernels
  // then judge no cells. A sample lies in cell
  // min(floor(p) / 8, cellLast) per axis, at index sum of cell * cellStride.
  const std::uint8_t* cellActive;
  const std::uint8_t* cellEmpty;  // the cells' emptyDistance (empty_distance.h), padded like codes
  const std::uint16_t* cellHi;  // the cells' highest codes (mip: a cell below the maximum cannot raise it)
  int cellLast[3], cellStride[3];
};

// One ray: p_k = origin + (t0 + k * step) * direction (RayWalk::at).
struct RayData {
  float ox, oy, oz, dx, dy, dz, step, t0;
};

// The state a run continues: front-to-back colour and depth, or the maximum.
struct Accum {
  float rgba[4];
  float depth;
  float max;
  float transmittance;  // 1 - rgba[3] as FrontToBack keeps it
};

// The lanes of the widest kernels (AVX-512): a packet holds at most this
// many rays, and LightFn and NormalFn take counts in whole groups of it.
constexpr int kMaxLanes = 16;
constexpr int wholeGroups(int n) { return (n + kMaxLanes - 1) / kMaxLanes * kMaxLanes; }

// Takes samples k in [k, end) (all inside the volume); returns how many were
// taken, and sets `done` when the ray needs no more (opaque, or the maximum
// reached the top of the range). With FrameData::cellActive, they may also
// stop (done unset) before a group of samples (one per lane) that begins and
// ends in cells that cannot contribute (inactive; mip: none above the
// maximum), never before the first group: the caller passes over the cells
// that follow and calls again.
using RunFn = int (*)(const FrameData&, const RayData&, int k, int end, Accum&, bool& done);

// A packet of rays for a packet kernel, at most one per lane: the lanes
// sampled in lockstep, ray i taking its samples first[i]..last[i] one step at
// a time with the same float operations as its own run would (first > last:
// none). Neighbouring pixels' rays read neighbouring voxels, and each lane
// composites its own ray, so no lane waits on another's blend. Every array
// holds kPacketLanes entries (past count: rays with no samples), and the
// accumulators as many. (A lane that takes the next ray of a longer batch
// once its own is done keeps the lanes busier, but the hand-over costs more
// than the idle lanes: measured, such batches were 20% slower per sample on
// a whole frame's rays and 5-10% on an adaptive frame's.)
constexpr int kPacketLanes = kMaxLanes;
struct PacketRays {
  int count;
  const float *ox, *oy, *oz, *dx, *dy, *dz, *t0;
  const int *first, *last;
  float step;
};
// Each ray's Accum, as arrays of PacketRays::count: the kernel goes on from
// the fields its mode keeps (dvr: colour, transmittance and depth; mip:
// maximum and depth; a ray with no samples yet: its core's toAccum of an
// empty state),
// writes them back and leaves the others as they are. A ray continued past
// geometry so takes the float operations of its own run through the hit.
struct PacketAccum {
  float *r, *g, *b, *a, *transmittance, *depth, *max;
  std::uint64_t samples, skipped;  // taken and passed over, all rays together
  std::uint64_t done;              // rays that need no more (see RunFn)
  // mip: in, a value the rays' maxima are likely to reach (below 0: none),
  // which changes only how much is read, never the result; out, the same
  // for a packet of rays beside these
  float maximumGuess = -1;
};
// Samples the batch's rays from the state the accumulators hold.
using PacketFn = void (*)(const FrameData&, const PacketRays&, PacketAccum&);

// Lighting::at (shading_table.h) for unit normals, in lanes: the same float
// operations in the same order, so the same numbers. For the shading table,
// which a moving headlight needs anew for every view.
struct LightingData {
  float view[3];        // towards the eye
  const float* lights;  // per light its direction, halfway vector and intensity: 7 floats
  int lightCount;
  unsigned shininess;   // a whole number (Lighting::at raises to it by squaring)
};
// Normals (x, y, z)[i] for i < count (whole groups); diffuse and specular out.
using LightFn = void (*)(const LightingData&, const float* x, const float* y, const float* z, int count,
                         float* diffuse, float* specular);

// RenderField's normals in lanes: for i < count (whole groups), the code
// normal_code::encode(-(M * g)) gives the gradient g = (gx, gy, gz)[i], or
// normal_code::kZero where g is zero; M is column-major (m[3 * c + r]). The
// same float operations in the same order: the same codes.
using NormalFn = void (*)(const float* m, const float* gx, const float* gy, const float* gz, int count,
                          int* codes);

// A frame's rays in index space, as PreparedFrame keeps them for its walks.
// WalkFn is PreparedFrame::walks in lanes, for a frame whose field is the
// whole volume (no slab, not a part of an MPI whole): the ray from the eye
// through each sample position (x, y), clipped to the box of voxel centres
// [0, hi], and the range of its samples, with the same double operations in
// the same order, so the same walks.
struct WalkData {
  double eye[3], forward[3], right[3], up[3];  // index space
  double u0, du, v0, dv;  // the direction through (x, y): forward + u right + v up, normalized
  double hi[3];
  float step;
  double invStep;
};
// Per ray: its direction, where its samples start, and their range (first > last: none).
struct WalkLanes {
  alignas(64) float dx[kPacketLanes], dy[kPacketLanes], dz[kPacketLanes], t0[kPacketLanes];
  alignas(64) int first[kPacketLanes], last[kPacketLanes];
};
// n <= kPacketLanes rays
using WalkFn = void (*)(const WalkData&, const double* x, const double* y, int n, WalkLanes&);

struct Kernels {
  RunFn dvr8, dvr16, shaded8, shaded16, mip8, mip16;
  LightFn light;
  int packetLanes;  // rays per packet: the vector width
  PacketFn dvrPacket8, dvrPacket16, shadedPacket8, shadedPacket16, mipPacket8, mipPacket16;
  WalkFn walks;  // null: walked one ray after another
  NormalFn normals;
};

// The kernels of `lanes` lanes (8: AVX2, 16: AVX-512; 0: the widest this
// CPU has), or null where the CPU lacks them.
const Kernels* kernels(int lanes = 0);
// defined in simd_avx2.cpp and simd_avx512.cpp; call only through kernels()
const Kernels* avx2Kernels();
const Kernels* avx512Kernels();

// Elements of padding after codes and normals for the 4-byte gathers.
constexpr int kGatherPad = 4;

}  // namespace vol2::simd
