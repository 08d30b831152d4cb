#include "render/prepared_frame.h"

#include <algorithm>
#include <bit>
#include <cmath>

#include <emmintrin.h>

#include "render/core_function.h"
#include "render/empty_distance.h"
#include "render/trilinear.h"
#include "vol2/error.h"

namespace vol2 {

static std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

void validate(const RenderOptions& opt) {
  if (!CoreRegistry::instance().find(opt.mode))
    throw InputError("--mode " + opt.mode,
                     "unknown mode (known: " + joined(CoreRegistry::instance().names()) + ")");
  if (opt.simdLanes != 0 && opt.simdLanes != 8 && opt.simdLanes != 16)
    throw InputError("--simd-lanes", "must be 8 or 16 (0: the widest the CPU has)");
  if (opt.simd && opt.simdLanes != 0 && !simd::kernels(opt.simdLanes))
    throw InputError("--simd-lanes " + std::to_string(opt.simdLanes),
                     opt.simdLanes == 16 ? "this CPU has no AVX-512" : "this CPU has no AVX2");
  if (!(opt.stepVoxels > 0) || !std::isfinite(opt.stepVoxels))
    throw InputError("step", "must be a positive number of voxels");
  if (opt.width < 1 || opt.height < 1 || opt.width > 16384 || opt.height > 16384)
    throw InputError("size", "each side must be 1 to 16384 pixels");
}

PreparedFrame::PreparedFrame(const RenderField& f, const Camera& cam, const RenderOptions& opt)
    : field(f), camera(cam), pixelRays(cam.rays(opt.width, opt.height)), options(opt) {
  validate(opt);
  const CoreEntry* core = CoreRegistry::instance().find(opt.mode);
  castFn = f.wide() ? core->cast16 : core->cast8;
  compositing = core->compositing;
  worldToIndex = f.worldToIndex();
  step = float(opt.stepVoxels * f.minSpacing());
  prepareWalks();
  lutScale = float((kLutSize - 1) / f.maxCode());
  transmittanceFloor = opt.earlyTermination ? 1.0f - opt.terminationOpacity : -1.0f;
  for (const auto& iso : opt.isos)
    isos.push_back({float(f.code(iso.value)), iso.color, std::clamp(iso.opacity, 0.0f, 1.0f)});
  prepareTransferTables(*core);
  prepareLighting(core->shaded);
  const Geometry& g = opt.geometry;
  if (!g.meshes.empty() || g.cut.enabled) geometry = std::make_unique<const FrameGeometry>(*this);
  chooseSimd(*core);
}

void PreparedFrame::castManyBeside(const double* x, const double* y, int n, RaySegment* out,
                                   RenderStats& stats) const {
  thread_local std::vector<RayWalk> all;
  thread_local std::vector<RayHits> hits;  // of the rays that hit anything
  thread_local std::vector<int> hitting;
  all.resize(std::size_t(n)), hits.clear(), hitting.clear();
  walks(x, y, n, all.data());
  RayHits h;
  for (int i = 0; i < n; ++i) {
    if (!geometry->mayHit(x[i], y[i])) continue;
    geometry->collect(pixelRays.ray(x[i], y[i]), x[i], y[i], all[std::size_t(i)], h);
    if (h.count > 0) hits.push_back(h), hitting.push_back(i);
  }
  for (std::size_t j = 0; j < hits.size(); ++j) all[std::size_t(hitting[j])].hits = &hits[j];
  packetCastWalks(*this, all.data(), n, out, stats);
}

void PreparedFrame::chooseSimd(const CoreEntry& core) {
  const simd::Kernels* k = simd::kernels(options.simdLanes);
  if (options.simd && k && !partOfWhole_ && !slabClips_) walkRun_ = k->walks;
  // gather indices are signed 32-bit
  const bool addressable = field.layout().size + simd::kGatherPad < (std::size_t(1) << 30);
  if (!options.simd || !k || !core.simdRun || !addressable) return;
  if (core.shaded && !options.precomputedNormals) return;
  simdRun = core.simdRun(*k, field.wide());
  if (core.packetRun) {
    packetRun = core.packetRun(*k, field.wide());
    packetCast = core.castPacket, packetCastWalks = core.castPacketWalks, packetLanes = k->packetLanes;
  }
  const BrickLayout& L = field.layout();
  simdFrame.codes = field.wide() ? static_cast<const void*>(field.codes16()) : field.codes8();
  for (int a = 0; a < 3; ++a) {
    simdFrame.first[a] = L.first[a], simdFrame.last[a] = L.last[a];
    simdFrame.brickStride[a] = L.brickStride[a], simdFrame.voxelStride[a] = L.voxelStride[a];
  }
  simdFrame.lut = &lut[0].x;
  simdFrame.lutScale = lutScale;
  simdFrame.opaqueFirst = tables_->opaqueFirst;
  simdFrame.opaqueLast = tables_->opaqueLast;
  simdFrame.normals = field.normals();
  simdFrame.shading = shading ? shading->packed.data() : nullptr;
  simdFrame.shadingScale = shading ? shading->scale : 0;
  simdFrame.ambient = options.material.ambient;
  simdFrame.diffuse = options.material.diffuse;
  simdFrame.specular = options.material.specular;
  simdFrame.transmittanceFloor = transmittanceFloor;
  simdFrame.maxCode = float(field.maxCode());
  if (skipsCells()) {
    const Macrocells& c = field.cells();
    simdFrame.cellActive = tables_->cellActive.data();
    simdFrame.cellEmpty = tables_->cellEmpty.data();
    simdFrame.cellHi = c.hi.data();
    for (int a = 0; a < 3; ++a) simdFrame.cellLast[a] = c.cells[a] - 1;
    simdFrame.cellStride[0] = 1, simdFrame.cellStride[1] = c.cells.x, simdFrame.cellStride[2] = c.cells.x * c.cells.y;
  }
}

PreparedFrame::~PreparedFrame() = default;

void PreparedFrame::prepareWalks() {
  invStep_ = 1.0 / double(step);
  const PixelRays& p = pixelRays;
  const glm::dmat3 toIndex(worldToIndex);
  const glm::dvec3 eye(worldToIndex * glm::dvec4(p.eye, 1.0)), forward = toIndex * p.forward,
      right = toIndex * p.right, up = toIndex * p.up;
  const glm::ivec3 dims = field.layout().dims;
  simd::WalkData& r = indexRays_;
  for (int a = 0; a < 3; ++a) {
    r.eye[a] = eye[a], r.forward[a] = forward[a], r.right[a] = right[a], r.up[a] = up[a];
    r.hi[a] = double(dims[a] - 1);
  }
  // PixelRays::ray's u = cx + (2x/width - 1) halfW, v = cy + (1 - 2y/height) halfH
  r.u0 = p.cx - p.halfW, r.du = 2.0 * p.halfW / p.width, r.v0 = p.cy + p.halfH, r.dv = -2.0 * p.halfH / p.height;
  r.step = step, r.invStep = invStep_;
  partOfWhole_ = field.wholeLo() != glm::dvec3(0) || field.wholeHi() != glm::dvec3(dims - 1);
  slabClips_ = !field.slab().isLast(dims) || field.slab().begin > 0;
}

void PreparedFrame::prepareTransferTables(const CoreEntry& core) {
  const double unit = options.opacityUnitDistance > 0 ? options.opacityUnitDistance : field.minSpacing();
  const TransferKey key{options.tf, step / unit, core.name, options.isos};
  tables_ = field.transferTables().get(key, [&] {
    TransferTables t;
    bakeLut(t, key.exponent);
    markActiveCells(t, core);
    return t;
  });
  lut = tables_->lut.data();
  colorLut = tables_->colorLut.data();
}

void PreparedFrame::bakeLut(TransferTables& t, double exponent) const {
  t.lut.resize(kLutSize);
  t.colorLut.resize(kLutSize);
  t.opaqueBins.assign(kLutSize + 1, 0);
  t.opaqueFirst = kLutSize, t.opaqueLast = -1;
  for (int b = 0; b < kLutSize; ++b) {
    double v = field.physical(b / double(lutScale));
    glm::vec3 c = options.tf.color(v);
    float a = std::clamp(options.tf.alpha(v), 0.0f, 1.0f);
    // opacity per unit distance -> opacity over one step
    float alpha = a >= 1 ? 1.0f : float(1.0 - std::pow(1.0 - a, exponent));
    t.lut[b] = glm::vec4(c * alpha, alpha);
    t.colorLut[b] = c;
    t.opaqueBins[b + 1] = t.opaqueBins[b] + (alpha > 0 ? 1 : 0);
    if (alpha > 0) t.opaqueFirst = std::min(t.opaqueFirst, b), t.opaqueLast = b;
  }
}

void PreparedFrame::prepareLighting(bool shaded) {
  glm::dvec3 f = camera.forward(), r = camera.right(), u = camera.up();
  lighting = Lighting(glm::vec3(-f), options.material.shininess);
  for (const auto& l : options.lights) {
    glm::dvec3 d = l.direction.x * r + l.direction.y * u - l.direction.z * f;
    if (glm::length(d) == 0 || !std::isfinite(glm::length(d))) continue;
    lighting.add(glm::vec3(glm::normalize(d)), l.intensity);
  }
  if (shaded && options.precomputedNormals) shading = field.shadingTables().get(lighting);
}

glm::vec2 PreparedFrame::shadeFromTable(const std::uint32_t (&at)[8], glm::vec3 frac) const {
  const std::uint16_t* normals = field.normals();
  glm::vec2 v[8];
  for (int i = 0; i < 8; ++i) {
    const std::uint32_t packed = shading->packed[normals[at[i]]];
    v[i] = glm::vec2(float(packed & 0xFFFF), float(packed >> 16));
  }
  return trilerp(v, frac) * shading->scale;
}

glm::vec2 PreparedFrame::shadeFromGradient(glm::vec3 p, RenderStats& stats) const {
  stats.samples += 6;
  const glm::vec3 maxPos(field.layout().dims - 1);
  auto value = [&](glm::vec3 q) {
    q = glm::clamp(q, glm::vec3(0), maxPos);
    Corners c = cornersAt(field.layout(), q);
    return field.wide() ? sampleCodes(field.codes16(), c) : sampleCodes(field.codes8(), c);
  };
  glm::vec3 g;
  for (int a = 0; a < 3; ++a) {  // central differences, one-sided at the faces
    glm::vec3 lo = p, hi = p;
    lo[a] = std::max(p[a] - 1.0f, 0.0f);
    hi[a] = std::min(p[a] + 1.0f, maxPos[a]);
    g[a] = hi[a] > lo[a] ? (value(hi) - value(lo)) / (hi[a] - lo[a]) : 0.0f;
  }
  if (g == glm::vec3(0)) return ShadingTable::kNoGradientLight;
  return lighting.at(glm::normalize(-(glm::mat3(field.gradientToWorld()) * g)));
}

void PreparedFrame::markActiveCells(TransferTables& t, const CoreEntry& core) const {
  const Macrocells& c = field.cells();
  t.cellActive.resize(c.lo.size());
  glm::ivec3 lo(std::numeric_limits<int>::max()), hi(std::numeric_limits<int>::min());
  std::size_t active = 0;
  std::size_t i = 0;  // cells in index order: x fastest
  for (int z = 0; z < c.cells.z; ++z)
    for (int y = 0; y < c.cells.y; ++y)
      for (int x = 0; x < c.cells.x; ++x, ++i) {
        const bool on = core.cellActive(*this, t, float(c.lo[i]), float(c.hi[i]));
        t.cellActive[i] = on ? 1 : 0;
        active += on;
        if (on) lo = glm::min(lo, glm::ivec3(x, y, z)), hi = glm::max(hi, glm::ivec3(x, y, z));
      }
  t.activeBoxClips = lo != glm::ivec3(0) || hi != c.cells - 1;
  t.anyActive = lo.x <= hi.x;
  // Leaping over inactive cells costs every packet step a read of its lanes'
  // cells, and the leap's arithmetic where one is inactive; in a box of
  // nearly all active cells (a dense volume under its transfer function)
  // that costs more than the samples it passes over. Measured, 2 threads,
  // box clipping either way: ml256 dvr (97% active) 17.4 ms without the
  // cells against 19.6 with, ml512 dvr-shaded (90%) 40.4 against 45.8,
  // ironProt at 77% (a lower ramp) even, at 59% 12.8 against 12.0, LIDC2
  // (36%) 23.3 against 17.6.
  constexpr double kSkipBelow = 0.75;  // the share of the box's cells active
  const glm::dvec3 box = t.anyActive ? glm::dvec3(hi - lo + 1) : glm::dvec3(0);
  t.skipCells = !core.leapsEmptyBlocks || double(active) < kSkipBelow * box.x * box.y * box.z;
  // the distance transform is a pass over every cell (3.8 ms at 512^3 per
  // transfer function): only for the cores whose packets leap by it
  if (core.leapsEmptyBlocks && t.skipCells) t.cellEmpty = emptyDistance(t.cellActive, c.cells, simd::kGatherPad);
  if (!t.anyActive) return;
  // a cell's samples lie in [8c, 8c+8) along each axis
  t.activeLo = glm::vec3(lo * Macrocells::kCell) - 1.0f;
  t.activeHi = glm::vec3((hi + 1) * Macrocells::kCell) + 1.0f;
}

void PreparedFrame::clipToActive(const RayWalk& w, int& first, int& last) const {
  const TransferTables& t = *tables_;
  if (!t.activeBoxClips) return;
  if (!t.anyActive) {  // nothing to sample
    first = last + 1;
    return;
  }
  float t0 = -std::numeric_limits<float>::infinity(), t1 = std::numeric_limits<float>::infinity();
  for (int a = 0; a < 3; ++a) {
    const float o = w.origin[a], d = w.direction[a];
    if (d == 0) {
      if (o < t.activeLo[a] || o > t.activeHi[a]) t0 = 1, t1 = 0;
      continue;
    }
    float ta = (t.activeLo[a] - o) / d, tb = (t.activeHi[a] - o) / d;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta), t1 = std::min(t1, tb);
  }
  if (!(t0 <= t1)) {  // misses the box
    first = last + 1;
    return;
  }
  // a sample either way: the margin keeps rounding here away from any active cell
  const float k0 = (t0 - w.t0) / w.step, k1 = (t1 - w.t0) / w.step;
  if (k0 > float(first)) first = std::max(first, int(std::floor(k0)) - 1);
  if (k1 < float(last)) last = std::min(last, int(std::ceil(k1)) + 1);
}

