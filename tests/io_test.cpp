// readVolume against the real data sets (manifest.json and the README's
// stated facts), against the raw bytes of those files, and against small
// files written by hand here in each format's documented layout.
#include <dlfcn.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "test_support.h"
#include "vol2/io.h"

namespace fs = std::filesystem;
using vol2::InputError;
using vol2::Volume;
using vol2::VoxelType;
using vol2::test::dataPath;
using vol2::test::readFile;
using vol2::test::writeFile;

namespace {


// zlib is loaded with the library; the tests borrow it through dlsym to
// decode files without our own code in the way.
template <class F>
F zlibFunction(const char* name) {
  return reinterpret_cast<F>(dlsym(RTLD_DEFAULT, name));
}

// The first `n` bytes of a gzip file, decompressed by zlib.
std::string gunzipPrefix(const std::string& path, unsigned n) {
  using Open = void* (*)(const char*, const char*);
  using Read = int (*)(void*, void*, unsigned);
  using Close = int (*)(void*);
  auto gzopen = zlibFunction<Open>("gzopen");
  auto gzread = zlibFunction<Read>("gzread");
  auto gzclose = zlibFunction<Close>("gzclose");
  if (!gzopen || !gzread || !gzclose) return {};
  void* f = gzopen(path.c_str(), "rb");
  if (!f) return {};
  std::string out(n, '\0');
  int got = gzread(f, out.data(), n);
  gzclose(f);
  out.resize(got > 0 ? std::size_t(got) : 0);
  return out;
}

template <class T>
T le(const std::string& b, std::size_t off) {
  T x;
  std::memcpy(&x, b.data() + off, sizeof(T));
  return x;
}

double relDiff(double a, double b) { return std::abs(a - b) / std::max(std::abs(b), 1e-12); }

// ---------------------------------------------------------------- manifest

struct ManifestEntry {
  std::string path, type;
  std::vector<std::string> typeAny;
  glm::ivec3 dims;
  glm::dvec3 spacing;
  double tolerance = 1e-3;
};

std::vector<ManifestEntry> manifest() {
  std::vector<ManifestEntry> out;
  std::ifstream f(dataPath("manifest.json"));
  if (!f) return out;
  auto j = nlohmann::json::parse(f);
  for (const auto& v : j.at("volumes")) {
    ManifestEntry e;
    e.path = v.at("path");
    e.type = v.at("type");
    if (v.contains("type_any")) e.typeAny = v["type_any"].get<std::vector<std::string>>();
    for (int c = 0; c < 3; ++c) {
      e.dims[c] = v.at("dims")[c];
      e.spacing[c] = v.at("spacing")[c];
    }
    if (v.contains("spacing_tolerance")) e.tolerance = v["spacing_tolerance"];
    out.push_back(e);
  }
  return out;
}

// test names show the path, not the bytes of the entry
void PrintTo(const ManifestEntry& e, std::ostream* os) { *os << e.path; }

// Suite names start with io_ so that `ctest -R io` selects them.
class io_manifest : public ::testing::TestWithParam<ManifestEntry> {};

TEST_P(io_manifest, ReadsAsStated) {
  const ManifestEntry& e = GetParam();
  Volume v = vol2::readVolume(dataPath(e.path));
  EXPECT_EQ(v.dims, e.dims);
  std::string type = vol2::voxelTypeName(v.type);
  if (e.typeAny.empty()) EXPECT_EQ(type, e.type);
  else EXPECT_NE(std::find(e.typeAny.begin(), e.typeAny.end(), type), e.typeAny.end()) << type;
  for (int c = 0; c < 3; ++c)
    EXPECT_LE(relDiff(v.spacing[c], e.spacing[c]), e.tolerance)
        << "axis " << c << ": " << v.spacing[c] << " vs " << e.spacing[c];
  EXPECT_EQ(v.data.size(), v.voxelCount() * vol2::voxelTypeSize(v.type));
  EXPECT_EQ(v.source, dataPath(e.path));
}

INSTANTIATE_TEST_SUITE_P(data, io_manifest, ::testing::ValuesIn(manifest()),
                         [](const ::testing::TestParamInfo<ManifestEntry>& info) {
                           std::string n = info.param.path;
                           for (char& c : n)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return n;
                         });

TEST(io_manifest, IsNotEmpty) { EXPECT_EQ(manifest().size(), 10u); }

// -------------------------------------------- value ranges from the README

void expectStoredRange(const std::string& rel, double lo, double hi, double tol = 0) {
  Volume v = vol2::readVolume(dataPath(rel));
  auto r = v.storedRange();
  EXPECT_NEAR(r[0], lo, tol) << rel;
  EXPECT_NEAR(r[1], hi, tol) << rel;
}

TEST(io_data_ranges, AsTheReadmeStates) {
  expectStoredRange("ct_chest_lidc2/LIDC2.nrrd", 0, 255);
  expectStoredRange("ct_head_headsq/headsq.nrrd", 0, 3926);
  expectStoredRange("rt_eclipse_prostate_phantom/EclipseProstate_Dose.nrrd", 0, 47.08, 0.01);
  expectStoredRange("us_spine_phantom/SpinePhantomFreehandReconstructed.mha", 0, 251);
  expectStoredRange("scivis_neghip/neghip.slc", 0, 255);
  expectStoredRange("scivis_ironprot/ironProt.vtk", 0, 255);
  expectStoredRange("scivis_hydrogen/hydrogen.vti", 0, 1, 1e-6);
  expectStoredRange("mr_head_metaimage/HeadMRVolume.mhd", 0, 255);
  expectStoredRange("mr_forearm_dicom/data", 0, 346);
}

TEST(io_data_ranges, DoseHasTheStatedNumberOfPositiveVoxels) {
  Volume v = vol2::readVolume(dataPath("rt_eclipse_prostate_phantom/EclipseProstate_Dose.nrrd"));
  ASSERT_EQ(v.type, VoxelType::Float32);
  ASSERT_EQ(v.voxelCount(), 1076032u);
  std::size_t positive = 0;
  for (std::size_t i = 0; i < v.voxelCount(); ++i) positive += v.voxels<float>()[i] > 0;
  EXPECT_EQ(positive, 734793u);
}

TEST(io_data_placement, DoseOriginIsLps) {
  Volume v = vol2::readVolume(dataPath("rt_eclipse_prostate_phantom/EclipseProstate_Dose.nrrd"));
  EXPECT_NEAR(v.origin.x, -162.83, 0.01);
  EXPECT_NEAR(v.origin.y, -105.02, 0.01);
  EXPECT_NEAR(v.origin.z, -122.50, 0.01);
}

TEST(io_data_placement, SpineOffset) {
  Volume v = vol2::readVolume(dataPath("us_spine_phantom/SpinePhantomFreehandReconstructed.mha"));
  EXPECT_NEAR(v.origin.x, -74.52, 0.01);
  EXPECT_NEAR(v.origin.y, 165.57, 0.01);
  EXPECT_NEAR(v.origin.z, 29.07, 0.01);
}

TEST(io_data_placement, HeadsqIsRotated30DegreesAboutZ) {
  Volume v = vol2::readVolume(dataPath("ct_head_headsq/headsq.nrrd"));
  const double c = std::cos(M_PI / 6), s = std::sin(M_PI / 6);
  glm::dmat3 expected(glm::dvec3(c, s, 0), glm::dvec3(-s, c, 0), glm::dvec3(0, 0, 1));
  for (int col = 0; col < 3; ++col)
    for (int row = 0; row < 3; ++row)
      EXPECT_NEAR(v.direction[col][row], expected[col][row], 1e-4) << "column " << col << " row " << row;
  EXPECT_NEAR(v.spacing.x, 3.2, 1e-3);
  EXPECT_NEAR(v.spacing.z, 1.5, 1e-9);
}

// --------------------------------------------------------- sheared NIfTI

TEST(io_data_placement, ShearedNiftiKeepsItsSformInLps) {
  const std::string path = dataPath("ct_head_gantry_tilt/shear.nii.gz");
  std::string h = gunzipPrefix(path, 352);
  if (h.size() < 348) GTEST_SKIP() << "zlib not reachable through dlsym";
  ASSERT_EQ(le<std::int32_t>(h, 0), 348);
  ASSERT_GT(le<std::int16_t>(h, 254), 0);  // sform_code
  float srow[3][4];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) srow[r][c] = le<float>(h, 280 + 16 * r + 4 * c);
  EXPECT_NEAR(srow[2][1], 0.153, 1e-3);  // the README's y/z shear term

