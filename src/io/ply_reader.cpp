// PLY (Stanford polygon files), ascii and binary of either byte order: the
// vertex positions and the faces, fan-split into triangles. Our own reader:
// every count and index is checked against the file before it is trusted,
// so a truncated or lying file is one error, never a crash or a hang.
#include "io/ply_reader.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <sstream>

namespace vol2::io {

namespace {

enum class Format { Ascii, Little, Big };

struct Property {
  std::string name;
  int size = 0;            // bytes of the value (binary)
  bool integer = false, isSigned = false;
  bool list = false;
  int countSize = 0;       // bytes of a list's count
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> properties;
};

// size, integer, signed of a PLY scalar type name
bool scalarType(const std::string& t, int& size, bool& integer, bool& isSigned) {
  static const struct { const char* name; int size; bool integer, isSigned; } types[] = {
      {"char", 1, true, true},    {"int8", 1, true, true},     {"uchar", 1, true, false},  {"uint8", 1, true, false},
      {"short", 2, true, true},   {"int16", 2, true, true},    {"ushort", 2, true, false}, {"uint16", 2, true, false},
      {"int", 4, true, true},     {"int32", 4, true, true},    {"uint", 4, true, false},   {"uint32", 4, true, false},
      {"float", 4, false, true},  {"float32", 4, false, true}, {"double", 8, false, true}, {"float64", 8, false, true}};
  for (const auto& x : types)
    if (t == x.name) return size = x.size, integer = x.integer, isSigned = x.isSigned, true;
  return false;
}

class PlyReader {
 public:
  PlyReader(const std::string& bytes, const std::string& name) : in_(bytes), name_(name) {}

  TriangleMesh read() {
    readHeader();
    TriangleMesh out;
    out.name = name_;
    for (const Element& e : elements_) {
      if (e.name == "vertex") readVertices(e, out);
      else if (e.name == "face") readFaces(e, out);
      else skip(e);
    }
    return out;
  }

 private:
  [[noreturn]] void fail(const std::string& why) const { throw InputError(name_, why); }

  void readHeader() {
    const std::size_t end = in_.find("end_header");
    if (in_.compare(0, 3, "ply") != 0) fail("not a PLY file (no 'ply' line)");
    if (end == std::string::npos || end > (1 << 20)) fail("PLY header has no end_header");
    std::istringstream header(in_.substr(0, end));
    std::string line;
    bool haveFormat = false;
    while (std::getline(header, line)) {
      std::istringstream words(line);
      std::string key;
      words >> key;
      if (key == "format") {
        std::string f;
        words >> f;
        format_ = f == "ascii" ? Format::Ascii : f == "binary_little_endian" ? Format::Little
                  : f == "binary_big_endian" ? Format::Big : (fail("unknown PLY format '" + f + "'"), Format::Ascii);
        haveFormat = true;
      } else if (key == "element") {
        Element e;
        long long count = -1;
        if (!(words >> e.name >> count) || count < 0) fail("bad PLY element line '" + line + "'");
        e.count = std::uint64_t(count);
        elements_.push_back(e);
      } else if (key == "property") {
        if (elements_.empty()) fail("PLY property before any element");
        Property p;
        std::string type;
        words >> type;
        bool okType;
        if (type == "list") {
          std::string countType, itemType;
          words >> countType >> itemType >> p.name;
          int cs = 0;
          bool ci = false, cs2 = false;
          okType = scalarType(countType, cs, ci, cs2) && ci && scalarType(itemType, p.size, p.integer, p.isSigned);
          p.list = true, p.countSize = cs;
        } else {
          words >> p.name;
          okType = scalarType(type, p.size, p.integer, p.isSigned);
        }
        if (!okType || p.name.empty()) fail("bad PLY property line '" + line + "'");
        elements_.back().properties.push_back(p);
      }
    }
    if (!haveFormat) fail("PLY header has no format line");
    at_ = in_.find('\n', end);
    if (at_ == std::string::npos) fail("PLY file ends after its header");
    ++at_;
  }

