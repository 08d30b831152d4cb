#pragma once
// The viewer protocol (README, "The viewer"): client text messages parsed and
// checked field by field. A message that fails any check throws
// ProtocolError and changes nothing.
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "server/viewer_settings.h"

namespace vol2::server {

class ProtocolError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A JSON object with a string "type"; anything else throws.
nlohmann::json parseClientMessage(const std::string& text);

// Apply a "view" or "set" message to `s`, returning the Change bits. `s` is
// left untouched when a field is invalid (the message is checked on a copy).
unsigned applyView(const nlohmann::json& message, ViewerSettings& s);
unsigned applySet(const nlohmann::json& message, ViewerSettings& s, const ServerLimits& limits,
                  double valueLo, double valueHi);

// The cut plane's isocontours are a grid sampled over the plane: after a
// "set" moved the plane or gave new levels (which leaves the grid empty),
// sampled again over `volume` (the rendered one) from s.contourField, or
// from `volume` itself where there is none, keeping their colours and width.
// Without it the page would draw the old plane's lines on the new one.
void refreshContours(ViewerSettings& s, const Volume& volume);

// A mesh's "color" and "opacity" fields, where present in `fields` (a
// "load-mesh" message or a "mesh_style" setting, named by `prefix` in errors).
void styleMesh(const nlohmann::json& fields, TriangleMesh& mesh, const std::string& prefix = "");

// The centre of the volume's box and the distance from it to a corner.
void outlineBounds(const LineSet& outline, glm::dvec3& center, double& radius);

// The settings as the page shows them (the "state" message's "settings").
nlohmann::json settingsJson(const ViewerSettings& s);

}  // namespace vol2::server