  Volume v = vol2::readVolume(path);
  EXPECT_EQ(v.type, VoxelType::UInt8);  // stored type kept
  glm::dmat4 m = v.indexToWorld();
  const double flip[3] = {-1, -1, 1};  // RAS -> LPS
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c)
      EXPECT_NEAR(m[c][r], flip[r] * srow[r][c], 1e-4) << "row " << r << " column " << c;

  EXPECT_NEAR(v.valueScale, le<float>(h, 112), 1e-6);
  EXPECT_NEAR(v.valueScale, 7.1098, 1e-4);
  EXPECT_DOUBLE_EQ(v.valueOffset, -1024);
  auto stored = v.storedRange();
  EXPECT_EQ(stored[0], 0);
  EXPECT_EQ(stored[1], 255);
  auto physical = v.range();
  EXPECT_NEAR(physical[0], -1024, 0.5);
  EXPECT_NEAR(physical[1], 789, 0.5);
}

// ----------------------------------------------------------- DICOM series

// ImagePositionPatient (0020,0032) of an explicit-VR little-endian file.
glm::dvec3 imagePosition(const std::string& file) {
  const char tag[4] = {0x20, 0x00, 0x32, 0x00};
  std::size_t i = file.find(std::string(tag, 4), 132);
  if (i == std::string::npos || file.compare(i + 4, 2, "DS") != 0) return glm::dvec3(NAN);
  std::uint16_t n = le<std::uint16_t>(file, i + 6);
  std::string s = file.substr(i + 8, n);
  glm::dvec3 p;
  if (std::sscanf(s.c_str(), "%lf\\%lf\\%lf", &p.x, &p.y, &p.z) != 3) return glm::dvec3(NAN);
  return p;
}