  // The next number of property `p` (binary or ascii), as a double.
  double number(const Property& p, int size) {
    if (format_ == Format::Ascii) {
      skipSpace();
      const char* begin = in_.data() + at_;
      char* stop = nullptr;
      double v = std::strtod(begin, &stop);
      if (stop == begin) fail(at_ >= in_.size() ? "PLY data ends early (truncated)" : "PLY data is not a number");
      at_ += std::size_t(stop - begin);
      return v;
    }
    // the scalar types' sizes are 1 to 8 bytes (said here, so that the
    // compiler knows the reads below stay inside b)
    if (size < 1 || size > 8) fail("PLY value of " + std::to_string(size) + " bytes");
    if (at_ + std::size_t(size) > in_.size()) fail("PLY data ends early (truncated)");
    unsigned char b[8];
    std::memcpy(b, in_.data() + at_, std::size_t(size));
    at_ += std::size_t(size);
    if ((format_ == Format::Big) == (std::endian::native == std::endian::little)) std::reverse(b, b + size);
    if (!p.integer) {
      if (size == 4) { float f; std::memcpy(&f, b, 4); return f; }
      double d; std::memcpy(&d, b, 8); return d;
    }
    std::uint64_t u = 0;
    std::memcpy(&u, b, std::size_t(size));  // little-endian host
    if (p.isSigned && size < 8 && (u >> (8 * size - 1)) & 1) return double(std::int64_t(u | (~0ull << (8 * size))));
    return double(u);
  }
  void skipSpace() {
    while (at_ < in_.size() && std::isspace(static_cast<unsigned char>(in_[at_]))) ++at_;
  }
  std::uint64_t listCount(const Property& p) {
    Property c;
    c.integer = true;
    double n = number(c, p.countSize);
    if (!(n >= 0) || n > 1e6) fail("PLY list of " + std::to_string(n) + " items");
    return std::uint64_t(n);
  }

  // A binary element's records take at least this many bytes each: checked
  // against the file before anything is sized by the count.
  void requireRoom(const Element& e) const {
    std::uint64_t least = 0;
    for (const Property& p : e.properties) least += p.list ? std::uint64_t(p.countSize) : std::uint64_t(p.size);
    std::uint64_t room = in_.size() - at_;
    if (format_ == Format::Ascii) least = 2 * e.properties.size();  // a digit and a space each
    if (least > 0 && e.count > room / least)
      fail("PLY promises " + std::to_string(e.count) + " " + e.name + " records, more than the file holds");
  }

  void readVertices(const Element& e, TriangleMesh& out) {
    requireRoom(e);
    int axis[3] = {-1, -1, -1};
    for (int i = 0; i < int(e.properties.size()); ++i)
      for (int a = 0; a < 3; ++a)
        if (!e.properties[i].list && e.properties[i].name == std::string(1, char('x' + a))) axis[a] = i;
    if (axis[0] < 0 || axis[1] < 0 || axis[2] < 0) fail("PLY vertices lack x, y or z");
    out.vertices.resize(e.count);
    for (std::uint64_t v = 0; v < e.count; ++v) {
      double xyz[3] = {0, 0, 0};
      for (int i = 0; i < int(e.properties.size()); ++i) {
        const Property& p = e.properties[i];
        if (p.list) {
          for (std::uint64_t n = listCount(p); n > 0; --n) number(p, p.size);
          continue;
        }
        double x = number(p, p.size);
        for (int a = 0; a < 3; ++a)
          if (axis[a] == i) xyz[a] = x;
      }
      out.vertices[v] = glm::vec3(float(xyz[0]), float(xyz[1]), float(xyz[2]));
    }
  }

  void readFaces(const Element& e, TriangleMesh& out) {
    requireRoom(e);
    for (std::uint64_t f = 0; f < e.count; ++f)
      for (const Property& p : e.properties) {
        if (!p.list) {
          number(p, p.size);
          continue;
        }
        const bool indices = p.name == "vertex_indices" || p.name == "vertex_index";
        std::uint64_t n = listCount(p);
        std::vector<std::uint32_t> corner;
        for (std::uint64_t i = 0; i < n; ++i) {
          double x = number(p, p.size);
          if (!indices) continue;
          if (!(x >= 0 && x < double(out.vertices.size())))
            fail("face " + std::to_string(f) + " names vertex " + std::to_string(x) + " of " +
                 std::to_string(out.vertices.size()));
          corner.push_back(std::uint32_t(x));
        }
        for (std::size_t i = 2; i < corner.size(); ++i) out.triangles.push_back({corner[0], corner[i - 1], corner[i]});
      }
  }

  void skip(const Element& e) {
    requireRoom(e);
    for (std::uint64_t r = 0; r < e.count; ++r)
      for (const Property& p : e.properties)
        for (std::uint64_t n = p.list ? listCount(p) : 1; n > 0; --n) number(p, p.size);
  }

  const std::string& in_;
  std::string name_;
  Format format_ = Format::Ascii;
  std::vector<Element> elements_;
  std::size_t at_ = 0;
};

}  // namespace

TriangleMesh readPly(const std::string& bytes, const std::string& name) { return PlyReader(bytes, name).read(); }

}  // namespace vol2::io
