// Videos and figures of a job that say they are good when they are not (issue 27 items 14-17):
// real paper_maneuver, sail_run and sail_render processes on the paper sail (30-mode fixture
// model, 6 modes kept, 20 s runs). Each test has its own scratch folder; the full-disk test
// mounts small tmpfs file systems (skipped with the reason when it cannot, i.e. not root); the
// failing ffmpeg is a stand-in script first on the PATH. No timing is asserted: the tests wait
// for files to appear and for processes to end.
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/statvfs.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sail/common/child_process.h"
#include "sail/render/state_history.h"
#include "tmpfs_mount.h"

namespace fs = std::filesystem;
using ::testing::HasSubstr;

namespace {

const std::string kBin = std::string(SAIL_BINARY_DIR) + "/bin/";
const std::string kPaper30 = std::string(SAIL_BINARY_DIR) + "/tests/scenario_paper_30.h5";

fs::path scratch() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path d = fs::path(SAIL_BINARY_DIR) / "tests" / "scratch" /
                     (std::string(info->test_suite_name()) + "." + info->name());
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

nlohmann::json readJson(const fs::path& p) { return nlohmann::json::parse(slurp(p)); }

bool onPath(const std::string& program) { return !sail::findProgram(program).empty(); }

// Starts kBin + argv[0] with the other arguments (no shell), its output in \p log, \p env
// added ("NAME=value"); returns its pid.
pid_t start(const std::vector<std::string>& argv, const fs::path& log,
            const std::vector<std::string>& env = {}) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    for (const auto& e : env) ::putenv(const_cast<char*>(e.c_str()));
    const std::string exe = kBin + argv[0];
    std::vector<char*> a{const_cast<char*>(exe.c_str())};
    for (std::size_t i = 1; i < argv.size(); ++i) a.push_back(const_cast<char*>(argv[i].c_str()));
    a.push_back(nullptr);
    ::execv(exe.c_str(), a.data());
    ::_exit(127);
  }
  return pid;
}