TEST(io_dicom, SlicesFollowTheirPositions) {
  Volume v = vol2::readVolume(dataPath("mr_forearm_dicom/data"));
  ASSERT_EQ(v.dims, glm::ivec3(512, 512, 3));
  ASSERT_EQ(v.type, VoxelType::UInt16);
  EXPECT_NEAR(v.spacing.z, 12, 1e-6);
  glm::dmat4 m = v.indexToWorld();
  std::set<int> matched;
  for (const char* name : {"1-1.dcm", "1-2.dcm", "1-3.dcm"}) {
    std::string file = readFile(dataPath(std::string("mr_forearm_dicom/data/") + name));
    glm::dvec3 pos = imagePosition(file);
    ASSERT_FALSE(std::isnan(pos.z)) << name;
    // the slice whose world position is this file's position...
    int k = -1;
    for (int s = 0; s < 3; ++s) {
      glm::dvec3 w(m * glm::dvec4(0, 0, s, 1));
      if (glm::length(w - pos) < 1e-3) k = s;
    }
    ASSERT_GE(k, 0) << name << " at z=" << pos.z << " is not a slice of the volume";
    matched.insert(k);
    // ...holds this file's pixels (uncompressed: the last 512*512*2 bytes)
    const std::size_t n = 512 * 512;
    ASSERT_GE(file.size(), n * 2);
    const char* px = file.data() + file.size() - n * 2;
    std::size_t mismatches = 0;
    for (std::size_t i = 0; i < n; ++i) {
      std::uint16_t want;
      std::memcpy(&want, px + 2 * i, 2);
      mismatches += v.voxels<std::uint16_t>()[std::size_t(k) * n + i] != want;
    }
    EXPECT_EQ(mismatches, 0u) << name;
  }
  EXPECT_EQ(matched.size(), 3u);
  // positions 12, 0, -12 along z: the world z of the three slices
  std::set<long> zs;
  for (int s = 0; s < 3; ++s) zs.insert(std::lround(glm::dvec3(m * glm::dvec4(0, 0, s, 1)).z));
  EXPECT_EQ(zs, (std::set<long>{-12, 0, 12}));
}

// ------------------------------------------------- files written by hand

constexpr int NX = 5, NY = 4, NZ = 3;
std::int16_t f16(int i, int j, int k) { return std::int16_t(1000 * k + 100 * j + 7 * i - 1500); }
std::uint8_t f8(int i, int j, int k) { return std::uint8_t((i * 37 + j * 11 + k * 5 + 3) & 0xff); }

template <class T>
std::string bytesOf(T x, bool big) {
  std::string b(sizeof(T), '\0');
  std::memcpy(b.data(), &x, sizeof(T));
  if (big) std::reverse(b.begin(), b.end());
  return b;
}

std::string int16Voxels(bool big) {
  std::string s;
  for (int k = 0; k < NZ; ++k)
    for (int j = 0; j < NY; ++j)
      for (int i = 0; i < NX; ++i) s += bytesOf(f16(i, j, k), big);
  return s;
}

void expectInt16Analytic(const Volume& v) {
  ASSERT_EQ(v.dims, glm::ivec3(NX, NY, NZ));
  ASSERT_EQ(v.type, VoxelType::Int16);
  std::size_t bad = 0;
  for (int k = 0; k < NZ; ++k)
    for (int j = 0; j < NY; ++j)
      for (int i = 0; i < NX; ++i) bad += v.voxels<std::int16_t>()[v.index(i, j, k)] != f16(i, j, k);
  EXPECT_EQ(bad, 0u);
}

void expectNear(glm::dvec3 a, glm::dvec3 b, double tol = 1e-9) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

// Index axis 0 points along +y, axis 1 along -x: 90 degrees about z.
const glm::dmat3 kRot90(glm::dvec3(0, 1, 0), glm::dvec3(-1, 0, 0), glm::dvec3(0, 0, 1));
const glm::dvec3 kSpacing(0.5, 0.75, 2.0);
const glm::dvec3 kOrigin(-10, 20.5, 3.25);

void expectPlacement(const Volume& v, const glm::dmat3& dir = kRot90, glm::dvec3 origin = kOrigin) {
  expectNear(v.spacing, kSpacing);
  expectNear(v.origin, origin);
  for (int c = 0; c < 3; ++c) expectNear(v.direction[c], dir[c]);
}

class io_handwritten : public vol2::test::ScratchFolderTest {};

TEST_F(io_handwritten, RawLittleAndBigEndian) {
  vol2::ReadOptions o;
  o.raw = vol2::RawLayout{glm::ivec3(NX, NY, NZ), VoxelType::Int16, kSpacing, false, 0};
  writeFile(at("le.raw"), int16Voxels(false));
  Volume v = vol2::readVolume(at("le.raw"), o);
  expectInt16Analytic(v);
  expectNear(v.spacing, kSpacing);

  o.raw->bigEndian = true;
  o.raw->headerBytes = 17;
  writeFile(at("be.dat"), std::string(17, 'h') + int16Voxels(true));
  expectInt16Analytic(vol2::readVolume(at("be.dat"), o));
}

TEST_F(io_handwritten, RawFloat) {
  std::string s;
  for (int n = 0; n < 24; ++n) s += bytesOf(float(n) * 0.25f - 1.0f, false);
  writeFile(at("f.raw"), s);
  vol2::ReadOptions o;
  o.raw = vol2::RawLayout{glm::ivec3(2, 3, 4), VoxelType::Float32, glm::dvec3(1), false, 0};
  Volume v = vol2::readVolume(at("f.raw"), o);
  ASSERT_EQ(v.type, VoxelType::Float32);
  for (int n = 0; n < 24; ++n) EXPECT_EQ(v.voxels<float>()[n], float(n) * 0.25f - 1.0f);
}

