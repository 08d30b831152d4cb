#pragma once
// Shared helpers for the tests: where the data is, running the CLI as a user does.
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace vol2::test {

// ../shared/data/<relative>
std::string dataPath(const std::string& relative);
// The paths (relative to ../shared/data) of every volume its manifest.json lists.
std::vector<std::string> manifestPaths();

struct CommandResult {
  int status = -1;  // exit status, or -1 if it did not exit normally (crash)
  std::string out, err;
};
// Run `vol2 <args>` (a shell-quoted argument string) and capture what it says.
CommandResult runCli(const std::string& args);
// A command's failure as users must see it: status 2 and one line on
// stderr that names `names`.
void expectOneLineError(const CommandResult& r, const std::string& names);
// Run a shell command line and capture what it says.
CommandResult runShell(const std::string& command);

// An 8-bit RGBA PNG as the command writes them (empty pixels if unreadable).
struct Png {
  int width = 0, height = 0;
  std::vector<unsigned char> rgba;
};
Png readPng(const std::string& path);
// The largest difference of any channel of any pixel, 0..255 (more when the
// sizes differ or an image is empty).
int maxDifference(const Png& a, const Png& b);

// A whole file as bytes (empty if it cannot be read), and the reverse.
std::string readFile(const std::string& path);
void writeFile(const std::string& path, const std::string& bytes);

// A mode's name as a test name may spell it ("dvr-shaded" -> "dvr_shaded").
inline std::string testName(std::string mode) {
  for (auto& ch : mode)
    if (ch == '-') ch = '_';
  return mode;
}

// A fresh temporary directory for a test's files.
std::string tempDir(const std::string& name);

// A fixture with a fresh folder of its own, one per test and process (ctest
// runs tests in parallel processes), removed afterwards.
class ScratchFolderTest : public ::testing::Test {
 protected:
  void SetUp() override;
  void TearDown() override;
  std::string at(const std::string& name) const { return dir + "/" + name; }
  std::string dir;
};

}  // namespace vol2::test