int waitExit(pid_t pid) {
  int st = 0;
  while (::waitpid(pid, &st, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

int run(const std::vector<std::string>& argv, const fs::path& log,
        const std::vector<std::string>& env = {}) {
  return waitExit(start(argv, log, env));
}

// paper_maneuver's arguments for a short run of the three controllers on the fixture model.
std::vector<std::string> mainJob(const fs::path& out, const std::vector<std::string>& extra = {}) {
  std::vector<std::string> a{"paper_maneuver",
                             "--set",
                             "model={file: " + kPaper30 + ", modes: 6}",
                             "--duration",
                             "20",
                             "--jobs",
                             "2",
                             "--out",
                             out.string()};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

bool wholePng(const fs::path& p) {
  static const std::string kIend("\0\0\0\0IEND\xAE\x42\x60\x82", 12);
  const std::string b = slurp(p);
  return b.size() > 20 && b.compare(0, 4, "\x89PNG") == 0 &&
         b.compare(b.size() - 12, 12, kIend) == 0;
}

bool isMp4(const fs::path& p) {
  const std::string b = slurp(p);
  return b.size() > 500 && b.compare(4, 4, "ftyp") == 0;
}

std::vector<std::string> leftovers(const fs::path& dir) {
  std::vector<std::string> v;
  if (!fs::exists(dir)) return v;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (n.find(".tmp") != std::string::npos || n.find(".partial") != std::string::npos ||
        n.find(".gp-") != std::string::npos || n.find(".log-") != std::string::npos)
      v.push_back(e.path().string());
  }
  return v;
}

// This process adopts the orphans of its descendants (PR_SET_CHILD_SUBREAPER) for the life of
// the object, so that a renderer left running by a job that ended is seen here.
struct Subreaper {
  Subreaper() { ::prctl(PR_SET_CHILD_SUBREAPER, 1); }
  ~Subreaper() { ::prctl(PR_SET_CHILD_SUBREAPER, 0); }
  // Descendants that were left behind and are still running or have ended unreaped.
  static int orphans() {
    int n = 0, st = 0;
    pid_t p;
    while ((p = ::waitpid(-1, &st, WNOHANG)) != 0) {
      if (p < 0) return n;  // ECHILD: no child at all
      ++n;
    }
    return n + 1;  // one at least is still running
  }
};

// PATH with a stand-in "ffmpeg" running \p body first; for a child's environment.
std::string fakeFfmpegPath(const fs::path& dir, const std::string& body) {
  fs::create_directories(dir);
  std::ofstream(dir / "ffmpeg") << "#!/bin/sh\n" << body << "\n";
  fs::permissions(dir / "ffmpeg", fs::perms::owner_all);
  return "PATH=" + dir.string() + ":" + (std::getenv("PATH") ? std::getenv("PATH") : "");
}

fs::path stagingComparison(const fs::path& out) {
  for (const auto& e : fs::directory_iterator(out))
    if (e.path().filename().string().rfind(".comparison.tmp-", 0) == 0) return e.path();
  return {};
}

// A folder name that is shell and gnuplot code in several ways (issue 23 item 2): spaces,
// both quotes, '%', "$(...)", backticks, a newline and non-ASCII characters.
const std::string kOddName = "o 100% 'q' \"d\" %d $(touch PWNED) `touch PWNED` \u00fc\u20ac\n2";

// No command in a folder name was run: no file PWNED anywhere below \p d, in the tests' or
// the current folder.
void expectNothingRun(const fs::path& d) {
  for (const auto& e : fs::recursive_directory_iterator(d))
    EXPECT_NE(e.path().filename(), "PWNED") << e.path();
  EXPECT_FALSE(fs::exists(fs::path(SAIL_BINARY_DIR) / "tests" / "PWNED"));
  EXPECT_FALSE(fs::exists("PWNED"));
}

}  // namespace

// Item 15 (and the figures' file names): a '%', spaces, quotes and "$(...)" in --out. Both
// videos are made, every figure is complete, nothing in the name is run or read as a pattern.
TEST(OutputFaults, OddOutFolderGetsBothVideosAndEveryFigure) {
  if (!onPath("ffmpeg") || !onPath("gnuplot")) GTEST_SKIP() << "needs ffmpeg and gnuplot";
  const fs::path d = scratch();
  const fs::path out = d / kOddName;
  ASSERT_EQ(run(mainJob(out), d / "log.txt"), 0) << slurp(d / "log.txt");
  EXPECT_TRUE(isMp4(out / "av1" / "frames" / "run.mp4"));
  EXPECT_TRUE(isMp4(out / "comparison" / "comparison.mp4"));
  EXPECT_TRUE(wholePng(out / "plots" / "comparison.png"));
  for (const char* c : {"attitude", "av1", "av2"})
    EXPECT_TRUE(wholePng(out / c / "plots" / ("figure_" + std::string(c) + ".png"))) << c;
  expectNothingRun(d);
  EXPECT_THAT(leftovers(out), ::testing::IsEmpty());
}

// Item 14: ffmpeg fails (a stand-in that writes half a file and exits 1): the job says which
// videos failed and exits 1; no video and no temporary is published.
TEST(OutputFaults, FailedVideoFailsTheJob) {
  if (!onPath("gnuplot")) GTEST_SKIP() << "needs gnuplot";
  const fs::path d = scratch(), out = d / "o";
  const std::string path = fakeFfmpegPath(
      d / "bin", "for a; do out=$a; done; out=${out#file:}; printf 'half' > \"$out\"; exit 1");
  const int rc = run(mainJob(out), d / "log.txt", {path});
  const std::string log = slurp(d / "log.txt");
  EXPECT_EQ(rc, 1) << log;
  EXPECT_THAT(log, HasSubstr("FAILED output: comparison video failed"));
  EXPECT_THAT(log, HasSubstr("ffmpeg exit status 1"));
  EXPECT_THAT(log, HasSubstr((out / "comparison" / "comparison.mp4").string() + " not made"));
  EXPECT_THAT(log,
              HasSubstr("FAILED output: rendering the frames (and run.mp4) of the av1 run failed"));
  EXPECT_FALSE(fs::exists(out / "comparison"));
  EXPECT_FALSE(fs::exists(out / "av1" / "frames" / "run.mp4"));
  for (const char* c : {"attitude", "av1", "av2"})
    EXPECT_EQ(readJson(out / c / "summary.json")["status"], "completed") << c;  // the runs are fine
  EXPECT_THAT(leftovers(out), ::testing::IsEmpty());
}

// Item 17: a rerun with other gains into the folder of an earlier job removes the earlier
// comparison video (and figure) as its runs start: interrupted (SIGINT) in the runs, it leaves
// no video of the old runs beside the new ones.
TEST(OutputFaults, RerunRemovesTheEarlierJobsComparison) {
  if (!onPath("gnuplot")) GTEST_SKIP() << "needs gnuplot";
  const fs::path d = scratch(), out = d / "o";
  ASSERT_EQ(run(mainJob(out), d / "first.txt"), 0) << slurp(d / "first.txt");
  ASSERT_TRUE(fs::exists(out / "comparison" / "frame_000000.png"));
  // Runs that only end when interrupted.
  const pid_t job =
      start(mainJob(out, {"--set", "gains.k=4", "--duration", "1.0e6"}), d / "rerun.txt");
  // Both first runs have begun writing (a run that has not begun when the job is stopped
  // keeps its older result, by design).
  auto running = [&] {
    int begun = 0;
    for (const auto& e : fs::directory_iterator(out)) {
      const std::string n = e.path().filename().string();
      if ((n.rfind(".attitude.tmp-", 0) == 0 || n.rfind(".av1.tmp-", 0) == 0) &&
          fs::exists(e.path() / "states.h5"))
        ++begun;
    }
    return begun == 2;
  };
  while (!running()) {
    int st = 0;
    ASSERT_EQ(::waitpid(job, &st, WNOHANG), 0) << "the job ended first: " << slurp(d / "rerun.txt");
    ::usleep(2000);
  }
  ::kill(job, SIGINT);
  const int rc = waitExit(job);
  const std::string log = slurp(d / "rerun.txt");
  EXPECT_EQ(rc, 1) << log;
  EXPECT_THAT(log, HasSubstr("removed the outputs of the earlier runs"));
  EXPECT_FALSE(fs::exists(out / "comparison")) << "the old comparison video beside the new runs";
  for (const char* c : {"attitude", "av1"}) {
    const auto j = readJson(out / c / "summary.json");
    EXPECT_EQ(j["status"], "interrupted") << c;
    EXPECT_EQ(j["gains"]["k_N_m"], 4.0) << c;
  }
  if (fs::exists(out / "plots" / "comparison.png")) {
    EXPECT_TRUE(wholePng(out / "plots" / "comparison.png"));
  }
  EXPECT_THAT(leftovers(out), ::testing::IsEmpty());
}

// Items 14 and 17: SIGTERM to the job while the comparison frames are rendered: the renderers
// stop with it (none is left writing frames), nothing of the new comparison is published, the
// old one was removed with the old runs, the job exits 1.
TEST(OutputFaults, InterruptDuringComparisonFramesStopsRenderersAndPublishesNothing) {
  const fs::path d = scratch(), out = d / "o";
  ASSERT_EQ(run(mainJob(out, {"--no-render"}), d / "first.txt"), 0) << slurp(d / "first.txt");
  const Subreaper reaper;
  const pid_t job = start(mainJob(out, {"--set", "gains.k=4"}), d / "rerun.txt");
  fs::path staging;
  for (;;) {  // until the first comparison frame is written
    if (fs::exists(out)) staging = stagingComparison(out);
    if (!staging.empty() && fs::exists(staging / "frame_000000.png")) break;
    int st = 0;
    ASSERT_EQ(::waitpid(job, &st, WNOHANG), 0) << "the job ended first: " << slurp(d / "rerun.txt");
    ::usleep(2000);
  }
  ::kill(job, SIGTERM);
  const int rc = waitExit(job);
  const std::string log = slurp(d / "rerun.txt");
  EXPECT_EQ(rc, 1) << log;
  EXPECT_THAT(log, HasSubstr("interrupted by SIGTERM"));
  EXPECT_EQ(Subreaper::orphans(), 0) << "renderers outlived the job";
  EXPECT_FALSE(fs::exists(out / "comparison"));
  EXPECT_FALSE(fs::exists(staging));
  for (const char* c : {"attitude", "av1", "av2"})
    EXPECT_EQ(readJson(out / c / "summary.json")["gains"]["k_N_m"], 4.0) << c;
  EXPECT_THAT(leftovers(out), ::testing::IsEmpty());
}

// Item 17, the renderers of `sail_render --comparison` (forked processes): killed outright
// (SIGKILL) the command takes them along (PR_SET_PDEATHSIG); stopped (SIGTERM) it stops them,
// removes the frames they were writing and exits 1.
TEST(OutputFaults, RenderersDieWithSailRender) {
  const fs::path d = scratch(), runs = d / "runs";
  ASSERT_EQ(run({"sail_run",
                 (fs::path(SAIL_SOURCE_DIR) / "scenarios/configs/paper_maneuver.yaml").string(),
                 "--set", "model={file: " + kPaper30 + ", modes: 6}", "--set",
                 "controllers=[attitude, av1]", "--set", "output.plots=false", "--duration", "20",
                 "--jobs", "1", "--no-render", "--out", runs.string()},
                d / "runs.txt"),
            0)
      << slurp(d / "runs.txt");
  for (int sig : {SIGKILL, SIGTERM}) {
    SCOPED_TRACE(sig);
    const fs::path frames = d / ("frames_" + std::to_string(sig));
    const Subreaper reaper;
    // Far more frames than can be drawn before the signal.
    const pid_t pid = start({"sail_render", "--comparison", runs.string(), "--frames",
                             frames.string(), "--count", "5000", "--width", "320", "--height",
                             "240", "--jobs", "2", "--supersample", "1", "--no-mp4"},
                            d / ("render_" + std::to_string(sig) + ".txt"));
    while (!fs::exists(frames / "frame_000001.png")) {
      int st = 0;
      ASSERT_EQ(::waitpid(pid, &st, WNOHANG), 0)
          << slurp(d / ("render_" + std::to_string(sig) + ".txt"));
      ::usleep(2000);
    }
    ::kill(pid, sig);
    const int rc = waitExit(pid);
    if (sig == SIGKILL) {
      EXPECT_EQ(rc, 128 + SIGKILL);
      // The renderers were adopted here: each must have been killed, not have finished.
      int st = 0, adopted = 0;
      pid_t p;
      while ((p = ::waitpid(-1, &st, 0)) > 0) {
        ++adopted;
        EXPECT_TRUE(WIFSIGNALED(st) && WTERMSIG(st) == SIGKILL) << "renderer " << p << " went on";
      }
      EXPECT_LE(adopted, 2);
    } else {
      EXPECT_EQ(rc, 1);
      EXPECT_THAT(slurp(d / ("render_" + std::to_string(sig) + ".txt")),
                  HasSubstr("interrupted by SIGTERM"));
      EXPECT_EQ(Subreaper::orphans(), 0);
      EXPECT_THAT(leftovers(frames), ::testing::IsEmpty());
    }
    std::size_t n = 0;
    for (const auto& e : fs::directory_iterator(frames)) n += e.path().extension() == ".png";
    EXPECT_LT(n, 5000u);
  }
}

// Item 16: a nearly full disk, with room for the run's data and summary but not its figure
// (gnuplot exits 0 there with a cut PNG): the run is published as failed, naming the figure,
// with its whole data files and no figure; sail_run exits 1.
TEST(OutputFaults, FigureThatDoesNotFitFailsTheRun) {
  if (!onPath("gnuplot")) GTEST_SKIP() << "needs gnuplot";
  const fs::path d = scratch();
  std::ofstream(d / "s.yaml") << "name: r\nmodel: {file: " << kPaper30
                              << ", modes: 6}\ncontrollers: [av1]\nsimulation: {duration_s: 20}\n";
  const auto used = [](const fs::path& p) {
    struct statvfs st {};
    ::statvfs(p.c_str(), &st);
    return static_cast<std::uintmax_t>(st.f_blocks - st.f_bfree) * st.f_frsize;
  };
  std::uintmax_t total = 0, figure = 0;
  {
    // The same run on a large disk: what it needs in all, and its figure.
    sail::test::TmpfsMount big(d / "big", 64 << 20);
    if (!big.ok()) GTEST_SKIP() << big.why();
    ASSERT_EQ(run({"sail_run", (d / "s.yaml").string(), "--out", (big.dir() / "o").string()},
                  d / "big.txt"),
              0)
        << slurp(d / "big.txt");
    total = used(big.dir());
    figure = fs::file_size(big.dir() / "o" / "av1" / "plots" / "figure_av1.png");
    ASSERT_GT(figure, 8u * 4096);
  }
  // Half the figure's pages short.
  const std::uintmax_t size = (total - (figure / 4096 / 2) * 4096) / 4096 * 4096;
  sail::test::TmpfsMount small(d / "small", static_cast<long>(size));
  if (!small.ok()) GTEST_SKIP() << small.why();
  const fs::path r = small.dir() / "o" / "av1";
  const int rc = run({"sail_run", (d / "s.yaml").string(), "--out", (small.dir() / "o").string()},
                     d / "small.txt");
  const std::string log = slurp(d / "small.txt");
  EXPECT_EQ(rc, 1) << log;
  const auto j = readJson(r / "summary.json");
  EXPECT_EQ(j["status"], "failed");
  const std::string reason = j["reason"];
  EXPECT_THAT(reason, HasSubstr("figure " + (r / "plots" / "figure_av1.png").string() + " failed"));
  EXPECT_THAT(reason, HasSubstr("incomplete PNG"));
  EXPECT_FALSE(fs::exists(r / "plots" / "figure_av1.png"));
  EXPECT_EQ(sail::readStateHistory((r / "states.h5").string()).numRows(), 21);
  EXPECT_THAT(slurp(r / "timeseries.csv"), HasSubstr("\n20,"));  // the last row, whole
  EXPECT_THAT(leftovers(small.dir()), ::testing::IsEmpty());
}

namespace {

// A short run of one controller on the fixture model (20 s, 6 modes): seconds.
fs::path writeShortScenario(const fs::path& d, const std::string& controllers = "[av1]") {
  std::ofstream(d / "s.yaml") << "name: r\nmodel: {file: " << kPaper30
                              << ", modes: 6}\ncontrollers: " << controllers
                              << "\nsimulation: {duration_s: 20}\n";
  return d / "s.yaml";
}

// Waits until \p ready() holds while \p pid runs; fails naming \p log if it ended first.
::testing::AssertionResult runsUntil(pid_t pid, const std::function<bool()>& ready,
                                     const fs::path& log) {
  while (!ready()) {
    int st = 0;
    if (::waitpid(pid, &st, WNOHANG) != 0)
      return ::testing::AssertionFailure() << "it ended first: " << slurp(log);
    ::usleep(1000);
  }
  return ::testing::AssertionSuccess();
}

std::vector<fs::path> pngsBelow(const fs::path& dir) {
  std::vector<fs::path> v;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().extension() == ".png") v.push_back(e.path());
  return v;
}

}  // namespace

// Issue 23 item 2: the odd folder name of OddOutFolderGetsBothVideosAndEveryFigure through
// sail_run, spillover_analysis and sail_sweep (gnuplot, the run processes, sail_sweep's
// children): every figure is made and complete, nothing in the name is run.
TEST(PlatformPaths, OddOutFoldersGetTheirFiguresAndRunNothing) {
  if (!onPath("gnuplot")) GTEST_SKIP() << "needs gnuplot";
  const fs::path d = scratch(), odd = d / kOddName;
  const fs::path s = writeShortScenario(d);
  ASSERT_EQ(
      run({"sail_run", s.string(), "--no-render", "--out", (odd / "run").string()}, d / "run.txt"),
      0)
      << slurp(d / "run.txt");
  EXPECT_TRUE(wholePng(odd / "run" / "av1" / "plots" / "figure_av1.png"));

  ASSERT_EQ(run({"spillover_analysis", "--set", "model={file: " + kPaper30 + ", modes: 6}", "--out",
                 (odd / "spill").string()},
                d / "spill.txt"),
            0)
      << slurp(d / "spill.txt");
  EXPECT_TRUE(wholePng(odd / "spill" / "plots" / "eigenvalues.png"));

  std::ofstream(d / "study.yaml") << "name: odd\nscenario: " << s.string()
                                  << "\ngrid:\n  controllers: [av1]\n"
                                     "monte_carlo:\n  runs: 2\n  seed: 3\n  dispersions:\n"
                                     "    sensors.attitude_sigma_deg: {dist: uniform, low: 0, "
                                     "high: 0.01}\n";
  ASSERT_EQ(run({"sail_sweep", (d / "study.yaml").string(), "--jobs", "2", "--out",
                 (odd / "sweep").string()},
                d / "sweep.txt"),
            0)
      << slurp(d / "sweep.txt");
  const std::vector<fs::path> figures = pngsBelow(odd / "sweep");
  EXPECT_GE(figures.size(), 3u) << slurp(d / "sweep.txt");  // the runs' and the study's
  for (const fs::path& p : figures) EXPECT_TRUE(wholePng(p)) << p;
  EXPECT_TRUE(fs::exists(odd / "sweep" / "study.csv"));
  expectNothingRun(d);
  EXPECT_THAT(leftovers(odd), ::testing::IsEmpty());
}

// Issue 23, open fault: a job stopped before its last runs start exits 1 (as an interrupted
// job does, docs/reliability.md) and names the runs that did not run; none of them has a
// result folder.
TEST(PlatformFaults, JobStoppedBeforeItsLastRunsExitsOneAndNamesThem) {
  const fs::path d = scratch(), out = d / "o";
  const pid_t job = start(mainJob(out, {"--jobs", "1", "--no-render"}), d / "log.txt");
  // Until the first run is published.
  ASSERT_TRUE(runsUntil(
      job, [&] { return fs::exists(out / "attitude" / "summary.json"); }, d / "log.txt"));
  ::kill(job, SIGTERM);
  const int rc = waitExit(job);
  const std::string log = slurp(d / "log.txt");
  EXPECT_EQ(rc, 1) << log;
  EXPECT_THAT(log, HasSubstr("av2: not run (the job was stopped before it started)"));
  EXPECT_FALSE(fs::exists(out / "av2"));
  EXPECT_THAT(leftovers(out), ::testing::IsEmpty());
}

// Issue 23, open fault: a run on a full disk leaves a run folder only with a summary that
// says how it ended, or nothing; never a states.h5 alone. The disk sizes are fractions of
// what the run needs (measured first on a large tmpfs).
TEST(PlatformFaults, FullDiskLeavesAFailedRunOrNothing) {
  const fs::path d = scratch();
  const fs::path s = writeShortScenario(d);
  const auto used = [](const fs::path& p) {
    struct statvfs st {};
    ::statvfs(p.c_str(), &st);
    return static_cast<std::uintmax_t>(st.f_blocks - st.f_bfree) * st.f_frsize;
  };
  std::uintmax_t total = 0;
  {
    sail::test::TmpfsMount big(d / "big", 64 << 20);
    if (!big.ok()) GTEST_SKIP() << big.why();
    ASSERT_EQ(run({"sail_run", s.string(), "--no-render", "--out", (big.dir() / "o").string()},
                  d / "big.txt"),
              0)
        << slurp(d / "big.txt");
    total = used(big.dir());
  }
  // 16 KiB: the state history's first flush fails. HDF5 1.10 then still crashes when it shuts
  // down at exit (SIGSEGV in H5F__close_cb, exit 139), after the run has reported its failure
  // and removed its staging folder: no exit status is asserted, only what is left.
  for (int k = 0; k <= 5; ++k) {
    const std::uintmax_t pages = k == 0 ? 4 : std::max<std::uintmax_t>(total * k / 6 / 4096, 2);
    const long size = static_cast<long>(pages * 4096);
    SCOPED_TRACE("tmpfs of " + std::to_string(size) + " bytes of " + std::to_string(total));
    sail::test::TmpfsMount disk(d / ("disk" + std::to_string(k)), size);
    ASSERT_TRUE(disk.ok()) << disk.why();
    const fs::path r = disk.dir() / "o" / "av1";
    const fs::path logFile = d / ("run" + std::to_string(k) + ".txt");
    const int rc =
        run({"sail_run", s.string(), "--no-render", "--out", (disk.dir() / "o").string()}, logFile);
    const std::string log = slurp(logFile);
    EXPECT_NE(rc, 0) << log;
    if (fs::exists(r)) {
      ASSERT_TRUE(fs::exists(r / "summary.json")) << "a run folder that says nothing: " << log;
      const auto j = readJson(r / "summary.json");
      EXPECT_EQ(j["status"], "failed") << log;
      EXPECT_FALSE(j["reason"].get<std::string>().empty());
      if (fs::exists(r / "states.h5")) {
        EXPECT_NO_THROW(sail::readStateHistory((r / "states.h5").string()));
      }
    } else {
      EXPECT_THAT(log, HasSubstr("No space left on device"));
    }
    EXPECT_THAT(leftovers(disk.dir()), ::testing::IsEmpty());
  }
}

// Issue 23, open fault: a frame renderer that fails (here ffmpeg, after every frame is drawn)
// or is killed leaves no frames folder, and the job removes what a killed one left.
TEST(PlatformFaults, FailedOrKilledFrameRendererPublishesNoFramesFolder) {
  const fs::path d = scratch(), out = d / "o";
  const fs::path s = writeShortScenario(d);
  const std::string path = fakeFfmpegPath(d / "bin", "exit 1");
  const int rc = run({"sail_run", s.string(), "--frames-of", "av1", "--out", out.string()},
                     d / "log.txt", {path});
  const std::string log = slurp(d / "log.txt");
  EXPECT_EQ(rc, 1) << log;
  EXPECT_THAT(log, HasSubstr("no frames folder published"));
  EXPECT_EQ(readJson(out / "av1" / "summary.json")["status"], "completed");
  EXPECT_FALSE(fs::exists(out / "av1" / "frames"));
  EXPECT_THAT(leftovers(out), ::testing::IsEmpty());

  // Killed outright while drawing: only its temporary folder is there, never "frames".
  const fs::path frames = out / "av1" / "frames";
  const pid_t pid =
      start({"sail_render", "--run", (out / "av1").string(), "--frames", frames.string(), "--every",
             "1", "--width", "320", "--height", "240", "--no-mp4"},
            d / "render.txt");
  auto tmpFolder = [&] {
    for (const auto& e : fs::directory_iterator(out / "av1"))
      if (e.path().filename().string().rfind("frames.tmp-", 0) == 0 &&
          fs::exists(e.path() / "frame_000001.png"))
        return true;
    return false;
  };
  ASSERT_TRUE(runsUntil(pid, tmpFolder, d / "render.txt"));
  ::kill(pid, SIGKILL);
  EXPECT_EQ(waitExit(pid), 128 + SIGKILL);
  EXPECT_FALSE(fs::exists(frames));
}

// Issue 23, open fault: the run of the --frames-of controller failed (gnuplot, a stand-in that
// exits 1, fails its figure): its frames are not rendered after the runs, the job says why.
TEST(PlatformFaults, FailedRunOfFramesOfIsNotRendered) {
  const fs::path d = scratch(), out = d / "o";
  const fs::path s = writeShortScenario(d, "[attitude, av1]");
  fs::create_directories(d / "bin");
  std::ofstream(d / "bin" / "gnuplot") << "#!/bin/sh\nexit 1\n";
  fs::permissions(d / "bin" / "gnuplot", fs::perms::owner_all);
  const std::string path =
      "PATH=" + (d / "bin").string() + ":" + (std::getenv("PATH") ? std::getenv("PATH") : "");
  const int rc =
      run({"sail_run", s.string(), "--jobs", "2", "--frames-of", "av1", "--out", out.string()},
          d / "log.txt", {path});
  const std::string log = slurp(d / "log.txt");
  EXPECT_EQ(rc, 1) << log;
  EXPECT_EQ(readJson(out / "av1" / "summary.json")["status"], "failed") << log;
  EXPECT_THAT(log, HasSubstr("frames of the av1 run: not rendered, the run failed"));
  EXPECT_FALSE(fs::exists(out / "av1" / "frames"));
  EXPECT_THAT(log, ::testing::Not(HasSubstr("sail_render: ")));
}
