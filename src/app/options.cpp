#include "app/options.h"

#include <cmath>
#include <cstdio>
#include <optional>
#include <sstream>

#include "vol2/error.h"
#include "vol2/phantom.h"

namespace vol2::app {

namespace {

// Reads option values one by one, turning bad ones into InputError.
class Args {
 public:
  Args(int argc, char** argv) : argv_(argv + 1, argv + argc) {}
  bool done() const { return i_ >= argv_.size(); }
  std::string next() { return argv_[i_++]; }
  std::string value(const std::string& opt) {
    if (done()) throw InputError(opt, "needs a value");
    return next();
  }
  double number(const std::string& opt) {
    std::string s = value(opt);
    return parseNumber(opt, s);
  }
  int integer(const std::string& opt, int lo, int hi) {
    double d = number(opt);
    if (d != std::floor(d) || d < lo || d > hi)
      throw InputError(opt, "expected a whole number from " + std::to_string(lo) + " to " +
                                std::to_string(hi) + ", got " + argv_[i_ - 1]);
    return int(d);
  }
  static double parseNumber(const std::string& opt, const std::string& s) {
    char* end = nullptr;
    double d = std::strtod(s.c_str(), &end);
    if (s.empty() || *end != '\0' || !std::isfinite(d))
      throw InputError(opt, "expected a number, got '" + s + "'");
    return d;
  }

 private:
  std::vector<std::string> argv_;
  std::size_t i_ = 0;
};

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, sep)) out.push_back(item);
  return out;
}

glm::dvec3 parseVec3(const std::string& opt, const std::string& s) {
  auto parts = split(s, ',');
  if (parts.size() != 3) throw InputError(opt, "expected x,y,z, got '" + s + "'");
  return {Args::parseNumber(opt, parts[0]), Args::parseNumber(opt, parts[1]),
          Args::parseNumber(opt, parts[2])};
}

VoxelType parseType(const std::string& s) {
  for (VoxelType t : {VoxelType::UInt8, VoxelType::Int16, VoxelType::UInt16, VoxelType::Float32})
    if (s == voxelTypeName(t)) return t;
  throw InputError("--raw-type", "unknown voxel type '" + s + "' (uint8, int16, uint16, float32)");
}

Light parseLight(const std::string& s) {
  auto parts = split(s, ':');
  Light l;
  l.direction = parseVec3("--light", parts[0]);
  if (glm::length(l.direction) == 0) throw InputError("--light", "direction must not be zero");
  if (parts.size() > 1) l.intensity = float(Args::parseNumber("--light", parts[1]));
  return l;
}

glm::vec3 parseColour(const std::string& s, const std::string& opt = "--iso") {
  static const std::pair<const char*, glm::vec3> named[] = {
      {"white", {1, 1, 1}},       {"bone", {0.95f, 0.92f, 0.84f}}, {"skin", {0.9f, 0.7f, 0.6f}},
      {"red", {0.9f, 0.15f, 0.1f}}, {"green", {0.2f, 0.8f, 0.3f}}, {"blue", {0.2f, 0.4f, 0.95f}},
      {"yellow", {0.95f, 0.85f, 0.2f}}};
  for (auto& [name, c] : named)
    if (s == name) return c;
  unsigned r, g, b;
  if (s.size() == 7 && s[0] == '#' && std::sscanf(s.c_str() + 1, "%2x%2x%2x", &r, &g, &b) == 3)
    return glm::vec3(r, g, b) / 255.0f;
  throw InputError(opt, "unknown colour '" + s + "' (a name such as bone, skin, red, or #rrggbb)");
}

// --lines FILE[:colour[:width]]
struct LineSpec {
  std::string path;
  std::optional<glm::vec3> color;
  std::optional<float> width;
};

