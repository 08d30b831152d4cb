#include "server/protocol.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "pipeline/reconstruction.h"
#include "vol2/error.h"
#include "vol2/renderer.h"

namespace vol2::server {

namespace {

using nlohmann::json;

[[noreturn]] void refuse(const std::string& field, const std::string& reason) {
  throw ProtocolError("\"" + field + "\" " + reason);
}

double number(const json& j, const std::string& field, double lo, double hi) {
  if (!j.is_number()) refuse(field, "must be a number");
  double d = j.get<double>();
  if (!std::isfinite(d) || d < lo || d > hi)
    refuse(field, "must be a finite number from " + json(lo).dump() + " to " + json(hi).dump());
  return d;
}

int integer(const json& j, const std::string& field, int lo, int hi) {
  double d = number(j, field, lo, hi);
  if (d != std::floor(d)) refuse(field, "must be a whole number");
  return int(d);
}

std::string text(const json& j, const std::string& field) {
  if (!j.is_string()) refuse(field, "must be a string");
  return j.get<std::string>();
}

bool flag(const json& j, const std::string& field) {
  if (!j.is_boolean()) refuse(field, "must be true or false");
  return j.get<bool>();
}

glm::dvec3 vec3(const json& j, const std::string& field, double limit) {
  if (!j.is_array() || j.size() != 3) refuse(field, "must be three numbers");
  return {number(j[0], field, -limit, limit), number(j[1], field, -limit, limit),
          number(j[2], field, -limit, limit)};
}

glm::vec3 colour(const json& j, const std::string& field) {
  unsigned r, g, b;
  char extra;
  if (j.is_string()) {
    std::string s = j.get<std::string>();
    if (s.size() == 7 && s[0] == '#' && std::sscanf(s.c_str() + 1, "%2x%2x%2x%c", &r, &g, &b, &extra) == 3)
      return glm::vec3(r, g, b) / 255.0f;
    refuse(field, "must be #rrggbb or [r, g, b] in 0..1");
  }
  return glm::vec3(vec3(j, field, 1)) ;
}

bool powerOfTwo(int v) { return v > 0 && (v & (v - 1)) == 0; }

std::vector<IsoSurface> isos(const json& j, const ServerLimits& limits, double lo, double hi) {
  if (!j.is_array() || j.empty() || int(j.size()) > limits.maxIsos)
    refuse("isos", "must be a list of 1 to " + std::to_string(limits.maxIsos) + " surfaces");
  // a surface outside the data range is allowed (it shows nothing) but not an absurd one
  double margin = std::max(1.0, hi - lo);
  std::vector<IsoSurface> out;
  for (const json& item : j) {
    if (!item.is_object() || !item.contains("value")) refuse("isos", "items must be {value, color, opacity}");
    IsoSurface s;
    s.value = number(item["value"], "isos.value", lo - margin, hi + margin);
    if (item.contains("color")) s.color = colour(item["color"], "isos.color");
    if (item.contains("opacity")) s.opacity = float(number(item["opacity"], "isos.opacity", 0, 1));
    out.push_back(s);
  }
  return out;
}

std::vector<Light> lights(const json& j) {
  if (!j.is_array() || j.empty() || j.size() > 4) refuse("lights", "must be a list of 1 to 4 lights");
  std::vector<Light> out;
  for (const json& item : j) {
    if (!item.is_object() || !item.contains("direction")) refuse("lights", "items must be {direction, intensity}");
    Light l;
    l.direction = vec3(item["direction"], "lights.direction", 1e6);
    if (glm::length(l.direction) < 1e-9) refuse("lights.direction", "must not be zero");
    l.direction = glm::normalize(l.direction);
    if (item.contains("intensity")) l.intensity = float(number(item["intensity"], "lights.intensity", 0, 4));
    out.push_back(l);
  }
  return out;
}

TransferFunction transferFunction(const json& j, double lo, double hi) {
  try {
    return TransferFunction::fromJson(j.dump(), "tf", lo, hi);
  } catch (const InputError& e) {
    throw ProtocolError(e.what());
  }
}

// The box on or off: the outline among the lines, once, or not at all.
void showBox(bool on, ViewerSettings& s) {
  auto& lines = s.options.geometry.lines;
  std::erase_if(lines, [&](const LineSet& l) { return l.name == s.outline.name; });
  if (on) lines.push_back(s.outline);
}

bool boxShown(const ViewerSettings& s) {
  const auto& lines = s.options.geometry.lines;
  return std::any_of(lines.begin(), lines.end(), [&](const LineSet& l) { return l.name == s.outline.name; });
}

constexpr std::size_t kMaxContourLevels = 16;

// The fields of a "cut" setting, each optional, changing only those given.
// A moved plane or new levels leave the contours' grid empty, for
// refreshContours to sample again.
void cutPlane(const json& j, ViewerSettings& s, double lo, double hi) {
  if (!j.is_object())
    refuse("cut", "must be an object with any of enabled, point, normal, mode, textured, opacity, colormap, contours");
  CutPlane& cut = s.options.geometry.cut;
  glm::dvec3 center(0);
  double radius = 1e6;
  if (!s.outline.points.empty()) outlineBounds(s.outline, center, radius);
  for (const auto& [key, v] : j.items()) {
    std::string field = "cut." + key;
    if (key == "enabled") cut.enabled = flag(v, field);
    else if (key == "point") {
      glm::dvec3 p = vec3(v, field, 1e9);
      // the plane may leave the volume, but not go absurdly far
      if (glm::length(p - center) > 4 * radius + 1)
        refuse(field, "must lie within two of the volume's box diagonals from its centre");
      cut.point = p;
      cut.contours.values.clear();
    } else if (key == "normal") {
      glm::dvec3 n = vec3(v, field, 1e6);
      if (glm::length(n) < 1e-9) refuse(field, "must not be zero");
      cut.normal = glm::normalize(n);
      cut.contours.values.clear();
    } else if (key == "contours") {
      if (!v.is_array() || v.size() > kMaxContourLevels)
        refuse(field, "must be a list of at most " + std::to_string(kMaxContourLevels) + " values");
      std::vector<float> levels;
      for (const json& level : v) levels.push_back(float(number(level, field, -1e30, 1e30)));
      cut.contours.levels = std::move(levels);
      cut.contours.values.clear();
    } else if (key == "mode") {
      std::string mode = text(v, field);
      if (mode != "clip" && mode != "slice") refuse(field, "must be clip or slice");
      cut.clip = mode == "clip";
    } else if (key == "textured") cut.textured = flag(v, field);
    else if (key == "opacity") cut.opacity = float(number(v, field, 0, 1));
    else if (key == "colormap") {
      std::string name = text(v, field);
      auto names = TransferFunction::presetNames();
      if (std::find(names.begin(), names.end(), name) == names.end()) refuse(field, "unknown preset '" + name + "'");
      cut.colormap = TransferFunction::preset(name, lo, hi);
      s.cutColormap = name;
    } else {
      refuse(field, "is not part of the cut plane (enabled, point, normal, mode, textured, opacity, colormap, contours)");
    }
  }
}

// The index of a loaded mesh.
std::size_t meshIndex(const json& j, const std::string& field, const ViewerSettings& s) {
  int n = int(s.options.geometry.meshes.size());
  if (n == 0) refuse(field, "names a mesh, but none is loaded");
  return std::size_t(integer(j, field, 0, n - 1));
}

// One "set" field; returns the Change bits it causes.
unsigned setField(const std::string& key, const json& v, ViewerSettings& s, const ServerLimits& limits,
                  double lo, double hi) {
  InteractionSettings& in = s.interaction;
  if (key == "mode") {
    std::string m = text(v, key);
    auto modes = Renderer::modes();
    if (std::find(modes.begin(), modes.end(), m) == modes.end()) refuse(key, "unknown mode '" + m + "'");
    s.options.mode = m;
    return RenderChange;
  }
  if (key == "isos") return s.options.isos = isos(v, limits, lo, hi), RenderChange;
  if (key == "tf_preset") {
    std::string name = text(v, key);
    auto names = TransferFunction::presetNames();
    if (std::find(names.begin(), names.end(), name) == names.end()) refuse(key, "unknown preset '" + name + "'");
    s.options.tf = TransferFunction::preset(name, lo, hi);
    s.tfPreset = name;
    return RenderChange;
  }
  if (key == "tf") return s.options.tf = transferFunction(v, lo, hi), s.tfPreset.clear(), RenderChange;
  if (key == "lights") return s.options.lights = lights(v), RenderChange;
  if (key == "step") return s.options.stepVoxels = number(v, key, 0.1, 8), RenderChange;
  if (key == "overlay") return s.overlay = flag(v, key), RenderChange;
  if (key == "size") {
    if (!v.is_array() || v.size() != 2) refuse(key, "must be [width, height]");
    s.options.width = integer(v[0], key, limits.minSize, limits.maxSize);
    s.options.height = integer(v[1], key, limits.minSize, limits.maxSize);
    return RenderChange;
  }
  if (key == "filter") {
    std::string f = text(v, key);
    try {
      parseFilter(f);
    } catch (const InputError&) {
      refuse(key, "unknown kernel '" + f + "' (box, bilinear, biquadratic, pquadratic, bicubic, gaussian)");
    }
    return in.filter = f, ScheduleChange;
  }
  if (key == "partial") {
    int pct = integer(v, key, 25, 100);
    if (pct != 25 && pct != 50 && pct != 100) refuse(key, "must be 25, 50 or 100");
    return in.partialPhases = 100 / pct, ScheduleChange;
  }
  if (key == "refine") {
    if (!v.is_array() || v.size() != 2) refuse(key, "must be [from, to] pixel spacings");
    int from = integer(v[0], key, 1, 64), to = integer(v[1], key, 1, 64);
    if (!powerOfTwo(from) || !powerOfTwo(to) || to > from) refuse(key, "must be powers of two with from >= to");
    in.coarsest = from, in.finest = to;
    return ScheduleChange;
  }
  if (key == "adaptive") {
    std::string a = text(v, key);
    if (a != "off" && a != "full" && a != "partial") refuse(key, "must be off, full or partial");
    return in.adaptive = a, ScheduleChange;
  }
  if (key == "threshold") return in.threshold = float(number(v, key, 0, 1)), ScheduleChange;
  if (key == "rock") return in.rockFrames = integer(v, key, 0, 64), ScheduleChange;
  if (key == "rock_amplitude") return in.rockAmplitude = number(v, key, 0, 45), ScheduleChange;
  if (key == "balance") {
    std::string b = text(v, key);
    if (b != "rows" && b != "squares") refuse(key, "must be rows or squares");
    s.shape.balance = b == "rows" ? Balance::Rows : Balance::Squares;
    return ShapeChange;
  }
  if (key == "box") return showBox(flag(v, key), s), RenderChange;
  if (key == "cut") return cutPlane(v, s, lo, hi), RenderChange;
  if (key == "mesh_style") {
    if (!v.is_object() || !v.contains("index")) refuse(key, "must be {index, color, opacity}");
    for (const auto& [k, _] : v.items())
      if (k != "index" && k != "color" && k != "opacity") refuse(key + "." + k, "is not a mesh style (index, color, opacity)");
    styleMesh(v, s.options.geometry.meshes[meshIndex(v["index"], key + ".index", s)], key + ".");
    return RenderChange;
  }
  if (key == "remove_mesh") {
    auto& meshes = s.options.geometry.meshes;
    meshes.erase(meshes.begin() + std::ptrdiff_t(meshIndex(v, key, s)));
    return RenderChange;
  }
  if (key == "casters" || key == "compositors") {
    if (!limits.reshape) refuse(key, "cannot be changed on this server (started with --fixed-shape)");
    int& field = key == "casters" ? s.shape.casters : s.shape.compositors;
    field = integer(v, key, 1, key == "casters" ? limits.maxCasters : limits.maxCompositors);
    return ShapeChange;
  }
  refuse(key, "is not a setting");
}

}  // namespace

void refreshContours(ViewerSettings& s, const Volume& volume) {
  CutPlane& cut = s.options.geometry.cut;
  PlaneContours& k = cut.contours;
  if (k.levels.empty() || !k.values.empty()) return;
  PlaneContours fresh = sampleContours(s.contourField ? *s.contourField : volume, cut, volume, k.levels);
  fresh.colors = k.colors, fresh.width = k.width;
  k = std::move(fresh);
}

void styleMesh(const json& fields, TriangleMesh& mesh, const std::string& prefix) {
  if (fields.contains("color")) mesh.color = colour(fields["color"], prefix + "color");
  if (fields.contains("opacity")) mesh.opacity = float(number(fields["opacity"], prefix + "opacity", 0, 1));
}

void outlineBounds(const LineSet& outline, glm::dvec3& center, double& radius) {
  glm::dvec3 lo(outline.points.at(0)), hi = lo;
  for (const glm::vec3& p : outline.points) lo = glm::min(lo, glm::dvec3(p)), hi = glm::max(hi, glm::dvec3(p));
  center = (lo + hi) / 2.0;
  radius = glm::length(hi - lo) / 2;
}

json parseClientMessage(const std::string& text) {
  json j = json::parse(text, nullptr, false);
  if (j.is_discarded()) throw ProtocolError("not valid JSON");
  if (!j.is_object() || !j.contains("type") || !j["type"].is_string())
    throw ProtocolError("a message must be a JSON object with a string \"type\"");
  return j;
}

unsigned applyView(const json& m, ViewerSettings& settings) {
  ViewerSettings s = settings;
  unsigned changes = 0;
  for (const auto& [key, v] : m.items()) {
    if (key == "type") continue;
    if (key == "reset") {
      if (flag(v, key)) s.camera = s.home;
    } else if (key == "camera") {
      if (!v.is_object()) refuse(key, "must be an object with position, focal_point, view_up, view_angle");
      try {
        s.camera = Camera::fromJson(v.dump(), "camera");
      } catch (const InputError& e) {
        throw ProtocolError(e.what());
      }
    } else if (key == "orbit") {
      if (!v.is_object()) refuse(key, "must be {azimuth, elevation} in degrees");
      if (v.contains("azimuth")) s.camera.azimuth(number(v["azimuth"], "orbit.azimuth", -360, 360));
      if (v.contains("elevation")) s.camera.elevation(number(v["elevation"], "orbit.elevation", -360, 360));
      s.camera.orthogonalizeViewUp();
    } else if (key == "dolly") {
      s.camera.dolly(number(v, key, 0.05, 20));
    } else if (key == "pan") {
      // in view heights at the focal distance, x right, y up
      if (!v.is_array() || v.size() != 2) refuse(key, "must be [dx, dy] in view heights");
      double dx = number(v[0], key, -10, 10), dy = number(v[1], key, -10, 10);
      double dist = glm::length(s.camera.focalPoint - s.camera.position);
      double height = 2 * dist * std::tan(glm::radians(s.camera.viewAngle) / 2);
      glm::dvec3 shift = (-dx * s.camera.right() - dy * s.camera.up()) * height;
      s.camera.position += shift, s.camera.focalPoint += shift;
    } else {
      refuse(key, "is not part of a view message (camera, orbit, dolly, pan, reset)");
    }
    changes |= ViewChange;
  }
  settings = s;
  return changes;
}

unsigned applySet(const json& m, ViewerSettings& settings, const ServerLimits& limits, double lo, double hi) {
  ViewerSettings s = settings;
  unsigned changes = 0;
  for (const auto& [key, v] : m.items())
    if (key != "type") changes |= setField(key, v, s, limits, lo, hi);
  settings = s;
  return changes;
}

json settingsJson(const ViewerSettings& s) {
  json isos = json::array();
  for (const IsoSurface& i : s.options.isos)
    isos.push_back({{"value", i.value}, {"color", {i.color.r, i.color.g, i.color.b}}, {"opacity", i.opacity}});
  json lights = json::array();
  for (const Light& l : s.options.lights)
    lights.push_back({{"direction", {l.direction.x, l.direction.y, l.direction.z}}, {"intensity", l.intensity}});
  json meshes = json::array();
  for (const TriangleMesh& m : s.options.geometry.meshes)
    meshes.push_back({{"name", m.name},
                      {"triangles", m.triangles.size()},
                      {"color", {m.color.r, m.color.g, m.color.b}},
                      {"opacity", m.opacity}});
  const CutPlane& cut = s.options.geometry.cut;
  json cutJson{{"enabled", cut.enabled},
               {"point", {cut.point.x, cut.point.y, cut.point.z}},
               {"normal", {cut.normal.x, cut.normal.y, cut.normal.z}},
               {"mode", cut.clip ? "clip" : "slice"},
               {"textured", cut.textured},
               {"opacity", cut.opacity},
               {"colormap", s.cutColormap},
               {"contours", cut.contours.levels}};
  const InteractionSettings& in = s.interaction;
  return {{"mode", s.options.mode},
          {"isos", isos},
          {"tf", json::parse(s.options.tf.toJson())[0]},
          {"tf_preset", s.tfPreset},
          {"lights", lights},
          {"step", s.options.stepVoxels},
          {"size", {s.options.width, s.options.height}},
          {"overlay", s.overlay},
          {"filter", in.filter},
          {"partial", 100 / in.partialPhases},
          {"refine", {in.coarsest, in.finest}},
          {"adaptive", in.adaptive},
          {"threshold", in.threshold},
          {"rock", in.rockFrames},
          {"rock_amplitude", in.rockAmplitude},
          {"balance", s.shape.balance == Balance::Rows ? "rows" : "squares"},
          {"casters", s.shape.casters},
          {"compositors", s.shape.compositors},
          {"box", boxShown(s)},
          {"cut", cutJson},
          {"meshes", meshes},
          {"camera", json::parse(s.camera.toJson())}};
}

}  // namespace vol2::server
