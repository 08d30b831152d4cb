#include "test_support.h"

#include <nlohmann/json.hpp>
#include <png.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace vol2::test {

std::string dataPath(const std::string& relative) {
  return std::string(VOL2_SHARED_DATA) + "/" + relative;
}

std::vector<std::string> manifestPaths() {
  std::vector<std::string> out;
  std::ifstream f(dataPath("manifest.json"));
  if (!f) return out;
  const nlohmann::json manifest = nlohmann::json::parse(f);  // kept: the loop reads into it
  for (const auto& v : manifest.at("volumes")) out.push_back(v.at("path"));
  return out;
}

std::string readFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

void writeFile(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary);
  f.write(bytes.data(), std::streamsize(bytes.size()));
}

std::string tempDir(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() / ("vol2-test-" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

CommandResult runCli(const std::string& args) { return runShell(std::string("'") + VOL2_CLI + "' " + args); }

void expectOneLineError(const CommandResult& r, const std::string& names) {
  EXPECT_EQ(r.status, 2) << r.err;
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "more than one line: " << r.err;
  EXPECT_NE(r.err.find(names), std::string::npos) << "the message should name " << names << ": " << r.err;
}

Png readPng(const std::string& path) {
  Png out;
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&image, path.c_str())) return out;
  image.format = PNG_FORMAT_RGBA;
  std::vector<unsigned char> pixels(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, pixels.data(), 0, nullptr)) return out;
  out.width = int(image.width), out.height = int(image.height);
  out.rgba = std::move(pixels);
  return out;
}

int maxDifference(const Png& a, const Png& b) {
  if (a.rgba.size() != b.rgba.size() || a.rgba.empty()) return 1 << 20;
  int d = 0;
  for (std::size_t i = 0; i < a.rgba.size(); ++i) d = std::max(d, std::abs(int(a.rgba[i]) - int(b.rgba[i])));
  return d;
}

CommandResult runShell(const std::string& command) {
  static const std::string dir = tempDir("cli-" + std::to_string(::getpid()));
  static int counter = 0;
  std::string base = dir + "/" + std::to_string(counter++);
  std::string cmd = "{ " + command + "; } >'" + base + ".out' 2>'" + base + ".err' </dev/null";
  int raw = std::system(cmd.c_str());
  CommandResult r;
  r.status = (raw != -1 && WIFEXITED(raw)) ? WEXITSTATUS(raw) : -1;
  // the shell reports a signal death as 128+n
  if (r.status > 128) r.status = -1;
  r.out = readFile(base + ".out");
  r.err = readFile(base + ".err");
  return r;
}

void ScratchFolderTest::SetUp() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  dir = tempDir(std::string(info->test_suite_name()) + "-" + info->name() + "-" + std::to_string(::getpid()));
}

void ScratchFolderTest::TearDown() {
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
}

}  // namespace vol2::test
