// VTK XML ImageData (.vti): expat parses the XML; the first scalar array of
// the point data (the one PointData's Scalars attribute names, else the
// first DataArray) becomes the volume. Supported array encodings: inline
// base64 ("binary"), "ascii", and appended data (raw or base64), each either
// uncompressed or compressed by vtkZLibDataCompressor.
//
// Binary arrays start with a header of UInt32 or UInt64 words (header_type):
//   uncompressed: [number of bytes]
//   compressed:   [nblocks, block size, last block size (0 = full), compressed size of each block]
#include <expat.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "io/base64_digit.h"
#include "io/checks.h"
#include "io/convert.h"
#include "io/readers.h"

namespace vol2::io {

namespace {

struct ArrayInfo {
  bool found = false;
  std::string type, name, format;
  long long components = 1;
  std::uint64_t offset = 0;
  bool hasOffset = false;
  std::string text;  // inline content
};

struct PieceInfo {
  std::string extent;
  ArrayInfo array;
};

struct VtiState {
  std::string path;
  std::string fileType, byteOrder = "LittleEndian", headerType = "UInt32", compressor;
  bool sawVtkFile = false, sawImageData = false;
  std::string wholeExtent, origin, spacing, direction;
  std::vector<PieceInfo> pieces;
  int depth = 0;
  // where we are
  bool inPiece = false, inPointData = false, collecting = false;
  int pointDataDepth = -1;
  std::string scalarsName;
  std::string error;  // first problem seen inside a callback (callbacks must not throw)
};

const char* attr(const XML_Char** atts, const char* name) {
  for (int i = 0; atts[i]; i += 2)
    if (std::strcmp(atts[i], name) == 0) return atts[i + 1];
  return nullptr;
}

void XMLCALL onStart(void* userData, const XML_Char* el, const XML_Char** atts) {
  auto& s = *static_cast<VtiState*>(userData);
  ++s.depth;
  auto get = [&](const char* n) {
    const char* a = attr(atts, n);
    return a ? std::string(a) : std::string();
  };
  std::string e = el;
  if (e == "VTKFile") {
    s.sawVtkFile = true;
    s.fileType = get("type");
    if (attr(atts, "byte_order")) s.byteOrder = get("byte_order");
    if (attr(atts, "header_type")) s.headerType = get("header_type");
    s.compressor = get("compressor");
  } else if (e == "ImageData") {
    s.sawImageData = true;
    s.wholeExtent = get("WholeExtent");
    s.origin = get("Origin");
    s.spacing = get("Spacing");
    s.direction = get("Direction");
  } else if (e == "Piece") {
    s.inPiece = true;
    s.pieces.push_back({get("Extent"), {}});
  } else if (e == "PointData" && s.inPiece) {
    s.inPointData = true;
    s.pointDataDepth = s.depth;
    s.scalarsName = get("Scalars");
  } else if (e == "DataArray" && s.inPointData && s.depth == s.pointDataDepth + 1) {
    ArrayInfo& a = s.pieces.back().array;
    std::string name = get("Name");
    bool wanted = !a.found && (s.scalarsName.empty() || name == s.scalarsName);
    if (wanted) {
      a.found = true;
      a.type = get("type");
      a.name = name;
      a.format = get("format");
      std::string nc = get("NumberOfComponents");
      if (!nc.empty()) {
        char* end = nullptr;
        a.components = std::strtoll(nc.c_str(), &end, 10);
        if (end == nc.c_str()) a.components = -1;
      }
      std::string off = get("offset");
      if (!off.empty()) {
        char* end = nullptr;
        a.offset = std::strtoull(off.c_str(), &end, 10);
        a.hasOffset = end != off.c_str() && off[0] != '-';
        if (!a.hasOffset && s.error.empty()) s.error = "bad DataArray offset '" + off + "'";
      }
      s.collecting = true;
    }
  }
}

void XMLCALL onEnd(void* userData, const XML_Char* el) {
  auto& s = *static_cast<VtiState*>(userData);
  std::string e = el;
  if (e == "DataArray") s.collecting = false;
  else if (e == "PointData" && s.depth == s.pointDataDepth) s.inPointData = false;
  else if (e == "Piece") s.inPiece = false;
  --s.depth;
}

void XMLCALL onText(void* userData, const XML_Char* text, int len) {
  auto& s = *static_cast<VtiState*>(userData);
  if (s.collecting && len > 0) s.pieces.back().array.text.append(text, std::size_t(len));
}

std::vector<double> numbers(const std::string& path, const std::string& text, std::size_t want,
                            const char* what) {
  std::vector<double> v;
  const char* p = text.c_str();
  while (true) {
    char* end = nullptr;
    double x = std::strtod(p, &end);
    if (end == p) break;
    v.push_back(x);
    p = end;
    if (v.size() > want) break;
  }
  while (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r') ++p;
  if (v.size() != want || *p != '\0')
    throw InputError(path, std::string("bad ") + what + " '" + oneLine(text).substr(0, 60) + "' (" +
                               std::to_string(want) + " numbers expected)");
  return v;
}

// Base64 where padded groups may end mid-stream (VTK encodes the header and
// the data separately and concatenates them). Stops at '<' or the end.
std::vector<unsigned char> decodeBase64(const std::string& path, const char* p, const char* end) {
  std::vector<unsigned char> out;
  out.reserve(std::size_t(end - p) / 4 * 3 + 3);
  int quad[4];
  int n = 0, pad = 0;
  for (; p < end && *p != '<'; ++p) {
    unsigned char c = static_cast<unsigned char>(*p);
    if (c == ' ' || c == '\n' || c == '\r' || c == '\t') continue;
    if (c == '=') {
      if (n < 2) throw InputError(path, "corrupt base64 data");
      quad[n++] = 0;
      ++pad;
    } else {
      int x = base64Digit(c);
      if (x < 0 || pad) throw InputError(path, "corrupt base64 data");
      quad[n++] = x;
    }
    if (n == 4) {
      std::uint32_t w = (std::uint32_t(quad[0]) << 18) | (std::uint32_t(quad[1]) << 12) |
                        (std::uint32_t(quad[2]) << 6) | std::uint32_t(quad[3]);
      out.push_back((w >> 16) & 0xff);
      if (pad < 2) out.push_back((w >> 8) & 0xff);
      if (pad < 1) out.push_back(w & 0xff);
      n = 0;
      pad = 0;
    }
  }
  if (n != 0) throw InputError(path, "corrupt base64 data (length is not a multiple of 4)");
  return out;
}

struct Bytes {
  const unsigned char* p;
  std::size_t size;
};

// Decode one binary array (header + data) into exactly `needed` bytes.
std::vector<unsigned char> decodeBinary(const VtiState& s, Bytes in, std::uint64_t needed) {
  const std::string& path = s.path;
  std::size_t hsize = s.headerType == "UInt64" ? 8 : 4;
  bool swap = (s.byteOrder == "BigEndian") != hostIsBigEndian();
  std::size_t pos = 0;
  auto word = [&](const char* what) -> std::uint64_t {
    if (in.size - pos < hsize)
      throw InputError(path, std::string("truncated: the data array ends inside its header (") + what + ")");
    std::uint64_t x = 0;
    if (hsize == 4) {
      std::uint32_t w;
      std::memcpy(&w, in.p + pos, 4);
      if (swap) swapBytes(&w, 4, 1);
      x = w;
    } else {
      std::memcpy(&x, in.p + pos, 8);
      if (swap) swapBytes(&x, 8, 1);
    }
    pos += hsize;
    return x;
  };
  std::vector<unsigned char> out;
  if (s.compressor.empty()) {
    std::uint64_t n = word("size");
    if (n != needed)
      throw InputError(path, "data array holds " + std::to_string(n) + " bytes, the extent needs " +
                                 std::to_string(needed));
    checkHolds(path, needed, in.size - pos);
    out.assign(in.p + pos, in.p + pos + needed);
    return out;
  }
  std::uint64_t nblocks = word("block count");
  std::uint64_t blockSize = word("block size");
  std::uint64_t lastSize = word("last block size");
  if (nblocks > (in.size - pos) / hsize)
    throw InputError(path, "corrupt compressed header: " + std::to_string(nblocks) +
                               " blocks cannot fit in the data");
  std::uint64_t total = 0;
  if (nblocks > 0) {
    std::uint64_t last = lastSize ? lastSize : blockSize;
    if (blockSize == 0 || last > blockSize || blockSize > kMaxVolumeBytes ||
        nblocks - 1 > kMaxVolumeBytes / blockSize)
      throw InputError(path, "corrupt compressed header (block sizes)");
    total = (nblocks - 1) * blockSize + last;
  }
  if (total != needed)
    throw InputError(path, "data array holds " + std::to_string(total) + " bytes, the extent needs " +
                               std::to_string(needed));
  std::vector<std::uint64_t> csize(nblocks);
  std::uint64_t csum = 0;
  for (auto& c : csize) {
    c = word("compressed sizes");
    if (c > in.size) throw InputError(path, "corrupt compressed header (block size beyond the file)");
    csum += c;
  }
  if (csum > in.size - pos)
    throw InputError(path, "truncated: compressed blocks need " + std::to_string(csum) +
                               " bytes, the data holds " + std::to_string(in.size - pos));
  checkCompressedHolds(path, needed, csum);
  out.resize(needed);
  std::uint64_t o = 0;
  for (std::uint64_t b = 0; b < nblocks; ++b) {
    std::uint64_t want = (b + 1 == nblocks && lastSize) ? lastSize : blockSize;
    uLongf destLen = uLongf(want);
    int rc = uncompress(out.data() + o, &destLen, in.p + pos, uLong(csize[b]));
    if (rc != Z_OK || destLen != want)
      throw InputError(path, "corrupt zlib data in block " + std::to_string(b) + " (" +
                                 (rc == Z_OK ? std::string("wrong size") : std::string(zError(rc))) + ")");
    o += want;
    pos += csize[b];
  }
  return out;
}

}  // namespace

Volume readVti(const std::string& path) {
  requireFile(path);
  std::string buf = readWholeFile(path);

  // Appended data may be raw binary, which is not XML: parse the XML up to
  // <AppendedData> and find the data after its '_' marker ourselves.
  std::size_t appendedTag = buf.find("<AppendedData");
  std::size_t xmlLen = appendedTag == std::string::npos ? buf.size() : appendedTag;
  std::size_t appendedStart = std::string::npos;
  std::string appendedEncoding;
  if (appendedTag != std::string::npos) {
    std::size_t close = buf.find('>', appendedTag);
    if (close == std::string::npos) throw InputError(path, "bad XML: unterminated <AppendedData>");
    std::string tag = buf.substr(appendedTag, close - appendedTag);
    std::size_t enc = tag.find("encoding=");
    if (enc != std::string::npos && enc + 10 < tag.size()) {
      char q = tag[enc + 9];
      std::size_t endq = tag.find(q, enc + 10);
      if (endq != std::string::npos) appendedEncoding = tag.substr(enc + 10, endq - enc - 10);
    }
    std::size_t underscore = buf.find('_', close);
    if (underscore == std::string::npos) throw InputError(path, "bad appended data: no '_' marker");
    appendedStart = underscore + 1;
  }

  VtiState s;
  s.path = path;
  XML_Parser parser = XML_ParserCreate(nullptr);
  if (!parser) throw InputError(path, "not enough memory for the XML parser");
  XML_SetUserData(parser, &s);
  XML_SetElementHandler(parser, onStart, onEnd);
  XML_SetCharacterDataHandler(parser, onText);
  bool isFinal = appendedTag == std::string::npos;
  // XML_Parse takes an int length: feed large files in pieces.
  std::size_t done = 0;
  XML_Status status = XML_STATUS_OK;
  do {
    std::size_t chunk = std::min<std::size_t>(xmlLen - done, 1 << 28);
    bool last = done + chunk == xmlLen;
    status = XML_Parse(parser, buf.data() + done, int(chunk), last && isFinal);
    done += chunk;
  } while (status == XML_STATUS_OK && done < xmlLen);
  if (status != XML_STATUS_OK) {
    std::string why = std::string("bad XML at line ") + std::to_string(XML_GetCurrentLineNumber(parser)) +
                      ": " + XML_ErrorString(XML_GetErrorCode(parser));
    XML_ParserFree(parser);
    throw InputError(path, why);
  }
  XML_ParserFree(parser);
  if (!s.error.empty()) throw InputError(path, s.error);

  if (!s.sawVtkFile) throw InputError(path, "not a VTK XML file (no <VTKFile>)");
  if (s.fileType != "ImageData")
    throw InputError(path, "VTK XML file of type '" + s.fileType + "'; ImageData is needed");
  if (!s.sawImageData) throw InputError(path, "no <ImageData> element");
  if (s.byteOrder != "LittleEndian" && s.byteOrder != "BigEndian")
    throw InputError(path, "unknown byte_order '" + s.byteOrder + "'");
  if (s.headerType != "UInt32" && s.headerType != "UInt64")
    throw InputError(path, "unknown header_type '" + s.headerType + "'");
  if (!s.compressor.empty() && s.compressor != "vtkZLibDataCompressor")
    throw InputError(path, "unsupported compressor '" + s.compressor + "' (vtkZLibDataCompressor is supported)");
  if (s.pieces.empty()) throw InputError(path, "no <Piece> in the image data");

  auto whole = numbers(path, s.wholeExtent, 6, "WholeExtent");
  for (double x : whole)
    if (!(std::abs(x) < 1e9) || x != std::floor(x)) throw InputError(path, "bad WholeExtent");
  long long ext[6];
  for (int i = 0; i < 6; ++i) ext[i] = (long long)whole[i];
  glm::dvec3 origin(0), spacing(1);
  if (!s.origin.empty()) {
    auto o = numbers(path, s.origin, 3, "Origin");
    origin = glm::dvec3(o[0], o[1], o[2]);
  }
  if (!s.spacing.empty()) {
    auto o = numbers(path, s.spacing, 3, "Spacing");
    spacing = glm::dvec3(o[0], o[1], o[2]);
  }
  glm::dmat3 direction(1.0);
  if (!s.direction.empty()) {
    auto d = numbers(path, s.direction, 9, "Direction");
    // written row by row; column c is the world direction of index axis c
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) direction[c][r] = d[3 * r + c];
  }