LineSpec lineSpec(const std::string& spec) {
  auto parts = split(spec, ':');
  if (parts.empty() || parts[0].empty() || parts.size() > 3)
    throw InputError("--lines", "expected FILE[:colour[:width]], got '" + spec + "'");
  LineSpec s{parts[0], {}, {}};
  if (parts.size() > 1 && !parts[1].empty()) s.color = parseColour(parts[1], "--lines");
  if (parts.size() > 2) {
    double w = Args::parseNumber("--lines", parts[2]);
    if (!(w > 0 && w <= 64)) throw InputError("--lines", "width must be between 0 and 64 pixels, got '" + parts[2] + "'");
    s.width = float(w);
  }
  return s;
}

std::uint8_t parseBypass(const std::string& list) {
  std::uint8_t bits = 0;
  for (const std::string& stage : split(list, ',')) {
    if (stage == "master") bits |= std::uint8_t(Stage::Master);
    else if (stage == "casters") bits |= std::uint8_t(Stage::Casters);
    else if (stage == "compositors") bits |= std::uint8_t(Stage::Compositors);
    else if (stage == "resampler") bits |= std::uint8_t(Stage::Resampler);
    else if (stage == "all") bits |= 0xF;
    else throw InputError("--bypass", "unknown stage '" + stage + "' (master, casters, compositors, resampler)");
  }
  return bits;
}

}  // namespace

