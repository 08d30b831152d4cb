#pragma once
// Piecewise-linear colour and opacity as functions of the physical value.
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace vol2 {

class TransferFunction {
 public:
  struct ColorPoint {
    double value;
    glm::vec3 rgb;
    bool operator==(const ColorPoint&) const = default;
  };
  struct OpacityPoint {
    double value;
    float alpha;
    bool operator==(const OpacityPoint&) const = default;
  };

  std::vector<ColorPoint> colors;     // sorted by value
  std::vector<OpacityPoint> opacity;  // sorted by value; alpha per unit distance

  glm::vec3 color(double v) const;  // clamped at the ends
  float alpha(double v) const;

  // Named presets over a data range [lo, hi]:
  //   grey     black to white, opacity linear from 0 at lo to 1 at hi
  //   default  opacity 0 up to 20% of the range, then linear to 1; grey 0.5 to white
  //   ct-bone, ct-soft, hot, cool-warm, dose   (see transfer_function.cpp)
  static TransferFunction preset(const std::string& name, double lo, double hi);
  static std::vector<std::string> presetNames();
  // ParaView colour-map JSON (RGBPoints, optional Points for opacity; a list of
  // maps takes the first), or our own file, which is the same format. Values
  // may be given relative to the range when "relative": true.
  static TransferFunction fromJson(const std::string& text, const std::string& sourceName,
                                   double lo, double hi);
  // A preset name or a file name.
  static TransferFunction load(const std::string& presetOrFile, double lo, double hi);
  std::string toJson() const;  // ParaView colour-map JSON
  bool operator==(const TransferFunction&) const = default;
};

}  // namespace vol2
