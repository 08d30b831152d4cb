// The `vol2` command as a user runs it: what it prints, what it writes, and
// how it refuses input it cannot use (one line on stderr, exit status 2).
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include <nlohmann/json.hpp>

#include "test_support.h"

using vol2::test::dataPath;
using vol2::test::expectOneLineError;
using vol2::test::readFile;
using vol2::test::runCli;
using vol2::test::tempDir;

namespace {

// width and height from a PNG's IHDR chunk
std::pair<int, int> pngSize(const std::string& bytes) {
  if (bytes.size() < 24 || bytes.compare(1, 3, "PNG") != 0) return {0, 0};
  auto be32 = [&](std::size_t o) {
    return int((unsigned char)bytes[o] << 24 | (unsigned char)bytes[o + 1] << 16 |
               (unsigned char)bytes[o + 2] << 8 | (unsigned char)bytes[o + 3]);
  };
  return {be32(16), be32(20)};
}


}  // namespace

TEST(Cli, InfoJsonReportsGeometryOfARealFile) {
  auto r = runCli("info --json '" + dataPath("ct_head_headsq/headsq.nrrd") + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["dims"], nlohmann::json({64, 64, 93}));
  EXPECT_EQ(j["type"], "int16");
  EXPECT_NEAR(j["spacing"][0].get<double>(), 3.2, 1e-3);
  EXPECT_NEAR(j["spacing"][2].get<double>(), 1.5, 1e-3);
  ASSERT_EQ(j["direction"].size(), 9u);
  // rotated 30 degrees about z: first row is (cos 30, -sin 30, 0)
  EXPECT_NEAR(j["direction"][0].get<double>(), std::cos(M_PI / 6), 1e-3);
  EXPECT_NEAR(std::abs(j["direction"][1].get<double>()), 0.5, 1e-3);
  EXPECT_EQ(j["range"], nlohmann::json({0.0, 3926.0}));
  // 16-bit values and normals are 4 bytes a voxel, the x aprons an eighth more,
  // bricks padding 93 slices to 96 and the macrocells a little
  EXPECT_LT(j["render_bytes_per_voxel"].get<double>(), 4.8);
}

TEST(Cli, AnEightBitVolumeCostsUnderFourBytesPerVoxel) {
  auto r = runCli("info --json shepp-logan:64");
  ASSERT_EQ(r.status, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["type"], "uint8");
  EXPECT_LT(j["render_bytes_per_voxel"].get<double>(), 4.0);
}

TEST(Cli, RenderWritesAnImageOfTheRequestedSizeAndStats) {
  std::string dir = tempDir("cli-render");
  auto r = runCli("render shepp-logan:64 --mode mip --size 96x64 -o " + dir + "/a.png --stats " + dir +
                  "/s.json");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(pngSize(readFile(dir + "/a.png")), std::make_pair(96, 64));
  auto s = nlohmann::json::parse(readFile(dir + "/s.json"));
  EXPECT_EQ(s["rays"].get<int>(), 96 * 64);
  EXPECT_GT(s["samples"].get<double>(), 0);
  for (const char* key : {"samples_skipped", "rays_terminated_early", "seconds"})
    EXPECT_TRUE(s.contains(key)) << key;
}

TEST(Cli, AWrittenViewRendersTheSameImage) {
  std::string dir = tempDir("cli-view");
  auto a = runCli("render shepp-logan:64 --mode iso --iso 100 --azimuth 40 --elevation 25 --zoom 1.3 "
                  "--size 64x64 -o " + dir + "/a.png --write-view " + dir + "/cam.json");
  ASSERT_EQ(a.status, 0) << a.err;
  auto b = runCli("render shepp-logan:64 --mode iso --iso 100 --view " + dir + "/cam.json --size 64x64 -o " +
                  dir + "/b.png");
  ASSERT_EQ(b.status, 0) << b.err;
  auto c = runCli("render shepp-logan:64 --mode iso --iso 100 --size 64x64 -o " + dir + "/c.png");
  ASSERT_EQ(c.status, 0) << c.err;
  EXPECT_EQ(readFile(dir + "/a.png"), readFile(dir + "/b.png"));
  EXPECT_NE(readFile(dir + "/a.png"), readFile(dir + "/c.png")) << "the view must matter";
  auto cam = nlohmann::json::parse(readFile(dir + "/cam.json"));
  for (const char* key : {"position", "focal_point", "view_up", "view_angle"}) EXPECT_TRUE(cam.contains(key));
}