std::string nrrdHeader(const std::string& type, const std::string& space, const std::string& encoding,
                       const std::string& extra = "") {
  std::ostringstream h;
  h << "NRRD0004\n# written by hand\ntype: " << type << "\ndimension: 3\n";
  if (!space.empty()) h << "space: " << space << "\n";
  h << "sizes: " << NX << " " << NY << " " << NZ << "\n";
  // columns of kRot90 scaled by the spacing
  h << "space directions: (0,0.5,0) (-0.75,0,0) (0,0,2)\n";
  h << "space origin: (-10,20.5,3.25)\nkinds: domain domain domain\nendian: " << "little" << "\n";
  h << "encoding: " << encoding << "\n" << extra;
  return h.str();
}

TEST_F(io_handwritten, NrrdAttachedRaw) {
  writeFile(at("a.nrrd"), nrrdHeader("short", "left-posterior-superior", "raw") + "\n" + int16Voxels(false));
  Volume v = vol2::readVolume(at("a.nrrd"));
  expectInt16Analytic(v);
  expectPlacement(v);
}

TEST_F(io_handwritten, NrrdRasBecomesLps) {
  writeFile(at("ras.nrrd"), nrrdHeader("short", "right-anterior-superior", "raw") + "\n" + int16Voxels(false));
  Volume v = vol2::readVolume(at("ras.nrrd"));
  expectInt16Analytic(v);
  glm::dmat3 lps = kRot90;
  for (int c = 0; c < 3; ++c) lps[c] = glm::dvec3(-lps[c].x, -lps[c].y, lps[c].z);
  expectPlacement(v, lps, glm::dvec3(10, -20.5, 3.25));
}

TEST_F(io_handwritten, NrrdDetachedHeader) {
  writeFile(at("d.raw"), int16Voxels(false));
  writeFile(at("d.nhdr"), nrrdHeader("short", "left-posterior-superior", "raw", "data file: d.raw\n"));
  Volume v = vol2::readVolume(at("d.nhdr"));
  expectInt16Analytic(v);
  expectPlacement(v);
}

TEST_F(io_handwritten, NrrdAscii) {
  std::ostringstream text;
  for (int k = 0; k < NZ; ++k)
    for (int j = 0; j < NY; ++j)
      for (int i = 0; i < NX; ++i) text << f16(i, j, k) << (i + 1 == NX ? "\n" : " ");
  writeFile(at("t.nrrd"), nrrdHeader("short", "left-posterior-superior", "ascii") + "\n" + text.str());
  expectInt16Analytic(vol2::readVolume(at("t.nrrd")));
}

TEST_F(io_handwritten, NrrdTypesWiden) {
  // signed char -> int16, double -> float32, int -> float32
  std::string i8, f64, i32;
  for (int n = 0; n < NX * NY * NZ; ++n) {
    i8 += char(std::int8_t(n * 4 - 120));
    f64 += bytesOf(double(n) * 0.5 - 3.0, false);
    i32 += bytesOf(std::int32_t(n * 100000 - 70000), false);
  }
  writeFile(at("i8.nrrd"), nrrdHeader("signed char", "left-posterior-superior", "raw") + "\n" + i8);
  writeFile(at("f64.nrrd"), nrrdHeader("double", "left-posterior-superior", "raw") + "\n" + f64);
  writeFile(at("i32.nrrd"), nrrdHeader("int", "left-posterior-superior", "raw") + "\n" + i32);
  Volume a = vol2::readVolume(at("i8.nrrd"));
  Volume b = vol2::readVolume(at("f64.nrrd"));
  Volume c = vol2::readVolume(at("i32.nrrd"));
  ASSERT_EQ(a.type, VoxelType::Int16);
  ASSERT_EQ(b.type, VoxelType::Float32);
  ASSERT_EQ(c.type, VoxelType::Float32);
  for (int n = 0; n < NX * NY * NZ; ++n) {
    EXPECT_EQ(a.voxels<std::int16_t>()[n], n * 4 - 120);
    EXPECT_EQ(b.voxels<float>()[n], float(n * 0.5 - 3.0));
    EXPECT_EQ(c.voxels<float>()[n], float(n * 100000 - 70000));
  }
}

std::string metaHeader(const std::string& dataFile) {
  // TransformMatrix lists the direction of each index axis in turn
  return "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
         "CompressedData = False\nTransformMatrix = 0 1 0 -1 0 0 0 0 1\n"
         "Offset = -10 20.5 3.25\nElementSpacing = 0.5 0.75 2\nDimSize = 5 4 3\n"
         "ElementType = MET_SHORT\nElementDataFile = " +
         dataFile + "\n";
}

TEST_F(io_handwritten, MetaImageLocalAndDetached) {
  writeFile(at("m.mha"), metaHeader("LOCAL") + int16Voxels(false));
  Volume a = vol2::readVolume(at("m.mha"));
  expectInt16Analytic(a);
  expectPlacement(a);

  writeFile(at("m.zraw"), int16Voxels(false));
  writeFile(at("m.mhd"), metaHeader("m.zraw"));
  Volume b = vol2::readVolume(at("m.mhd"));
  expectInt16Analytic(b);
  expectPlacement(b);
}