std::string usage() {
  return R"(usage:
  vol2 info [FILE] [--json]
  vol2 render [FILE] -o OUT.png [options]
  vol2 bench [FILE] [options] [--frames N] [--modes iso,dvr,...]
  vol2 serve [FILE] [--port 8080] [--host 127.0.0.1] [--web DIR] [--fixed-shape] [options]
FILE is a volume file (.nrrd .nhdr .nii .nii.gz .mhd .mha .vtk .vti .slc .raw), a DICOM
folder, or shepp-logan[:N] (generated); without FILE the generated 256^3 head phantom.
options:
  --mode iso|dvr|dvr-shaded|mip   --iso V[:colour[:opacity]][,V...]   --tf PRESET|FILE|'v:r,g,b,a;...'
  --lines FILE[:colour[:width]] (polylines or OBJ 'l'; repeatable)   --box (the volume's outline)
  --size WxH   --azimuth D --elevation D --zoom F   --view CAM.json   --write-view CAM.json
  --mesh FILE[:colour[:opacity]] (.obj .ply .stl, repeatable)
  --cut-plane px,py,pz,nx,ny,nz[:slice|clip|cap[:opacity]] (world; clip removes the normal's side,
    cap clips and draws the cut face)  --cut-tf PRESET|FILE   --contours FILE:V1,V2,... (on the plane)
  --light x,y,z[:intensity] (camera space, repeatable)   --step VOXELS   --threads N
  --no-precomputed-normals --no-empty-skip --no-early-termination --no-simd   --stats STATS.json
  --simd-lanes 8|16 (AVX2 or AVX-512 kernels; default: the widest the CPU has)
  --raw-dims X,Y,Z --raw-type uint8|int16|uint16|float32 --raw-spacing X,Y,Z [--raw-big-endian]
interaction:
  --refine FROM:TO (e.g. 16:1) --partial 25|50|100 --rock N [--rock-amplitude D] --frames-out DIR
  --filter box|bilinear|biquadratic|pquadratic|bicubic|gaussian   --quality (PSNR per frame)
  --adaptive partial|full|off --threshold T (sampling inside squares; default off, vol2 serve partial; T 0.07)
pipeline:
  --casters N --compositors M --slabs S --balance rows|squares
  --memory-per-rank MIB (under mpirun: each rank reads only its slab; picks S so that it fits)
  --bypass master,casters,compositors,resampler   --overlay load
bench:
  --frames N --orbit-step D --modes LIST --path direct|pipeline|both --bypass-tables
  --levels (frames/s and PSNR per refinement level of --refine, adaptive off/full/partial or
            only --adaptive's; --frames-out DIR)
serve:
  --port N (0: any free port) --host ADDRESS --web DIR (the page) --fixed-shape (pages may not change casters)
)";
}

CommandLine parseCommandLine(int argc, char** argv) {
  CommandLine cl;
  Args a(argc, argv);
  if (a.done()) throw InputError("vol2", "no command given (info, render, bench, serve; see vol2 --help)");
  cl.command = a.next();
  if (cl.command != "info" && cl.command != "render" && cl.command != "bench" && cl.command != "serve")
    throw InputError(cl.command, "unknown command (info, render, bench, serve)");
  std::vector<Light> lights;
  while (!a.done()) {
    std::string o = a.next();
    if (o == "-o" || o == "--output") cl.output = a.value(o);
    else if (o == "--json") cl.json = true;
    else if (o == "--mode") cl.render.mode = a.value(o), cl.modeGiven = true;
    else if (o == "--iso") cl.isoSpecs = split(a.value(o), ',');
    else if (o == "--tf") cl.tf = a.value(o);
    else if (o == "--mesh") cl.meshSpecs.push_back(a.value(o));
    else if (o == "--cut-plane") cl.cutPlaneSpec = a.value(o);
    else if (o == "--cut-tf") cl.cutTf = a.value(o);
    else if (o == "--contours") cl.contoursSpec = a.value(o);
    else if (o == "--lines") cl.lineSpecs.push_back(a.value(o));
    else if (o == "--box") cl.box = true;
    else if (o == "--size") {
      std::string s = a.value(o);
      int w = 0, h = 0;
      char x = 0, extra = 0;
      if (std::sscanf(s.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || x != 'x' || w < 1 ||
          h < 1 || w > 16384 || h > 16384)
        throw InputError(o, "expected WxH with each side 1..16384, got '" + s + "'");
      cl.render.width = w, cl.render.height = h;
    } else if (o == "--azimuth") cl.azimuth = a.number(o);
    else if (o == "--elevation") cl.elevation = a.number(o);
    else if (o == "--zoom") {
      cl.zoom = a.number(o);
      if (!(cl.zoom > 0)) throw InputError(o, "must be positive");
    } else if (o == "--view") cl.viewFile = a.value(o);
    else if (o == "--write-view") cl.writeViewFile = a.value(o);
    else if (o == "--light") lights.push_back(parseLight(a.value(o)));
    else if (o == "--step") {
      cl.render.stepVoxels = a.number(o);
      if (!(cl.render.stepVoxels >= 1e-3 && cl.render.stepVoxels <= 16))
        throw InputError(o, "must be between 0.001 and 16 voxels");
    } else if (o == "--threads") cl.render.threads = a.integer(o, 1, 1024);
    else if (o == "--stats") cl.statsFile = a.value(o);
    else if (o == "--no-precomputed-normals") cl.render.precomputedNormals = false;
    else if (o == "--no-empty-skip") cl.render.emptySpaceSkipping = false;
    else if (o == "--no-early-termination") cl.render.earlyTermination = false;
    else if (o == "--no-simd") cl.render.simd = false;
    else if (o == "--simd-lanes") cl.render.simdLanes = a.integer(o, 8, 16);  // 8 or 16: validate()
    else if (o == "--frames") cl.frames = a.integer(o, 1, 100000);
    else if (o == "--orbit-step") cl.orbitStep = a.number(o);
    else if (o == "--modes") cl.benchModes = split(a.value(o), ',');
    else if (o == "--casters") cl.shape.casters = a.integer(o, 1, 256);
    else if (o == "--compositors") cl.shape.compositors = a.integer(o, 1, 64);
    else if (o == "--slabs") cl.shape.slabs = a.integer(o, 1, 64);
    else if (o == "--balance") {
      std::string b = a.value(o);
      if (b == "rows") cl.shape.balance = Balance::Rows;
      else if (b == "squares") cl.shape.balance = Balance::Squares;
      else throw InputError(o, "expected rows or squares, got '" + b + "'");
    } else if (o == "--bypass") cl.shape.bypass = parseBypass(a.value(o));
    else if (o == "--overlay") {
      std::string what = a.value(o);
      if (what != "load") throw InputError(o, "the only overlay is 'load'");
      cl.overlayLoad = true;
    } else if (o == "--path") {
      cl.benchPath = a.value(o);
      if (cl.benchPath != "direct" && cl.benchPath != "pipeline" && cl.benchPath != "both")
        throw InputError(o, "expected direct, pipeline or both");
    } else if (o == "--bypass-tables") cl.bypassTables = true;
    else if (o == "--levels") cl.levelTable = true;
    else if (o == "--memory-per-rank") {
      cl.memoryPerRankMiB = a.number(o);
      if (!(cl.memoryPerRankMiB >= 1)) throw InputError(o, "expected MiB, at least 1");
    }
    else if (o == "--refine") {
      std::string r = a.value(o);
      int from = 0, to = 0;
      char colon = 0, extra = 0;
      if (std::sscanf(r.c_str(), "%d%c%d%c", &from, &colon, &to, &extra) != 3 || colon != ':')
        throw InputError(o, "expected FROM:TO pixel spacings such as 16:1, got '" + r + "'");
      cl.refine = true, cl.refineFrom = from, cl.refineTo = to;
    } else if (o == "--partial") {
      int pct = a.integer(o, 1, 100);
      if (pct != 25 && pct != 50 && pct != 100) throw InputError(o, "must be 25, 50 or 100");
      cl.partialPhases = 100 / pct;
    } else if (o == "--rock") cl.rockFrames = a.integer(o, 1, 64);
    else if (o == "--rock-amplitude") cl.rockAmplitude = a.number(o);
    else if (o == "--filter") cl.filter = a.value(o);
    else if (o == "--frames-out") cl.framesOut = a.value(o);
    else if (o == "--quality") cl.quality = true;
    else if (o == "--adaptive") {
      cl.adaptive = a.value(o);
      if (cl.adaptive != "off" && cl.adaptive != "full" && cl.adaptive != "partial")
        throw InputError(o, "expected partial, full or off, got '" + cl.adaptive + "'");
    } else if (o == "--threshold") {
      double t = a.number(o);
      if (t < 0 || t > 1) throw InputError(o, "must be between 0 and 1");
      cl.threshold = float(t);
    }
    else if (o == "--port") cl.port = a.integer(o, 0, 65535);
    else if (o == "--host") cl.host = a.value(o);
    else if (o == "--web") cl.webDir = a.value(o);
    else if (o == "--fixed-shape") cl.fixedShape = true;
    else if (o == "--raw-dims") {
      glm::dvec3 d = parseVec3(o, a.value(o));
      if (!cl.raw) cl.raw = RawLayout{};
      for (int i = 0; i < 3; ++i) {
        if (d[i] < 1 || d[i] > 1 << 20 || d[i] != std::floor(d[i]))
          throw InputError(o, "each dimension must be a whole number from 1 to 1048576");
        cl.raw->dims[i] = int(d[i]);
      }
    } else if (o == "--raw-type") {
      if (!cl.raw) cl.raw = RawLayout{};
      cl.raw->type = parseType(a.value(o));
    } else if (o == "--raw-spacing") {
      if (!cl.raw) cl.raw = RawLayout{};
      cl.raw->spacing = parseVec3(o, a.value(o));
      for (int i = 0; i < 3; ++i)
        if (!(cl.raw->spacing[i] > 0)) throw InputError(o, "spacing must be positive");
    } else if (o == "--raw-big-endian") {
      if (!cl.raw) cl.raw = RawLayout{};
      cl.raw->bigEndian = true;
    } else if (!o.empty() && o[0] == '-') throw InputError(o, "unknown option (see vol2 --help)");
    else if (cl.input.empty()) cl.input = o;
    else throw InputError(o, "only one input volume may be given");
  }
  if (!lights.empty()) cl.render.lights = lights;
  if (cl.raw && cl.raw->dims.x == 0) throw InputError("--raw-dims", "is needed for a raw file");
  if (cl.command == "render" && cl.output.empty()) throw InputError("render", "needs -o OUT.png");
  for (const std::string& spec : cl.lineSpecs) lineSpec(spec);  // refuse a bad colour or width now
  return cl;
}

namespace {

TriangleMesh meshFor(const std::string& spec) {
  auto parts = split(spec, ':');
  if (parts.empty() || parts.size() > 3 || parts[0].empty()) throw InputError("--mesh", "bad item '" + spec + "'");
  std::size_t dropped = 0;
  TriangleMesh m = readMesh(parts[0], &dropped);
  if (dropped)
    std::fprintf(stderr, "vol2: %s: warning: %zu degenerate triangles ignored\n", parts[0].c_str(), dropped);
  if (parts.size() > 1) m.color = parseColour(parts[1], "--mesh");
  if (parts.size() > 2) {
    double a = Args::parseNumber("--mesh", parts[2]);
    if (!(a >= 0 && a <= 1)) throw InputError("--mesh", "opacity must be in 0..1");
    m.opacity = float(a);
  }
  return m;
}

CutPlane cutPlaneFor(const CommandLine& cl, const Volume& v) {
  CutPlane c;
  auto parts = split(cl.cutPlaneSpec, ':');
  auto numbers = parts.empty() ? std::vector<std::string>{} : split(parts[0], ',');
  if (parts.empty() || parts.size() > 3 || numbers.size() != 6)
    throw InputError("--cut-plane", "expected px,py,pz,nx,ny,nz[:slice|clip|cap[:opacity]], got '" +
                                        cl.cutPlaneSpec + "'");
  double x[6];
  for (int i = 0; i < 6; ++i) x[i] = Args::parseNumber("--cut-plane", numbers[std::size_t(i)]);
  c.enabled = true;
  c.point = {x[0], x[1], x[2]};
  c.normal = {x[3], x[4], x[5]};
  if (!(glm::length(c.normal) > 0)) throw InputError("--cut-plane", "the normal must not be zero");
  const std::string use = parts.size() > 1 ? parts[1] : "slice";
  if (use == "clip") c.clip = true, c.textured = false;
  else if (use == "cap") c.clip = true;
  else if (use != "slice") throw InputError("--cut-plane", "expected slice, clip or cap, got '" + use + "'");
  if (parts.size() > 2) {
    double a = Args::parseNumber("--cut-plane", parts[2]);
    if (!(a >= 0 && a <= 1)) throw InputError("--cut-plane", "opacity must be in 0..1");
    c.opacity = float(a);
  }
  auto [lo, hi] = v.range();
  if (!cl.cutTf.empty()) c.colormap = TransferFunction::load(cl.cutTf, lo, hi);
  if (const ContourSource& k = cl.contours; k.field) c.contours = sampleContours(*k.field, c, v, k.levels);
  return c;
}

ContourSource readContours(const std::string& spec) {
  auto at = spec.rfind(':');
  if (at == std::string::npos || at == 0 || at + 1 == spec.size())
    throw InputError("--contours", "expected FILE:V1,V2,..., got '" + spec + "'");
  ContourSource k;
  for (const std::string& l : split(spec.substr(at + 1), ','))
    k.levels.push_back(float(Args::parseNumber("--contours", l)));
  k.field = std::make_shared<const Volume>(readVolume(spec.substr(0, at)));
  return k;
}

}  // namespace

void readGeometryFiles(CommandLine& cl) {
  for (const std::string& spec : cl.lineSpecs) {
    LineSpec s = lineSpec(spec);
    LineSet set = readLines(s.path);
    if (s.color) set.color = *s.color;
    if (s.width) set.width = *s.width;
    cl.render.geometry.lines.push_back(std::move(set));
  }
  for (const std::string& spec : cl.meshSpecs) cl.render.geometry.meshes.push_back(meshFor(spec));
  if (!cl.contoursSpec.empty()) cl.contours = readContours(cl.contoursSpec);
  cl.lineSpecs.clear();
  cl.meshSpecs.clear();
  cl.contoursSpec.clear();
}

Volume loadInput(const CommandLine& cl, const InputPart& part) {
  if (cl.preloaded) return *cl.preloaded;
  std::string in = cl.input.empty() ? "shepp-logan" : cl.input;
  using Kind = InputPart::Kind;
  if (in.rfind("shepp-logan", 0) == 0) {
    int n = 256;
    if (in.size() > 11) {
      if (in[11] != ':') throw InputError(in, "write shepp-logan or shepp-logan:N");
      double d = Args::parseNumber(in, in.substr(12));
      if (d < 8 || d > 1024 || d != std::floor(d))
        throw InputError(in, "phantom size must be a whole number from 8 to 1024");
      n = int(d);
    }
    if (part.kind == Kind::Header) return sheppLoganPhantomHeader(n);
    if (part.kind == Kind::Slices) return sheppLoganPhantomSlices(n, part.zFirst, part.zLast);
    return sheppLoganPhantom(n);
  }
  ReadOptions ro;
  ro.raw = cl.raw;
  if (part.kind == Kind::Header) return readVolumeHeader(in, ro);
  if (part.kind == Kind::Slices) return readVolumeSlices(in, part.zFirst, part.zLast, ro);
  return readVolume(in, ro);
}

RenderOptions renderOptionsFor(const CommandLine& cl, const Volume& v, const std::string& mode) {
  RenderOptions o = cl.render;
  o.mode = mode;
  auto [lo, hi] = v.range();
  std::string tf = cl.tf.empty() ? (mode == "mip" ? "grey" : "default") : cl.tf;
  o.tf = TransferFunction::load(tf, lo, hi);
  o.isos.clear();
  static const glm::vec3 palette[] = {{0.9f, 0.7f, 0.6f}, {0.9f, 0.15f, 0.1f}, {0.95f, 0.85f, 0.2f},
                                      {0.2f, 0.4f, 0.95f}, {0.2f, 0.8f, 0.3f}};
  std::vector<std::string> specs = cl.isoSpecs;
  if (specs.empty()) specs.push_back(std::to_string(lo + 0.5 * (hi - lo)));
  for (std::size_t i = 0; i < specs.size(); ++i) {
    auto parts = split(specs[i], ':');
    if (parts.empty() || parts.size() > 3) throw InputError("--iso", "bad item '" + specs[i] + "'");
    IsoSurface s;
    s.value = Args::parseNumber("--iso", parts[0]);
    bool last = i + 1 == specs.size();
    // outer surfaces translucent by default so that the inner ones show through
    s.color = last && specs.size() > 1 ? glm::vec3(0.95f, 0.92f, 0.84f) : palette[i % 5];
    s.opacity = last ? 1.0f : 0.35f;
    if (parts.size() > 1) s.color = parseColour(parts[1]);
    if (parts.size() > 2) {
      s.opacity = float(Args::parseNumber("--iso", parts[2]));
      if (s.opacity < 0 || s.opacity > 1) throw InputError("--iso", "opacity must be in 0..1");
    }
    o.isos.push_back(s);
  }
  if (!cl.cutPlaneSpec.empty()) o.geometry.cut = cutPlaneFor(cl, v);
  else if (!cl.cutTf.empty() || cl.contours.field)
    throw InputError(cl.cutTf.empty() ? "--contours" : "--cut-tf", "needs --cut-plane");
  if (cl.box) o.geometry.lines.push_back(volumeOutline(v));
  return o;
}

Camera cameraFor(const CommandLine& cl, const Volume& v) {
  if (!cl.viewFile.empty()) return readCamera(cl.viewFile);
  return Camera::fit(v, cl.azimuth, cl.elevation, cl.zoom);
}

}  // namespace vol2::app
