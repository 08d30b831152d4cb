#include "server/mesh_upload.h"

#include "io/base64_digit.h"
#include "server/protocol.h"
#include "vol2/error.h"
#include "vol2/io.h"

namespace vol2::server {

namespace {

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
  TriangleMesh style;  // the colour and opacity are checked before the file is read
  styleMesh(m, style);
  std::string bytes = decodeBase64(m["data"].get_ref<const std::string&>(), "data", limits.maxMeshBytes);
  TriangleMesh mesh;
  try {
    mesh = readMeshFromMemory(bytes, name, &dropped);
  } catch (const InputError& e) {
    throw ProtocolError(e.what());
  }
  if (mesh.triangles.size() > limits.maxTriangles)
    throw ProtocolError(name + ": " + std::to_string(mesh.triangles.size()) + " triangles, more than this server takes (" +
                        std::to_string(limits.maxTriangles) + ")");
  mesh.name = name;
  mesh.color = style.color;
  mesh.opacity = style.opacity;
  return mesh;
}

}  // namespace vol2::server