TEST_F(io_handwritten, VtkLegacyBinaryBigEndian) {
  std::string s = "# vtk DataFile Version 3.0\nhand written\nBINARY\nDATASET STRUCTURED_POINTS\n"
                  "DIMENSIONS 5 4 3\nSPACING 0.5 0.75 2\nORIGIN -10 20.5 3.25\nPOINT_DATA 60\n"
                  "SCALARS values short 1\nLOOKUP_TABLE default\n" +
                  int16Voxels(true);
  writeFile(at("l.vtk"), s);
  Volume v = vol2::readVolume(at("l.vtk"));
  expectInt16Analytic(v);
  expectPlacement(v, glm::dmat3(1.0));
}

std::string base64(const std::string& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    std::uint32_t w = (std::uint8_t(in[i]) << 16) | (std::uint8_t(in[i + 1]) << 8) | std::uint8_t(in[i + 2]);
    for (int s = 18; s >= 0; s -= 6) out += t[(w >> s) & 63];
  }
  if (i + 1 == in.size()) {
    std::uint32_t w = std::uint8_t(in[i]) << 16;
    out += t[(w >> 18) & 63];
    out += t[(w >> 12) & 63];
    out += "==";
  } else if (i + 2 == in.size()) {
    std::uint32_t w = (std::uint8_t(in[i]) << 16) | (std::uint8_t(in[i + 1]) << 8);
    out += t[(w >> 18) & 63];
    out += t[(w >> 12) & 63];
    out += t[(w >> 6) & 63];
    out += '=';
  }
  return out;
}

// ImageData with WholeExtent starting at (2,0,1): index 0 of the volume is
// extent index 2, so its world position is Origin + D * (2,0,1) * spacing.
std::string vtiOpen(const std::string& byteOrder, const std::string& headerType,
                    const std::string& compressor = "") {
  return "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"" + byteOrder +
         "\" header_type=\"" + headerType + "\"" +
         (compressor.empty() ? "" : " compressor=\"" + compressor + "\"") +
         ">\n <ImageData WholeExtent=\"2 6 0 3 1 3\" Origin=\"-10 20.5 3.25\" Spacing=\"0.5 0.75 2\""
         " Direction=\"0 -1 0 1 0 0 0 0 1\">\n  <Piece Extent=\"2 6 0 3 1 3\">\n"
         "   <PointData Scalars=\"values\">\n";
}

glm::dvec3 vtiFirstVoxel() { return kOrigin + kRot90 * (glm::dvec3(2, 0, 1) * kSpacing); }

TEST_F(io_handwritten, VtiInlineBinaryBigEndianUInt64Header) {
  std::string data = int16Voxels(true);
  std::string payload = bytesOf(std::uint64_t(data.size()), true) + data;
  std::string s = vtiOpen("BigEndian", "UInt64") +
                  "    <DataArray type=\"Float32\" Name=\"other\" format=\"ascii\">1 2</DataArray>\n"
                  "    <DataArray type=\"Int16\" Name=\"values\" format=\"binary\">\n      " +
                  base64(payload) + "\n    </DataArray>\n   </PointData>\n  </Piece>\n </ImageData>\n</VTKFile>\n";
  writeFile(at("b.vti"), s);
  Volume v = vol2::readVolume(at("b.vti"));
  expectInt16Analytic(v);
  expectPlacement(v, kRot90, vtiFirstVoxel());
}

TEST_F(io_handwritten, VtiAppendedRaw) {
  std::string data = int16Voxels(false);
  std::string s = vtiOpen("LittleEndian", "UInt32") +
                  "    <DataArray type=\"Int16\" Name=\"values\" format=\"appended\" offset=\"0\"/>\n"
                  "   </PointData>\n  </Piece>\n </ImageData>\n <AppendedData encoding=\"raw\">\n   _" +
                  bytesOf(std::uint32_t(data.size()), false) + data + "\n </AppendedData>\n</VTKFile>\n";
  writeFile(at("r.vti"), s);
  Volume v = vol2::readVolume(at("r.vti"));
  expectInt16Analytic(v);
  expectPlacement(v, kRot90, vtiFirstVoxel());
}

TEST_F(io_handwritten, VtiAppendedBase64SecondArray) {
  std::string data = int16Voxels(false);
  std::string first = base64(bytesOf(std::uint32_t(8), false) + std::string(8, 'z'));
  std::string second = base64(bytesOf(std::uint32_t(data.size()), false)) + base64(data);
  std::string s = vtiOpen("LittleEndian", "UInt32") +
                  "    <DataArray type=\"Float32\" Name=\"other\" format=\"appended\" offset=\"0\"/>\n"
                  "    <DataArray type=\"Int16\" Name=\"values\" format=\"appended\" offset=\"" +
                  std::to_string(first.size()) +
                  "\"/>\n   </PointData>\n  </Piece>\n </ImageData>\n <AppendedData encoding=\"base64\">\n   _" +
                  first + second + "\n </AppendedData>\n</VTKFile>\n";
  writeFile(at("b64.vti"), s);
  Volume v = vol2::readVolume(at("b64.vti"));
  expectInt16Analytic(v);
  expectPlacement(v, kRot90, vtiFirstVoxel());
}

TEST_F(io_handwritten, VtiAscii) {
  std::ostringstream text;
  for (int k = 0; k < NZ; ++k)
    for (int j = 0; j < NY; ++j)
      for (int i = 0; i < NX; ++i) text << f16(i, j, k) << " ";
  std::string s = vtiOpen("LittleEndian", "UInt32") + "    <DataArray type=\"Int16\" Name=\"values\" format=\"ascii\">" +
                  text.str() + "</DataArray>\n   </PointData>\n  </Piece>\n </ImageData>\n</VTKFile>\n";
  writeFile(at("a.vti"), s);
  expectInt16Analytic(vol2::readVolume(at("a.vti")));
}