// The distances [t0, t1] over which o + t d lies in the box [lo, hi] (t >= 0;
// t0 > t1: it misses), with inv = 1 / d per axis (infinite where d is 0).
static void clipToBox(const glm::dvec3& o, const glm::dvec3& d, const glm::dvec3& inv, const glm::dvec3& lo,
                      const glm::dvec3& hi, double& t0, double& t1) {
  t0 = 0, t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0) {
      if (o[a] < lo[a] || o[a] > hi[a]) t0 = 1, t1 = 0;
      continue;
    }
    double ta = (lo[a] - o[a]) * inv[a], tb = (hi[a] - o[a]) * inv[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta), t1 = std::min(t1, tb);
  }
}

// The next double above t (std::nextafter towards infinity; a positive finite
// t, as nearly always, without the call).
static double nextUp(double t) {
  return t > 0 && t < INFINITY ? std::bit_cast<double>(std::bit_cast<std::uint64_t>(t) + 1) : std::nextafter(t, INFINITY);
}

RayWalk PreparedFrame::walk(double x, double y) const {
  RayWalk w;
  walks(&x, &y, 1, &w);
  return w;
}

void PreparedFrame::walks(const double* x, const double* y, int n, RayWalk* out) const {
  if (walkRun_) {  // a packet's worth of walks at a time
    const glm::vec3 eye(float(indexRays_.eye[0]), float(indexRays_.eye[1]), float(indexRays_.eye[2]));
    for (int at = 0; at < n; at += simd::kPacketLanes) {
      const int m = std::min(simd::kPacketLanes, n - at);
      simd::WalkLanes l;
      walkRun_(indexRays_, x + at, y + at, m, l);
      for (int i = 0; i < m; ++i)
        out[at + i] = {eye, {l.dx[i], l.dy[i], l.dz[i]}, step, invStep_, l.t0[i], l.first[i], l.last[i], false, nullptr};
    }
    return;
  }
  // the direction (forward + u right + v up) / sqrt(1 + u^2 + v^2) and its
  // inverse, the square roots and divides being a walk's longest steps, for
  // two rays at once
  const simd::WalkData& r = indexRays_;
  const glm::dvec3 eye(r.eye[0], r.eye[1], r.eye[2]);
  for (int i = 0; i < n; i += 2) {
    const int j = std::min(i + 1, n - 1);  // the second ray, or the first again
    const __m128d u = _mm_add_pd(_mm_set1_pd(r.u0), _mm_mul_pd(_mm_setr_pd(x[i], x[j]), _mm_set1_pd(r.du)));
    const __m128d v = _mm_add_pd(_mm_set1_pd(r.v0), _mm_mul_pd(_mm_setr_pd(y[i], y[j]), _mm_set1_pd(r.dv)));
    const __m128d one = _mm_set1_pd(1.0);
    const __m128d s = _mm_div_pd(one, _mm_sqrt_pd(_mm_add_pd(_mm_add_pd(one, _mm_mul_pd(u, u)), _mm_mul_pd(v, v))));
    alignas(16) double d[3][2], inv[3][2];
    for (int a = 0; a < 3; ++a) {
      const __m128d along = _mm_add_pd(_mm_add_pd(_mm_set1_pd(r.forward[a]), _mm_mul_pd(u, _mm_set1_pd(r.right[a]))),
                                       _mm_mul_pd(v, _mm_set1_pd(r.up[a])));
      const __m128d da = _mm_mul_pd(along, s);
      _mm_store_pd(d[a], da);
      _mm_store_pd(inv[a], _mm_div_pd(one, da));
    }
    for (int k = 0; k < std::min(2, n - i); ++k)
      out[i + k] = walk(eye, {d[0][k], d[1][k], d[2][k]}, {inv[0][k], inv[1][k], inv[2][k]});
  }
}

