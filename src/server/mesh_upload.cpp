#include "server/mesh_upload.h"

#include <algorithm>
#include <cctype>
#include <sstream>

#include "io/base64_digit.h"
#include "server/protocol.h"
#include "vol2/error.h"
#include "vol2/io.h"

namespace vol2::server {

namespace {

std::string lowerExtension(const std::string& name) {
  auto dot = name.rfind('.');
  std::string ext = dot == std::string::npos ? "" : name.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext;
}

// Bytes one value of a PLY property type takes at least: its size in a
// binary file, a digit and a separator in an ASCII one; 0 for an unknown type.
std::size_t plyValueBytes(const std::string& type, bool ascii) {
  static const std::pair<const char*, std::size_t> sizes[] = {
      {"char", 1},  {"uchar", 1},  {"int8", 1},  {"uint8", 1},  {"short", 2},   {"ushort", 2},  {"int16", 2},
      {"uint16", 2}, {"int", 4},   {"uint", 4},  {"int32", 4},  {"uint32", 4},  {"float", 4},   {"float32", 4},
      {"double", 8}, {"float64", 8}};
  for (const auto& [name, size] : sizes)
    if (type == name) return ascii ? 2 : size;
  return 0;
}

// A PLY header states how many vertices and faces follow; a file far too
// short for its counts is refused before the reader is asked to make room
// for them (a header's lie would otherwise cost minutes and gigabytes).
void checkPlyCounts(const std::string& bytes, const std::string& name) {
  std::size_t end = bytes.find("end_header");
  if (end == std::string::npos || end > (1 << 16)) return;  // the reader says what is wrong
  std::istringstream header(bytes.substr(0, end));
  bool ascii = false;
  double needed = 0, count = 0, perElement = 0;
  std::string line;
  auto finish = [&] { needed += count * perElement, count = 0, perElement = 0; };
  while (std::getline(header, line)) {
    std::istringstream words(line);
    std::string word, type;
    words >> word;
    if (word == "format") words >> type, ascii = type == "ascii";
    else if (word == "element") finish(), words >> type >> count;
    else if (word == "property" && words >> type) {
      std::string countType;
      if (type == "list") words >> countType, type = countType;  // a list may be empty: its count alone
      perElement += plyValueBytes(type, ascii);
    }
  }
  finish();
  std::size_t body = bytes.size() - end - std::string_view("end_header").size();
  if (needed > double(body))
    throw ProtocolError(name + ": its header declares elements needing at least " + std::to_string(std::size_t(needed)) +
                        " bytes, but the file holds " + std::to_string(body) + " after it");
}

std::string megabytes(std::size_t bytes) { return std::to_string((bytes + (1 << 20) - 1) >> 20) + " MiB"; }

}  // namespace

std::string decodeBase64(std::string_view text, const std::string& field, std::size_t maxBytes) {
  auto bad = [&](const std::string& why) { throw ProtocolError("\"" + field + "\" is not base64: " + why); };
  if (text.size() % 4) bad("its length is not a multiple of 4");
  std::size_t padding = text.empty() ? 0 : (text.back() == '=') + (text.size() > 1 && text[text.size() - 2] == '=');
  std::size_t size = text.size() / 4 * 3 - padding;
  if (size > maxBytes)
    throw ProtocolError("\"" + field + "\" holds " + megabytes(size) + ", more than this server takes (" +
                        megabytes(maxBytes) + ")");
  std::string out;
  out.reserve(size);
  for (std::size_t i = 0; i < text.size(); i += 4) {
    unsigned bits = 0;
    for (std::size_t k = 0; k < 4; ++k) {
      std::size_t at = i + k;
      bool pad = at >= text.size() - padding;
      int d = pad ? 0 : io::base64Digit(static_cast<unsigned char>(text[at]));
      if (d < 0) bad("character " + std::to_string(at) + " is not a base64 digit");
      bits = bits << 6 | unsigned(d);
    }
    out.push_back(char(bits >> 16));
    out.push_back(char(bits >> 8 & 0xFF));
    out.push_back(char(bits & 0xFF));
  }
  out.resize(size);
  return out;
}

TriangleMesh meshFromUpload(const nlohmann::json& m, const ServerLimits& limits, std::size_t& dropped) {
  for (const auto& [key, v] : m.items())
    if (key != "type" && key != "name" && key != "data" && key != "color" && key != "opacity")
      throw ProtocolError("\"" + key + "\" is not part of a load-mesh message (name, data, color, opacity)");
  if (!m.contains("name") || !m["name"].is_string()) throw ProtocolError("\"name\" must be the file's name");
  if (!m.contains("data") || !m["data"].is_string()) throw ProtocolError("\"data\" must be the file's bytes in base64");
  std::string name = m["name"];
  if (name.empty() || name.size() > 255) throw ProtocolError("\"name\" must be 1 to 255 characters");
  std::string ext = lowerExtension(name);
  if (ext != "obj" && ext != "ply" && ext != "stl")
    throw ProtocolError(name + ": a mesh must be an .obj, .ply or .stl file (\"name\" says which)");
  TriangleMesh style;  // the colour and opacity are checked before the file is read
  styleMesh(m, style);
  std::string bytes = decodeBase64(m["data"].get_ref<const std::string&>(), "data", limits.maxMeshBytes);
  if (ext == "ply") checkPlyCounts(bytes, name);
  TriangleMesh mesh;
  try {
    mesh = readMeshFromMemory(bytes, name, &dropped);
  } catch (const InputError& e) {
    throw ProtocolError(e.what());
  }
  if (mesh.triangles.empty()) throw ProtocolError(name + ": holds no triangle");
  if (mesh.triangles.size() > limits.maxTriangles)
    throw ProtocolError(name + ": " + std::to_string(mesh.triangles.size()) + " triangles, more than this server takes (" +
                        std::to_string(limits.maxTriangles) + ")");
  mesh.name = name;
  mesh.color = style.color;
  mesh.opacity = style.opacity;
  return mesh;
}

}  // namespace vol2::server