TEST_F(io_handwritten, VtiZlibInTwoBlocks) {
  using Compress = int (*)(unsigned char*, unsigned long*, const unsigned char*, unsigned long);
  auto compress = zlibFunction<Compress>("compress");
  if (!compress) GTEST_SKIP() << "zlib not reachable through dlsym";
  std::string data = int16Voxels(false);  // 120 bytes: blocks of 64 and 56
  std::string blocks[2] = {data.substr(0, 64), data.substr(64)};
  std::string compressed[2];
  for (int b = 0; b < 2; ++b) {
    unsigned long n = 256;
    std::string out(n, '\0');
    ASSERT_EQ(compress(reinterpret_cast<unsigned char*>(out.data()), &n,
                       reinterpret_cast<const unsigned char*>(blocks[b].data()), blocks[b].size()),
              0);
    compressed[b] = out.substr(0, n);
  }
  std::string header = bytesOf(std::uint32_t(2), false) + bytesOf(std::uint32_t(64), false) +
                       bytesOf(std::uint32_t(56), false) + bytesOf(std::uint32_t(compressed[0].size()), false) +
                       bytesOf(std::uint32_t(compressed[1].size()), false);
  // as VTK writes it: header and blocks encoded separately
  std::string s = vtiOpen("LittleEndian", "UInt32", "vtkZLibDataCompressor") +
                  "    <DataArray type=\"Int16\" Name=\"values\" format=\"binary\">" + base64(header) +
                  base64(compressed[0] + compressed[1]) +
                  "</DataArray>\n   </PointData>\n  </Piece>\n </ImageData>\n</VTKFile>\n";
  writeFile(at("z.vti"), s);
  Volume v = vol2::readVolume(at("z.vti"));
  expectInt16Analytic(v);
}

// SLC with run-length coded slices: literal runs (0x80 | n) and repeats.
TEST_F(io_handwritten, SlcRunLength) {
  std::string s = "11111\n5 4 3 8\n0.5 0.75 2\n0 0 0 1\n2 2 X" + std::string(12, '\x7f');
  for (int k = 0; k < NZ; ++k) {
    std::string slice;
    for (int j = 0; j < NY; ++j)
      for (int i = 0; i < NX; ++i) slice += char(f8(i, j, k));
    // first 3 bytes as a literal run, then each remaining byte as a repeat of 1
    std::string code = std::string(1, char(0x80 | 3)) + slice.substr(0, 3);
    for (std::size_t n = 3; n < slice.size(); ++n) code += std::string(1, char(1)) + slice[n];
    code += '\0';
    s += std::to_string(code.size()) + " X" + code;
  }
  writeFile(at("r.slc"), s);
  Volume v = vol2::readVolume(at("r.slc"));
  ASSERT_EQ(v.dims, glm::ivec3(NX, NY, NZ));
  ASSERT_EQ(v.type, VoxelType::UInt8);
  expectNear(v.spacing, kSpacing);
  for (int k = 0; k < NZ; ++k)
    for (int j = 0; j < NY; ++j)
      for (int i = 0; i < NX; ++i) EXPECT_EQ(v.voxels<std::uint8_t>()[v.index(i, j, k)], f8(i, j, k));
}

TEST_F(io_handwritten, SlcUncompressedRepeatRun) {
  std::string s = "11111\n5 4 3 8\n1 1 1\n0 0 0 0\n0 0 X";
  for (int k = 0; k < NZ; ++k)
    for (int j = 0; j < NY; ++j)
      for (int i = 0; i < NX; ++i) s += char(f8(i, j, k));
  writeFile(at("u.slc"), s);
  Volume v = vol2::readVolume(at("u.slc"));
  for (int k = 0; k < NZ; ++k)
    for (int j = 0; j < NY; ++j)
      for (int i = 0; i < NX; ++i) EXPECT_EQ(v.voxels<std::uint8_t>()[v.index(i, j, k)], f8(i, j, k));
}

// A NIfTI-1 single file (.nii), header fields at their standard offsets.
std::string niftiFile(bool big, short sformCode, short qformCode, float slope, float inter,
                      const float srow[3][4]) {
  std::string h(352, '\0');
  auto put = [&](std::size_t off, const std::string& b) { h.replace(off, b.size(), b); };
  put(0, bytesOf(std::int32_t(348), big));
  const short dim[8] = {3, NX, NY, NZ, 1, 1, 1, 1};
  for (int d = 0; d < 8; ++d) put(40 + 2 * d, bytesOf(std::int16_t(dim[d]), big));
  put(70, bytesOf(std::int16_t(4), big));   // DT_INT16
  put(72, bytesOf(std::int16_t(16), big));  // bitpix
  const float pixdim[8] = {1, 0.5f, 0.75f, 2, 1, 1, 1, 1};
  for (int d = 0; d < 8; ++d) put(76 + 4 * d, bytesOf(pixdim[d], big));
  put(108, bytesOf(352.0f, big));  // vox_offset
  put(112, bytesOf(slope, big));
  put(116, bytesOf(inter, big));
  put(252, bytesOf(std::int16_t(qformCode), big));
  put(254, bytesOf(std::int16_t(sformCode), big));
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) put(280 + 16 * r + 4 * c, bytesOf(srow[r][c], big));
  put(344, std::string("n+1\0", 4));
  return h + int16Voxels(big);
}

