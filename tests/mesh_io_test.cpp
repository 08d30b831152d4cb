// Reading triangle meshes (R4): OBJ, PLY and STL give the same triangles;
// bad files fail with one clear error; degenerate triangles are dropped and
// counted, however many.
#include <gtest/gtest.h>

#include <cstring>

#include "test_support.h"
#include "vol2/io.h"

namespace vol2 {
namespace {

// A tetrahedron with corners at the origin and on the three axes.
const char* kTetraObj =
    "# tetrahedron\nv 0 0 0\nv 2 0 0\nv 0 3 0\nv 0 0 4\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
const char* kTetraPly =
    "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
    "element face 4\nproperty list uchar int vertex_indices\nend_header\n"
    "0 0 0\n2 0 0\n0 3 0\n0 0 4\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";

// The triangles as sets of corner positions, sorted, so that files listing
// vertices differently compare equal.
std::vector<std::array<float, 9>> corners(const TriangleMesh& m) {
  std::vector<std::array<float, 9>> out;
  for (const glm::uvec3& t : m.triangles) {
    std::array<glm::vec3, 3> v = {m.vertices[t.x], m.vertices[t.y], m.vertices[t.z]};
    std::sort(v.begin(), v.end(), [](glm::vec3 a, glm::vec3 b) {
      return std::tie(a.x, a.y, a.z) < std::tie(b.x, b.y, b.z);
    });
    out.push_back({v[0].x, v[0].y, v[0].z, v[1].x, v[1].y, v[1].z, v[2].x, v[2].y, v[2].z});
  }
  std::sort(out.begin(), out.end());
  return out;
}

// A binary PLY of `faces` triangles over three vertices; all but `good` of
// them repeat one vertex (zero area).
std::string binaryPly(std::size_t faces, std::size_t good) {
  std::string s = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                  "property float z\nelement face " + std::to_string(faces) +
                  "\nproperty list uchar int vertex_indices\nend_header\n";
  const float v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  s.append(reinterpret_cast<const char*>(v), sizeof v);
  for (std::size_t f = 0; f < faces; ++f) {
    std::int32_t idx[3] = {0, 1, f < good ? 2 : 1};
    s.push_back(char(3));
    s.append(reinterpret_cast<const char*>(idx), sizeof idx);
  }
  return s;
}

class MeshIo : public test::ScratchFolderTest {
 protected:
  std::string write(const std::string& name, const std::string& bytes) {
    std::string p = at(name);
    test::writeFile(p, bytes);
    return p;
  }
};

TEST_F(MeshIo, ObjPlyAndMemoryGiveTheSameTriangles) {
  TriangleMesh obj = readMesh(write("t.obj", kTetraObj));
  TriangleMesh ply = readMesh(write("t.ply", kTetraPly));
  ASSERT_EQ(obj.triangles.size(), 4u);
  EXPECT_EQ(corners(obj), corners(ply));
  EXPECT_EQ(corners(readMeshFromMemory(kTetraObj, "upload.obj")), corners(obj));
  // the corners are the file's numbers
  float largest = 0;
  for (glm::vec3 p : obj.vertices) largest = std::max({largest, p.x, p.y, p.z});
  EXPECT_EQ(largest, 4.0f);
}

TEST_F(MeshIo, PolygonsBecomeTriangles) {
  TriangleMesh quad = readMesh(write("q.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n"));
  EXPECT_EQ(quad.triangles.size(), 2u);
}

TEST_F(MeshIo, DegenerateTrianglesAreDroppedAndCounted) {
  std::size_t dropped = 0;
  TriangleMesh m = readMesh(write("many.ply", binaryPly(1000000, 1)), &dropped);
  EXPECT_EQ(m.triangles.size(), 1u);
  EXPECT_EQ(dropped, 999999u);
  try {
    readMesh(write("none.ply", binaryPly(1000, 0)));
    FAIL() << "a mesh of degenerate triangles only must be refused";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("degenerate"), std::string::npos) << e.what();
  }
}

TEST_F(MeshIo, BadFilesFailWithTheirNameAndReason) {
  std::string ply = binaryPly(100, 100);
  const std::pair<std::string, std::string> bad[] = {
      {"nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n"},
      {"inf.obj", "v 0 0 0\nv 1e39 0 0\nv 0 1 0\nf 1 2 3\n"},
      {"truncated.ply", ply.substr(0, ply.size() / 2)},
      {"header.ply", "ply\nformat ascii 1.0\nelement vertex 3\n"},
      {"empty.obj", ""},
      {"nothing.obj", "# no faces\nv 0 0 0\n"},
      {"words.stl", "this is not a mesh\n"},
      {"mesh.txt", kTetraObj},
  };
  for (const auto& [name, bytes] : bad) {
    std::string path = write(name, bytes);
    try {
      readMesh(path);
      ADD_FAILURE() << name << " was accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.input(), path);
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(readMesh(at("missing.obj")), InputError);
  EXPECT_THROW(readMeshFromMemory("garbage", "x.ply"), InputError);
}

TEST_F(MeshIo, TheCommandRefusesBadGeometryWithOneLine) {
  std::string good = write("t.obj", kTetraObj), bad = write("bad.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n");
  std::string out = at("o.png");
  test::expectOneLineError(test::runCli("render shepp-logan:32 --size 32x32 -o " + out + " --mesh " + bad), bad);
  test::expectOneLineError(test::runCli("render shepp-logan:32 --size 32x32 -o " + out + " --mesh " + good +
                                        ":nocolour"),
                           "--mesh");
  test::expectOneLineError(test::runCli("render shepp-logan:32 --size 32x32 -o " + out + " --cut-plane 0,0,0,0,0,0"),
                           "--cut-plane");
  test::expectOneLineError(test::runCli("render shepp-logan:32 --size 32x32 -o " + out + " --cut-plane 1,2,3"),
                           "--cut-plane");
  test::expectOneLineError(test::runCli("render shepp-logan:32 --size 32x32 -o " + out + " --cut-tf grey"),
                           "--cut-tf");
  // degenerate triangles: a warning, and the picture
  std::string many = write("many.ply", binaryPly(20000, 1));
  test::CommandResult r = test::runCli("render shepp-logan:32 --size 32x32 -o " + out + " --mesh " + many +
                                       ":red --cut-plane 0,0,0,0,1,0:cap");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("19999 degenerate triangles ignored"), std::string::npos) << r.err;
  EXPECT_EQ(test::readPng(out).width, 32);
}

}  // namespace
}  // namespace vol2
