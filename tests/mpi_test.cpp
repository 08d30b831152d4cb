// The pipeline across MPI ranks (`mpirun --oversubscribe -np N vol2 ...`):
// the same image as in one process, a clear error and status 2 when a rank
// cannot read the input, and a run that ends soon after a rank is killed.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "test_support.h"

namespace {

using namespace vol2::test;

// -q keeps the launcher's own banners out of stderr.
std::string launcher(int ranks) {
  return "'" + std::string(VOL2_MPIEXEC) + "' -q --oversubscribe -np " + std::to_string(ranks) + " '" + VOL2_CLI + "' ";
}
// mpirun as root needs these.
constexpr const char* kAllowRoot = "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 ";
std::string mpirun(int ranks) { return kAllowRoot + launcher(ranks); }

class MpiRender : public ScratchFolderTest {};

TEST_F(MpiRender, SameImageAsInOneProcess) {
  // each slab stops on its own opacity with early termination (see slab_test);
  // with slabs every rank reads only its own (NRRD gzip, MetaImage raw)
  for (auto [file, mode] : {std::pair{"ct_head_headsq/headsq.nrrd", "dvr-shaded --no-early-termination"},
                            {"ct_head_headsq/headsq.nrrd", "iso --iso 1200"},
                            {"mr_head_metaimage/HeadMRVolume.mhd", "mip"}}) {
    const std::string common = "render '" + dataPath(file) + "' --size 160x128 --azimuth 30 --elevation 20 --mode " + mode;
    CommandResult one = runCli(common + " -o '" + at("one.png") + "'");
    ASSERT_EQ(one.status, 0) << one.err;
    const Png reference = readPng(at("one.png"));
    for (auto [ranks, slabs] : {std::pair{4, 1}, {4, 2}, {4, 3}, {7, 1}, {7, 3}, {7, 6}}) {
      const std::string out = at("mpi.png");
      CommandResult r = runShell(mpirun(ranks) + common + " --slabs " + std::to_string(slabs) + " --compositors 5 -o '" +
                                 out + "'");
      ASSERT_EQ(r.status, 0) << r.err;
      EXPECT_LE(maxDifference(readPng(out), reference), 1)
          << mode << ": " << ranks << " ranks, " << slabs << " slabs";
      std::filesystem::remove(out);
    }
  }
}

// "vol2: memory per rank, MiB above its start: r0 r1 ..." -> the numbers
std::vector<double> memoryPerRank(const std::string& err) {
  std::vector<double> out;
  const std::string key = "MiB above its start:";
  std::size_t at = err.find(key);
  if (at == std::string::npos) return out;
  std::istringstream in(err.substr(at + key.size(), err.find('\n', at) - at - key.size()));
  for (double v; in >> v;) out.push_back(v);
  return out;
}

// Each rank reads only its slab: with a budget below the volume's size the
// image is the in-process one and no worker rank grows past the budget plus
// the stated overhead (frames, message buffers, threads: 8 MiB here), while
// the same volume in one slab needs far more on every worker.
TEST_F(MpiRender, AVolumeLargerThanARanksBudgetRendersInSlabs) {
  const std::string common = "render shepp-logan:256 --size 128x128 --mode dvr-shaded --no-early-termination";
  const double budget = 24, overhead = 8;
  ASSERT_EQ(runCli(common + " -o '" + at("one.png") + "'").status, 0);
  CommandResult r = runShell(mpirun(4) + common + " --memory-per-rank 24 -o '" + at("mpi.png") + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("3 slabs"), std::string::npos) << r.err;
  EXPECT_LE(maxDifference(readPng(at("mpi.png")), readPng(at("one.png"))), 1);
  std::vector<double> grew = memoryPerRank(r.err);
  ASSERT_EQ(grew.size(), 4u) << r.err;
  for (std::size_t rank = 1; rank < grew.size(); ++rank) {
    RecordProperty("rank" + std::to_string(rank) + "_mib", std::to_string(grew[rank]));
    EXPECT_LE(grew[rank], budget + overhead) << "rank " << rank;
  }
  CommandResult whole = runShell(mpirun(4) + common + " --memory-per-rank 1000 -o '" + at("whole.png") + "'");
  ASSERT_EQ(whole.status, 0) << whole.err;
  std::vector<double> wholeGrew = memoryPerRank(whole.err);
  ASSERT_EQ(wholeGrew.size(), 4u) << whole.err;
  EXPECT_GT(wholeGrew[1], 2 * (budget + overhead)) << "one slab holds the whole volume on every worker";
}

TEST_F(MpiRender, MoreSlabsThanRanksIsRefused) {
  CommandResult r = runShell(mpirun(3) + "render shepp-logan:32 --slabs 4 -o '" + at("x.png") + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--slabs"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("MPI ranks"), std::string::npos) << r.err;
}

TEST_F(MpiRender, UnreadableFileIsOneLineAndStatusTwo) {
  const std::string missing = at("missing.nrrd");
  CommandResult r = runShell(mpirun(3) + "render '" + missing + "' -o '" + at("x.png") + "'");
  expectOneLineError(r, missing);
  EXPECT_FALSE(std::filesystem::exists(at("x.png")));
}

// A new volume sent while a frame is in flight, across ranks (the program
// checks the image itself and says how it went).
TEST_F(MpiRender, ADataUpdatePreemptsTheFrameAndShowsOnlyTheNewData) {
  for (int ranks : {2, 4}) {
    CommandResult r = runShell(kAllowRoot + std::string("'") + VOL2_MPIEXEC + "' -q --oversubscribe -np " +
                               std::to_string(ranks) + " '" + VOL2_MPI_UPDATE_PROGRAM + "'");
    EXPECT_EQ(r.status, 0) << ranks << " ranks: " << r.out << r.err;
    EXPECT_NE(r.out.find("in flight 1"), std::string::npos) << r.out;
  }
}

// The ranks of a run: the launcher's children that run vol2.
std::vector<pid_t> ranksOf(pid_t launcher) {
  std::vector<pid_t> out;
  for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
    const std::string name = entry.path().filename();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat(entry.path() / "stat");
    std::string pid, comm, state;
    pid_t parent = 0;
    if (stat >> pid >> comm >> state >> parent && parent == launcher && comm == "(vol2)") out.push_back(std::stoi(pid));
  }
  return out;
}

// Alive and not a zombie waiting for its (new) parent to reap it.
bool running(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string p, comm, state;
  return stat >> p >> comm >> state && state != "Z" && state != "X";
}

TEST_F(MpiRender, AKilledRankEndsTheRun) {
  const std::string cmd = launcher(4) + "bench shepp-logan:64 --size 128x128 --frames 100000 --path pipeline --modes dvr"
                          " >/dev/null 2>'" + at("err.txt") + "'";
  pid_t shell = fork();
  ASSERT_GE(shell, 0);
  if (shell == 0) {
    setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
    setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
    execl("/bin/sh", "sh", "-c", ("exec " + cmd).c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // wait until the four ranks run and frames flow
  std::vector<pid_t> ranks;
  for (int i = 0; i < 200 && ranks.size() < 4; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    ranks = ranksOf(shell);
  }
  ASSERT_EQ(ranks.size(), 4u);
  std::this_thread::sleep_for(std::chrono::seconds(2));
  const auto killed = std::chrono::steady_clock::now();
  ASSERT_EQ(kill(ranks.back(), SIGKILL), 0);
  int status = 0;
  pid_t done = 0;
  while ((done = waitpid(shell, &status, WNOHANG)) == 0 &&
         std::chrono::steady_clock::now() - killed < std::chrono::seconds(20))
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  if (done == 0) {
    kill(shell, SIGKILL);
    for (pid_t p : ranks) kill(p, SIGKILL);
    waitpid(shell, &status, 0);
    FAIL() << "the run went on for 20 s after a rank was killed";
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count();
  RecordProperty("seconds_to_end", std::to_string(seconds));
  EXPECT_LT(seconds, 10.0) << "a few seconds, not a hang";
  EXPECT_FALSE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "the run reports the failure";
  for (pid_t p : ranks) EXPECT_FALSE(running(p)) << "rank process " << p << " is gone";
}

}  // namespace