// sform (RAS): index axis 0 along +y, axis 1 along -x, at (-10, 20.5, 3.25)
const float kSrow[3][4] = {{0, -0.75f, 0, -10}, {0.5f, 0, 0, 20.5f}, {0, 0, 2, 3.25f}};

TEST_F(io_handwritten, NiftiSformToLpsWithScaling) {
  for (bool big : {false, true}) {
    SCOPED_TRACE(big ? "big-endian" : "little-endian");
    std::string name = big ? "be.nii" : "le.nii";
    writeFile(at(name), niftiFile(big, 2, 0, 2.0f, -5.0f, kSrow));
    Volume v = vol2::readVolume(at(name));
    expectInt16Analytic(v);
    // LPS: x and y of every column and of the origin change sign
    glm::dmat3 lps(glm::dvec3(0, -1, 0), glm::dvec3(1, 0, 0), glm::dvec3(0, 0, 1));
    expectPlacement(v, lps, glm::dvec3(10, -20.5, 3.25));
    EXPECT_DOUBLE_EQ(v.valueScale, 2.0);
    EXPECT_DOUBLE_EQ(v.valueOffset, -5.0);
  }
}

TEST_F(io_handwritten, NiftiWithoutTransformUsesPixdim) {
  writeFile(at("p.nii"), niftiFile(false, 0, 0, 0.0f, 0.0f, kSrow));
  Volume v = vol2::readVolume(at("p.nii"));
  expectInt16Analytic(v);
  expectNear(v.spacing, kSpacing);
  EXPECT_DOUBLE_EQ(v.valueScale, 1.0);  // slope 0: no scaling
  EXPECT_DOUBLE_EQ(v.valueOffset, 0.0);
  // pixdim in RAS; in LPS the x and y axes point the other way
  expectNear(v.direction[0], glm::dvec3(-1, 0, 0));
  expectNear(v.direction[1], glm::dvec3(0, -1, 0));
  expectNear(v.direction[2], glm::dvec3(0, 0, 1));
}

// --------------------------------------------------------------- writePng

std::uint32_t crc32(const std::string& s) {
  std::uint32_t c = 0xffffffffu;
  for (unsigned char b : s) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
  }
  return c ^ 0xffffffffu;
}

std::uint32_t be32(const std::string& s, std::size_t off) {
  return (std::uint32_t(std::uint8_t(s[off])) << 24) | (std::uint32_t(std::uint8_t(s[off + 1])) << 16) |
         (std::uint32_t(std::uint8_t(s[off + 2])) << 8) | std::uint32_t(std::uint8_t(s[off + 3]));
}

// A small PNG decoder (8-bit RGB, no interlace), zlib through dlsym.
bool decodePng(const std::string& png, int& w, int& h, std::vector<std::uint8_t>& rgb) {
  using Uncompress = int (*)(unsigned char*, unsigned long*, const unsigned char*, unsigned long);
  auto uncompress = zlibFunction<Uncompress>("uncompress");
  if (!uncompress || png.size() < 8 || png.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0) return false;
  std::string idat;
  std::size_t p = 8;
  bool ended = false;
  while (p + 12 <= png.size()) {
    std::uint32_t len = be32(png, p);
    std::string type = png.substr(p + 4, 4);
    if (p + 12 + len > png.size()) return false;
    std::string body = png.substr(p + 8, len);
    if (crc32(type + body) != be32(png, p + 8 + len)) return false;
    if (type == "IHDR") {
      w = int(be32(body, 0));
      h = int(be32(body, 4));
      if (body[8] != 8 || body[9] != 2 || body[12] != 0) return false;  // 8-bit RGB, not interlaced
    } else if (type == "IDAT") {
      idat += body;
    } else if (type == "IEND") {
      ended = true;
    }
    p += 12 + len;
  }
  if (!ended || w <= 0 || h <= 0) return false;
  std::size_t stride = std::size_t(w) * 3;
  std::vector<std::uint8_t> raw((stride + 1) * h);
  unsigned long n = raw.size();
  if (uncompress(raw.data(), &n, reinterpret_cast<const unsigned char*>(idat.data()), idat.size()) != 0 ||
      n != raw.size())
    return false;
  rgb.assign(stride * h, 0);
  for (int y = 0; y < h; ++y) {
    std::uint8_t filter = raw[y * (stride + 1)];
    const std::uint8_t* in = &raw[y * (stride + 1) + 1];
    std::uint8_t* out = &rgb[y * stride];
    const std::uint8_t* up = y ? &rgb[(y - 1) * stride] : nullptr;
    for (std::size_t x = 0; x < stride; ++x) {
      int a = x >= 3 ? out[x - 3] : 0, b = up ? up[x] : 0, c = (up && x >= 3) ? up[x - 3] : 0;
      int pred = 0;
      switch (filter) {
        case 0: pred = 0; break;
        case 1: pred = a; break;
        case 2: pred = b; break;
        case 3: pred = (a + b) / 2; break;
        case 4: {
          int pp = a + b - c, pa = std::abs(pp - a), pb = std::abs(pp - b), pc = std::abs(pp - c);
          pred = (pa <= pb && pa <= pc) ? a : (pb <= pc ? b : c);
          break;
        }
        default: return false;
      }
      out[x] = std::uint8_t(in[x] + pred);
    }
  }
  return true;
}

