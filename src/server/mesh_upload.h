#pragma once
// A mesh sent by a page ("load-mesh"): the file's bytes in base64, its name
// (whose extension picks OBJ, PLY or STL: the reader says which it takes), and optionally its colour and
// opacity. Checked against the server's limits before anything is parsed.
#include <cstddef>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "server/viewer_settings.h"
#include "vol2/geometry.h"

namespace vol2::server {

// Standard base64 (RFC 4648, with its padding); throws ProtocolError naming
// `field` and the first bad character. The decoded size is checked against
// `maxBytes` before decoding.
std::string decodeBase64(std::string_view text, const std::string& field, std::size_t maxBytes);

// The mesh of a "load-mesh" message; throws ProtocolError when a field is
// invalid, the file is too big, unreadable or holds no triangle. `dropped`:
// degenerate triangles left out.
TriangleMesh meshFromUpload(const nlohmann::json& message, const ServerLimits& limits, std::size_t& dropped);

}  // namespace vol2::server