RayWalk PreparedFrame::walk(const glm::dvec3& o, const glm::dvec3& d, const glm::dvec3& inv) const {
  // inv = 1 / d: one divide per axis for every clip below
  RayWalk w{glm::vec3(o), glm::vec3(d), step, invStep_, 0, 0, -1, false, nullptr};
  // clip against the box of voxel centres [0, dims-1]
  const glm::ivec3 dims = field.layout().dims;
  double t0, t1;
  clipToBox(o, d, inv, glm::dvec3(0), glm::dvec3(dims - 1), t0, t1);
  if (t0 > t1) return w;
  // sample 0 where the ray enters the whole volume (up to rounding, which
  // truncation absorbs): the same on every rank; a part's own box is not the whole's
  double entry = t0, whole1;
  if (partOfWhole_)
    clipToBox(o, d, inv, field.wholeLo(), field.wholeHi(), entry, whole1);
  w.t0 = float(entry);
  const int volumeFirst = 0;
  w.first = t0 <= entry ? volumeFirst : w.sampleAtOrAfter(t0);  // later: a part's own box
  w.last = w.sampleAtOrAfter(nextUp(t1)) - 1;
  if (w.first == volumeFirst) w.last = std::max(w.last, volumeFirst);  // the entry itself, however short the way
  // then to the slab's half-open range [begin, end) along its axis
  const Slab& slab = field.slab();
  const int a = slab.axis;
  if (slabClips_) {
    double lo = slab.begin, hi = slab.isLast(dims) ? INFINITY : slab.end;
    if (d[a] == 0) {
      if (o[a] < lo || o[a] >= hi) w.last = w.first - 1;
    } else {
      // samples with lo <= o + t d < hi (an infinite distance is past or
      // before every sample: sampleAtOrAfter gives kFarSamples or -kFarSamples)
      const double ta = (lo - o[a]) * inv[a], tb = (hi - o[a]) * inv[a];  // hi infinite: tb too
      if (d[a] > 0) {
        w.first = std::max(w.first, w.sampleAtOrAfter(ta));
        w.last = std::min(w.last, w.sampleAtOrAfter(tb) - 1);
      } else {  // moving down: lo <= p  <=>  t <= ta;  p < hi  <=>  t > tb
        w.last = std::min(w.last, w.sampleAtOrAfter(std::nextafter(ta, INFINITY)) - 1);
        w.first = std::max(w.first, w.sampleAtOrAfter(std::nextafter(tb, INFINITY)));
      }
    }
  }
  w.previousInside = w.first > volumeFirst;
  return w;
}

}  // namespace vol2