TEST(io_write_png, WritesRgbOverBlack) {
  std::string dir = vol2::test::tempDir("io-png-" + std::to_string(::getpid()));
  vol2::Image img(3, 2);
  // premultiplied RGBA: over black the colour is rgb itself, clamped to [0,1]
  img.at(0, 0) = glm::vec4(1, 0, 0, 1);
  img.at(1, 0) = glm::vec4(0, 0.5f, 0, 0.5f);
  img.at(2, 0) = glm::vec4(0.25f, 0.25f, 0.25f, 0.25f);
  img.at(0, 1) = glm::vec4(0, 0, 0, 0);
  img.at(1, 1) = glm::vec4(1.7f, -0.3f, 1, 1);
  img.at(2, 1) = glm::vec4(0.12f, 0.87f, 0.61f, 1);
  std::string path = dir + "/out.png";
  vol2::writePng(img, path);
  int w = 0, h = 0;
  std::vector<std::uint8_t> rgb;
  ASSERT_TRUE(decodePng(readFile(path), w, h, rgb)) << "not a valid 8-bit RGB PNG";
  ASSERT_EQ(w, 3);
  ASSERT_EQ(h, 2);
  const std::vector<std::uint8_t> expected = {255, 0, 0, 0, 128, 0, 64, 64, 64,
                                              0, 0, 0, 255, 0, 255, 31, 222, 156};
  EXPECT_EQ(rgb, expected);
}

TEST(io_write_png, UnwritablePathIsAnInputError) {
  vol2::Image img(2, 2);
  EXPECT_THROW(vol2::writePng(img, "/nonexistent-folder/x.png"), InputError);
  EXPECT_THROW(vol2::writePng(vol2::Image(), vol2::test::tempDir("io-png2-" + std::to_string(::getpid())) + "/empty.png"), InputError);
}

TEST(io_supported_formats, NamesEveryExtension) {
  std::string s = vol2::supportedFormats();
  for (const char* ext : {".nrrd", ".nhdr", ".nii", ".nii.gz", ".mhd", ".mha", ".vtk", ".vti", ".slc", ".raw", "DICOM"})
    EXPECT_NE(s.find(ext), std::string::npos) << ext;
}

}  // namespace

namespace {

using vol2::readVolume;
using vol2::readVolumeHeader;
using vol2::readVolumeSlices;
using vol2::voxelTypeSize;

// ---------------------------------------------------------------- parts

// A run of z-slices read alone (what an MPI rank reads for its slab) is the
// same voxels, at the same place, as those slices of the whole volume.
class io_slices : public ::testing::TestWithParam<std::string> {};

TEST_P(io_slices, AreThoseOfTheWholeVolume) {
  const std::string path = dataPath(GetParam());
  Volume whole = readVolume(path);
  const int first = whole.dims.z / 3, last = whole.dims.z / 3 + whole.dims.z / 4;
  Volume part = readVolumeSlices(path, first, last);
  ASSERT_TRUE(part.whole);
  EXPECT_EQ(part.whole->dims, whole.dims);
  EXPECT_EQ(part.whole->zBegin, first);
  ASSERT_EQ(part.dims, glm::ivec3(whole.dims.x, whole.dims.y, last - first + 1));
  ASSERT_EQ(part.type, whole.type);
  const std::size_t slice = std::size_t(whole.dims.x) * whole.dims.y * voxelTypeSize(whole.type);
  ASSERT_EQ(part.data.size(), slice * std::size_t(last - first + 1));
  EXPECT_TRUE(std::equal(part.data.begin(), part.data.end(), whole.data.begin() + std::ptrdiff_t(slice * first)));
  // index (i, j, k) of the part is (i, j, k + first) of the whole
  glm::dvec4 p = part.indexToWorld() * glm::dvec4(3, 5, 0, 1), w = whole.indexToWorld() * glm::dvec4(3, 5, first, 1);
  EXPECT_LT(glm::length(glm::dvec3(p - w)), 1e-9);
  Volume header = readVolumeHeader(path);
  EXPECT_EQ(header.dims, whole.dims);
  EXPECT_TRUE(header.data.empty());
  EXPECT_LT(glm::length(header.origin - whole.origin), 1e-9);
}

INSTANTIATE_TEST_SUITE_P(data, io_slices,
                         ::testing::Values("ct_head_headsq/headsq.nrrd", "mr_head_metaimage/HeadMRVolume.mhd",
                                           "ct_chest_lidc2/LIDC2.nrrd",
                                           "rt_eclipse_prostate_phantom/EclipseProstate_Dose.nrrd",
                                           "us_spine_phantom/SpinePhantomFreehandReconstructed.mha"),
                         [](const auto& info) { return std::to_string(info.index); });

TEST(io_slices, OtherFormatsSaySoAndSlicesOutsideAreRefused) {
  EXPECT_THROW(readVolumeSlices(dataPath("scivis_neghip/neghip.slc"), 0, 3), InputError);
  EXPECT_THROW(readVolumeSlices(dataPath("ct_head_headsq/headsq.nrrd"), 90, 100), InputError);
  EXPECT_THROW(readVolumeSlices(dataPath("ct_head_headsq/headsq.nrrd"), 5, 2), InputError);
}

}  // namespace
