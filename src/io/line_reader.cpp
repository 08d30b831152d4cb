// readLines: polylines from a text file of points (io.h), or the line
// elements (`l`) of an OBJ file. Every failure names the file, the line and
// the reason.
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "io/checks.h"
#include "vol2/io.h"

namespace vol2 {

namespace {

class LineParser {
 public:
  explicit LineParser(const std::string& path) : path_(path) {}

  [[noreturn]] void fail(const std::string& reason) const {
    throw InputError(path_, "line " + std::to_string(lineNumber_) + ": " + reason);
  }

  // The whitespace-separated fields of `line` (commas count as spaces).
  static std::vector<std::string> fields(std::string line) {
    for (char& c : line)
      if (c == ',') c = ' ';
    std::istringstream in(line);
    std::vector<std::string> out;
    for (std::string f; in >> f;) out.push_back(f);
    return out;
  }

  double number(const std::string& s) const {
    char* end = nullptr;
    errno = 0;
    double d = std::strtod(s.c_str(), &end);
    if (end == s.c_str() || *end != '\0') fail("expected a number, got '" + s + "'");
    if (!std::isfinite(d) || errno == ERANGE) fail("not a finite number: '" + s + "'");
    return d;
  }

  glm::vec3 point(const std::vector<std::string>& f, std::size_t first) const {
    if (f.size() < first + 3) fail("expected three numbers x y z, got " + std::to_string(f.size() - first));
    glm::dvec3 p(number(f[first]), number(f[first + 1]), number(f[first + 2]));
    if (!std::isfinite(float(p.x)) || !std::isfinite(float(p.y)) || !std::isfinite(float(p.z)))
      fail("coordinate too large");
    return glm::vec3(p);
  }

  // Points one a line, polylines separated by blank lines or # comments.
  void readPolylines(std::istream& in, LineSet& set) {
    bool continues = false;  // the previous line held a point of this polyline
    for (std::string line; std::getline(in, line);) {
      ++lineNumber_;
      std::vector<std::string> f = fields(line);
      if (f.empty() || f[0][0] == '#') {
        continues = false;
        continue;
      }
      if (f.size() > 3) fail("expected three numbers x y z, got " + std::to_string(f.size()));
      set.points.push_back(point(f, 0));
      const unsigned last = unsigned(set.points.size() - 1);
      if (continues) set.segments.push_back({last - 1, last});
      continues = true;
    }
  }

  // OBJ: vertices `v x y z [w]`, line elements `l i j ...` (1-based, or
  // negative counting back from the last vertex); everything else ignored.
  void readObj(std::istream& in, LineSet& set) {
    for (std::string line; std::getline(in, line);) {
      ++lineNumber_;
      std::vector<std::string> f = fields(line);
      if (f.empty()) continue;
      if (f[0] == "v") {
        set.points.push_back(point(f, 1));
      } else if (f[0] == "l") {
        if (f.size() < 3) fail("a line element needs at least two vertices");
        for (std::size_t k = 2; k < f.size(); ++k) set.segments.push_back({vertex(f[k - 1], set), vertex(f[k], set)});
      }
    }
  }

  unsigned vertex(const std::string& field, const LineSet& set) const {
    const std::string ref = field.substr(0, field.find('/'));  // v/vt: the vertex
    double d = number(ref);
    const double n = double(set.points.size());
    double index = d < 0 ? n + d : d - 1;
    if (d == 0 || d != std::floor(d) || index < 0 || index >= n)
      fail("vertex " + ref + " does not exist (" + std::to_string(set.points.size()) + " so far)");
    return unsigned(index);
  }

 private:
  std::string path_;
  int lineNumber_ = 0;
};

}  // namespace

LineSet readLines(const std::string& path) {
  io::requireFile(path);  // exists, regular, readable, not empty
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open");
  LineSet set;
  set.name = path;
  LineParser parser(path);
  const std::string lower = io::lowercase(path);
  const bool obj = lower.size() >= 4 && lower.compare(lower.size() - 4, 4, ".obj") == 0;
  if (obj) parser.readObj(in, set);
  else parser.readPolylines(in, set);
  if (in.bad()) throw InputError(path, "cannot read");
  if (set.segments.empty())
    throw InputError(path, obj ? "no line elements ('l')"
                               : "no line segments (a polyline needs two points on consecutive lines)");
  return set;
}

}  // namespace vol2