TEST(Cli, BenchPrintsOneJsonObjectPerMode) {
  auto r = runCli("bench shepp-logan:32 --size 32x32 --frames 2 --modes dvr,mip");
  ASSERT_EQ(r.status, 0) << r.err;
  std::stringstream lines(r.out);
  std::string line;
  std::vector<std::string> modes;
  while (std::getline(lines, line)) {
    auto j = nlohmann::json::parse(line);
    modes.push_back(j["mode"]);
    EXPECT_EQ(j["path"], modes.size() % 2 ? "direct" : "pipeline");
    EXPECT_GT(j["ms_median"].get<double>(), 0);
    EXPECT_GT(j["samples_per_s"].get<double>(), 0);
    EXPECT_GT(j["peak_rss_mib"].get<double>(), 0);
  }
  // each mode measured twice: the renderer called directly, then through the pipeline
  EXPECT_EQ(modes, (std::vector<std::string>{"dvr", "dvr", "mip", "mip"}));
}

TEST(Cli, BadInputGetsOneLineAndStatusTwo) {
  std::string dir = tempDir("cli-bad");
  std::ofstream(dir + "/bad.json") << "{ not json";
  std::ofstream(dir + "/cam.json") << R"({"position":[0,0,0],"focal_point":[0,0,0],"view_up":[0,0,1]})";
  expectOneLineError(runCli("info /no/such/file.nrrd"), "/no/such/file.nrrd");
  expectOneLineError(runCli("render shepp-logan:32 -o " + dir + "/x.png --mode glow"), "glow");
  expectOneLineError(runCli("render shepp-logan:32 -o " + dir + "/x.png --size 10x"), "--size");
  expectOneLineError(runCli("render shepp-logan:32 -o " + dir + "/x.png --size 1000000x1000000"), "--size");
  expectOneLineError(runCli("render shepp-logan:32 -o " + dir + "/x.png --tf " + dir + "/bad.json"), "bad.json");
  expectOneLineError(runCli("render shepp-logan:32 -o " + dir + "/x.png --view " + dir + "/cam.json"), "cam.json");
  expectOneLineError(runCli("render shepp-logan:32 -o " + dir + "/x.png --iso abc"), "--iso");
  expectOneLineError(runCli("render shepp-logan:32 -o " + dir + "/x.png --simd-lanes 12"), "--simd-lanes");
  expectOneLineError(runCli("render shepp-logan:32 -o " + dir + "/x.png --azimuth nan"), "--azimuth");
  expectOneLineError(runCli("render shepp-logan:32 -o /no/such/dir/x.png"), "/no/such/dir/x.png");
  expectOneLineError(runCli("info shepp-logan:5"), "shepp-logan:5");
  expectOneLineError(runCli("frobnicate"), "frobnicate");
  expectOneLineError(runCli("info '" + dataPath("scivis_ironprot") + "'"), "scivis_ironprot");
}

TEST(Cli, PipelineShapeOptionsAndTheLoadOverlay) {
  std::string dir = tempDir("cli-pipeline");
  auto plain = runCli("render shepp-logan:48 --mode dvr --size 96x96 -o " + dir + "/a.png");
  ASSERT_EQ(plain.status, 0) << plain.err;
  auto shaped = runCli("render shepp-logan:48 --mode dvr --size 96x96 --casters 3 --compositors 5 --slabs 2 "
                       "--balance rows -o " + dir + "/b.png --stats " + dir + "/s.json");
  ASSERT_EQ(shaped.status, 0) << shaped.err;
  auto s = nlohmann::json::parse(readFile(dir + "/s.json"));
  EXPECT_EQ(s["shape"]["slabs"], 2);
  EXPECT_EQ(s["shape"]["balance"], "rows");
  EXPECT_EQ(s["casters"].size(), 3u);
  auto overlay = runCli("render shepp-logan:48 --mode dvr --size 96x96 --overlay load -o " + dir + "/c.png");
  ASSERT_EQ(overlay.status, 0) << overlay.err;
  EXPECT_NE(readFile(dir + "/a.png"), readFile(dir + "/c.png")) << "the overlay must show";
  expectOneLineError(runCli("render shepp-logan:32 -o " + dir + "/x.png --slabs 0"), "--slabs");
  expectOneLineError(runCli("render shepp-logan:32 -o " + dir + "/x.png --balance diagonal"), "--balance");
  expectOneLineError(runCli("render shepp-logan:32 -o " + dir + "/x.png --bypass painter"), "--bypass");
  expectOneLineError(runCli("render shepp-logan:32 -o " + dir + "/x.png --overlay fog"), "--overlay");
}