  std::uint64_t nbytesUnused = checkDims(path, ext[1] - ext[0] + 1, ext[3] - ext[2] + 1,
                                         ext[5] - ext[4] + 1, 1);
  (void)nbytesUnused;
  glm::ivec3 dims{int(ext[1] - ext[0] + 1), int(ext[3] - ext[2] + 1), int(ext[5] - ext[4] + 1)};

  Volume v;
  v.source = path;
  bool allocated = false;
  std::optional<FileType> volumeFileType;
  bool swap = (s.byteOrder == "BigEndian") != hostIsBigEndian();
  for (std::size_t pi = 0; pi < s.pieces.size(); ++pi) {
    const PieceInfo& piece = s.pieces[pi];
    const ArrayInfo& a = piece.array;
    if (!a.found) {
      if (s.pieces.size() == 1) throw InputError(path, "no point data array in the image");
      continue;
    }
    auto type = fileTypeFromName(a.type);
    if (!type) throw InputError(path, "unsupported data array type '" + a.type + "'");
    if (a.components != 1) {
      if (a.components < 1) throw InputError(path, "bad NumberOfComponents");
      throw InputError(path, "has " + std::to_string(a.components) +
                                 " components; a scalar volume is needed");
    }
    if (volumeFileType && *volumeFileType != *type)
      throw InputError(path, "pieces have different voxel types");
    volumeFileType = type;
    auto pe = numbers(path, piece.extent.empty() ? s.wholeExtent : piece.extent, 6, "piece Extent");
    long long e[6];
    for (int i = 0; i < 6; ++i) {
      if (!(std::abs(pe[i]) < 1e9)) throw InputError(path, "bad piece Extent");
      e[i] = (long long)pe[i];
    }
    for (int c = 0; c < 3; ++c)
      if (e[2 * c] < ext[2 * c] || e[2 * c + 1] > ext[2 * c + 1] || e[2 * c] > e[2 * c + 1])
        throw InputError(path, "piece extent lies outside the whole extent");
    glm::ivec3 pd{int(e[1] - e[0] + 1), int(e[3] - e[2] + 1), int(e[5] - e[4] + 1)};
    std::size_t tsize = fileTypeSize(*type);
    std::uint64_t needed = checkDims(path, pd.x, pd.y, pd.z, tsize);
    std::uint64_t voxels = needed / tsize;

    Volume pieceVol;
    pieceVol.source = path;
    std::string format = a.format;
    if (format == "appended" || (format.empty() && a.hasOffset)) {
      if (appendedStart == std::string::npos) throw InputError(path, "array refers to missing AppendedData");
      if (!a.hasOffset) throw InputError(path, "appended array without an offset");
      if (appendedEncoding == "raw") {
        std::uint64_t avail = buf.size() - appendedStart;
        if (a.offset > avail) throw InputError(path, "truncated: array offset lies past the end of the file");
        Bytes in{reinterpret_cast<const unsigned char*>(buf.data()) + appendedStart + a.offset,
                 std::size_t(avail - a.offset)};
        auto raw = decodeBinary(s, in, needed);
        fillVolume(pieceVol, pd, *type, raw.data(), swap);
      } else if (appendedEncoding == "base64") {
        std::uint64_t avail = buf.size() - appendedStart;
        if (a.offset > avail) throw InputError(path, "truncated: array offset lies past the end of the file");
        const char* p = buf.data() + appendedStart + a.offset;
        auto dec = decodeBase64(path, p, buf.data() + buf.size());
        auto raw = decodeBinary(s, Bytes{dec.data(), dec.size()}, needed);
        fillVolume(pieceVol, pd, *type, raw.data(), swap);
      } else {
        throw InputError(path, "unknown AppendedData encoding '" + appendedEncoding + "'");
      }
    } else if (format == "binary") {
      checkCompressedHolds(path, needed, a.text.size());
      auto dec = decodeBase64(path, a.text.data(), a.text.data() + a.text.size());
      auto raw = decodeBinary(s, Bytes{dec.data(), dec.size()}, needed);
      fillVolume(pieceVol, pd, *type, raw.data(), swap);
    } else if (format == "ascii") {
      if (voxels > a.text.size()) throw InputError(path, truncatedReason(needed, a.text.size()));
      auto vals = numbers(path, a.text, std::size_t(voxels), "ASCII data");
      fillVolumeFromDoubles(pieceVol, pd, *type, vals.data());
    } else {
      throw InputError(path, "unknown DataArray format '" + format + "'");
    }

    if (pd == dims) {
      v = std::move(pieceVol);
      allocated = true;
      continue;
    }
    if (!allocated) {
      v = Volume::allocate(dims, volumeTypeFor(*type));
      allocated = true;
    }
    std::size_t vs = voxelTypeSize(v.type);
    for (int k = 0; k < pd.z; ++k)
      for (int j = 0; j < pd.y; ++j) {
        std::size_t dst = v.index(int(e[0] - ext[0]), int(e[2] - ext[2] + j), int(e[4] - ext[4] + k));
        std::size_t src = pieceVol.index(0, j, k);
        std::memcpy(v.data.data() + dst * vs, pieceVol.data.data() + src * vs, std::size_t(pd.x) * vs);
      }
  }
  if (!allocated) throw InputError(path, "no point data array in the image");
  v.source = path;
  v.spacing = spacing;
  v.direction = direction;
  // our index 0 is the extent's first index
  v.origin = origin + direction * (glm::dvec3(double(ext[0]), double(ext[2]), double(ext[4])) * spacing);
  // VTK allows negative spacing: fold the sign into the direction
  for (int c = 0; c < 3; ++c)
    if (v.spacing[c] < 0) {
      v.spacing[c] = -v.spacing[c];
      v.direction[c] = -v.direction[c];
    }
  checkPlacement(path, v);
  return v;
}

}  // namespace vol2::io
