// `--box` and `--lines` as a user runs them: the outline's 12 edges land
// where the camera projects the volume's corners, in one process and across
// MPI ranks; a lines file shows in its colour; bad specs and files give one
// line on stderr and exit status 2 in every command.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "test_support.h"
#include "vol2/camera.h"

namespace {

using namespace vol2::test;

constexpr int kW = 200, kH = 160;
const glm::ivec3 kDims{16, 20, 24};
const glm::dvec3 kSpacing{1, 1.5, 2};

class LinesCli : public ScratchFolderTest {
 protected:
  // An empty volume but for one bright voxel at its first corner, as raw voxels.
  std::string emptyishVolume() {
    std::string voxels(std::size_t(kDims.x) * kDims.y * kDims.z, '\0');
    voxels[0] = char(200);
    writeFile(at("v.raw"), voxels);
    return "'" + at("v.raw") + "' --raw-dims 16,20,24 --raw-type uint8 --raw-spacing 1,1.5,2 --size 200x160 "
           "--azimuth 30 --elevation 20";
  }
};

int brightest(const Png& p, int x, int y) {
  const unsigned char* c = &p.rgba[(std::size_t(y) * p.width + x) * 4];
  return std::max({c[0], c[1], c[2]});
}

// The 12 edges between the voxel-centre corners that differ in one index.
struct Edge {
  glm::dvec3 a, b;
};
std::vector<Edge> boxEdges() {
  const glm::dvec3 hi = glm::dvec3(kDims - 1) * kSpacing;
  std::vector<Edge> edges;
  for (int c = 0; c < 8; ++c)
    for (int axis = 0; axis < 3; ++axis)
      if (!(c & (1 << axis))) {
        glm::dvec3 a((c & 1) ? hi.x : 0, (c & 2) ? hi.y : 0, (c & 4) ? hi.z : 0), b = a;
        b[axis] = hi[axis];
        edges.push_back({a, b});
      }
  return edges;
}

// Pixels (x, y) within `reach` pixels of an edge's image.
std::vector<bool> nearEdges(const vol2::Camera& cam, double reach) {
  std::vector<bool> near(std::size_t(kW) * kH, false);
  for (const Edge& e : boxEdges())
    for (int k = 0; k <= 1000; ++k) {
      glm::dvec3 p = cam.project(e.a + (k / 1000.0) * (e.b - e.a), kW, kH);
      for (int y = int(p.y - reach); y <= int(p.y + reach); ++y)
        for (int x = int(p.x - reach); x <= int(p.x + reach); ++x)
          if (x >= 0 && y >= 0 && x < kW && y < kH) near[std::size_t(y) * kW + x] = true;
    }
  return near;
}

// The outline where the camera puts the corners, and nothing else changed.
void expectOutline(const Png& box, const Png& plain, const vol2::Camera& cam) {
  ASSERT_EQ(box.width, kW);
  ASSERT_EQ(plain.width, kW);
  int checked = 0, unlit = 0, litWithout = 0;
  for (const Edge& e : boxEdges())
    for (double t = 0.05; t < 0.95; t += 0.01) {
      glm::dvec3 p = cam.project(e.a + t * (e.b - e.a), kW, kH);
      int x = int(std::floor(p.x)), y = int(std::floor(p.y));
      ASSERT_TRUE(x >= 0 && y >= 0 && x < kW && y < kH) << "the view should hold the box";
      ++checked;
      unlit += brightest(box, x, y) <= 60;
      litWithout += brightest(plain, x, y) > 60;
    }
  EXPECT_EQ(unlit, 0) << "of " << checked << " points on the projected edges";
  EXPECT_LT(litWithout, checked / 10) << "the volume alone lights the edges";
  std::vector<bool> near = nearEdges(cam, 3);
  int changedAway = 0;
  for (std::size_t i = 0; i < near.size(); ++i)
    if (!near[i])
      for (int c = 0; c < 4; ++c) changedAway += box.rgba[i * 4 + c] != plain.rgba[i * 4 + c];
  EXPECT_EQ(changedAway, 0) << "the box changed pixels away from its edges";
}

TEST_F(LinesCli, BoxDrawsTheTwelveProjectedEdges) {
  const std::string volume = emptyishVolume();
  for (const char* mode : {"dvr", "dvr-shaded", "iso --iso 100"}) {
    SCOPED_TRACE(mode);
    const std::string common = "render " + volume + " --mode " + mode;
    CommandResult box = runCli(common + " --box --write-view '" + at("cam.json") + "' -o '" + at("box.png") + "'");
    ASSERT_EQ(box.status, 0) << box.err;
    CommandResult plain = runCli(common + " -o '" + at("plain.png") + "'");
    ASSERT_EQ(plain.status, 0) << plain.err;
    expectOutline(readPng(at("box.png")), readPng(at("plain.png")), vol2::readCamera(at("cam.json")));
  }
}

// Rank 0 draws the lines: the same outline with the volume in slabs on other ranks.
TEST_F(LinesCli, BoxUnderMpiIsTheSameAsInOneProcess) {
  const std::string volume = emptyishVolume();
  const std::string mpirun = "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 '" + std::string(VOL2_MPIEXEC) +
                             "' -q --oversubscribe -np 3 '" + VOL2_CLI + "' ";
  const std::string common = "render " + volume + " --box";
  ASSERT_EQ(runCli(common + " -o '" + at("one.png") + "'").status, 0);
  CommandResult r = runShell(mpirun + common + " --slabs 2 -o '" + at("mpi.png") + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  const Png one = readPng(at("one.png")), mpi = readPng(at("mpi.png"));
  ASSERT_FALSE(one.rgba.empty());
  int worst = 0;
  for (std::size_t i = 0; i < one.rgba.size() && i < mpi.rgba.size(); ++i)
    worst = std::max(worst, std::abs(int(one.rgba[i]) - int(mpi.rgba[i])));
  EXPECT_EQ(mpi.rgba.size(), one.rgba.size());
  EXPECT_LE(worst, 1);
  // a lines file no rank can read: one line from rank 0, status 2
  const std::string missing = at("missing.txt");
  expectOneLineError(runShell(mpirun + common + " --lines '" + missing + "' -o '" + at("x.png") + "'"), missing);
}

TEST_F(LinesCli, ALinesFileShowsInItsColourAndWidth) {
  const std::string volume = emptyishVolume();
  // a polyline across the box's middle plane y = 14.25
  writeFile(at("l.txt"), "2 14.25 10\n13 14.25 10\n13 14.25 40\n");
  CommandResult r = runCli("render " + volume + " --lines '" + at("l.txt") + ":#00ff00:3' --write-view '" +
                           at("cam.json") + "' -o '" + at("l.png") + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  const Png png = readPng(at("l.png"));
  const vol2::Camera cam = vol2::readCamera(at("cam.json"));
  ASSERT_EQ(png.width, kW);
  for (glm::dvec3 p : {glm::dvec3(7, 14.25, 10), glm::dvec3(13, 14.25, 25)}) {
    glm::dvec3 q = cam.project(p, kW, kH);
    const unsigned char* c = &png.rgba[(std::size_t(q.y) * kW + std::size_t(q.x)) * 4];
    EXPECT_GT(c[1], 240) << "green at " << q.x << "," << q.y;
    EXPECT_LT(c[0] + c[2], 15);
  }
}

TEST_F(LinesCli, BadLinesAreOneLineAndStatusTwo) {
  const std::string good = at("good.txt"), bad = at("bad.txt"), missing = at("missing.txt");
  writeFile(good, "0 0 0\n1 1 1\n");
  writeFile(bad, "0 0 0\n1 one 1\n");
  const std::string out = " -o '" + at("x.png") + "'";
  for (const char* command : {"render shepp-logan:16", "bench shepp-logan:16 --frames 1", "serve shepp-logan:16 --port 0"}) {
    SCOPED_TRACE(command);
    const std::string c = std::string(command) + out;
    expectOneLineError(runCli(c + " --lines '" + missing + "'"), missing);
    expectOneLineError(runCli(c + " --lines '" + bad + "'"), "line 2: expected a number, got 'one'");
    expectOneLineError(runCli(c + " --lines '" + good + ":mauve'"), "--lines: unknown colour 'mauve'");
    expectOneLineError(runCli(c + " --lines '" + good + ":red:0'"), "--lines: width must be");
    expectOneLineError(runCli(c + " --lines '" + good + ":red:2:9'"), "--lines: expected FILE[:colour[:width]]");
    expectOneLineError(runCli(c + " --lines"), "--lines: needs a value");
  }
  // bench and its frames with lines and the box
  CommandResult b = runCli("bench shepp-logan:32 --frames 2 --modes iso --size 64x48 --box --lines '" + good + "'");
  EXPECT_EQ(b.status, 0) << b.err;
}

}  // namespace
