// Runs and outputs under faults (issue 10 items 1, 3, 4, 6, 7, 9, 12, 14.3): full disk, killed
// and interrupted reruns, two runs into one folder, the model cache (concurrency, corruption,
// export errors), signals, implausible models, modes 0. Each test has its own scratch folder
// under build/tests/scratch/<test name>. The real 150 m paper sail (30-mode fixture model) is
// used where a run matters; the small 6-division sail (fixture scenarios.export_small_model)
// where a fault only needs a model.
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "sail/modal_model/modal_model.h"
#include "sail/render/state_history.h"
#include "sail/scenarios/model_cache.h"
#include "sail/scenarios/model_checks.h"
#include "sail/scenarios/scenario_config.h"
#include "sail/scenarios/scenario_runner.h"
#include "sail/scenarios/simulation.h"

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

namespace {

const std::string kBin = std::string(SAIL_BINARY_DIR) + "/bin/";
const std::string kPaper30 = std::string(SAIL_BINARY_DIR) + "/tests/scenario_paper_30.h5";
const std::string kSmall = std::string(SAIL_BINARY_DIR) + "/tests/scenario_small_20.h5";
const std::string kSmallSail = std::string(SAIL_SOURCE_DIR) + "/tests/scenarios/data/s6.yaml";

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
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

nlohmann::json readJson(const fs::path& p) { return nlohmann::json::parse(slurp(p)); }

// Exit code of a shell command (stdout+stderr to \p log).
int run(const std::string& args, const fs::path& log, const std::string& env = "") {
  const std::string cmd = env + " " + kBin + args + " > '" + log.string() + "' 2>&1";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : 128 + WTERMSIG(rc);
}

// Starts sail_run in the background; returns its pid.
pid_t spawn(const std::vector<std::string>& args, const fs::path& log,
            const std::vector<std::string>& env = {}) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    for (const auto& e : env) ::putenv(const_cast<char*>(e.c_str()));
    std::vector<char*> argv;
    const std::string exe = kBin + "sail_run";
    argv.push_back(const_cast<char*>(exe.c_str()));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(exe.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

int waitExit(pid_t pid) {
  int st = 0;
  ::waitpid(pid, &st, 0);
  return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

// Waits (up to 60 s) until \p pred holds.
template <class F>
bool eventually(F pred, double seconds = 60) {
  const auto t0 = std::chrono::steady_clock::now();
  while (!pred()) {
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > seconds)
      return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

// Every data row of a CSV has the header's number of cells, each a number.
int checkCompleteCsv(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  size_t cols = 0;
  int rows = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    size_t n = 1;
    for (char c : line) n += c == ',';
    if (cols == 0) {
      cols = n;
      continue;
    }
    EXPECT_EQ(n, cols) << p << ": truncated row " << rows << ": " << line;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) {
      size_t used = 0;
      EXPECT_NO_THROW(std::stod(cell, &used)) << cell;
      EXPECT_EQ(used, cell.size()) << p << ": not a number '" << cell << "'";
    }
    ++rows;
  }
  EXPECT_GT(cols, 0u) << p << " has no header";
  return rows;
}

std::string scenario(const std::string& model, int modes, const std::string& extra) {
  return "name: r\nmodel: {file: " + model + ", modes: " + std::to_string(modes) + "}\n" + extra;
}

void writeFile(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

std::vector<std::string> leftovers(const fs::path& dir) {
  std::vector<std::string> v;
  if (!fs::exists(dir)) return v;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (n.find(".tmp") != std::string::npos || n.find(".partial") != std::string::npos ||
        n.find(".old-") != std::string::npos)
      v.push_back(e.path().string());
  }
  return v;
}

}  // namespace

// ---- item 4: one run per output folder ---------------------------------------------------

TEST(RunFaults, SecondRunIntoTheSameFolderIsRefusedWithThePid) {
  const fs::path d = scratch();
  writeFile(d / "s.yaml", scenario(kPaper30, 4,
                                   "controllers: [av1]\nsimulation: {duration_s: 1.0e6}\n"
                                   "output: {plots: false}\n"));
  const pid_t first =
      spawn({(d / "s.yaml").string(), "--out", (d / "o").string()}, d / "first.log");
  ASSERT_TRUE(eventually(
      [&] { return slurp(d / "first.log").find("run: scenario") != std::string::npos; }));
  const int rc =
      run("sail_run " + (d / "s.yaml").string() + " --out " + (d / "o").string() + " --duration 1",
          d / "second.log");
  EXPECT_NE(rc, 0);
  EXPECT_THAT(slurp(d / "second.log"), HasSubstr("output folder " + (d / "o").string() +
                                                 " in use by pid " + std::to_string(first)));
  ::kill(first, SIGINT);
  EXPECT_EQ(waitExit(first), 1);  // interrupted, not completed
  EXPECT_EQ(readJson(d / "o" / "av1" / "summary.json")["status"], "interrupted");
}

// ---- item 3: reruns never leave a mixture --------------------------------------------------

TEST(RunFaults, KilledRerunLeavesTheOldResultWhole) {
  const fs::path d = scratch();
  writeFile(d / "s.yaml", scenario(kPaper30, 4, "controllers: [av1]\noutput: {plots: false}\n"));
  ASSERT_EQ(
      run("sail_run " + (d / "s.yaml").string() + " --out " + (d / "o").string() + " --duration 5",
          d / "first.log"),
      0);
  const std::string csv0 = slurp(d / "o" / "av1" / "timeseries.csv");
  const std::string sum0 = slurp(d / "o" / "av1" / "summary.json");
  const pid_t pid =
      spawn({(d / "s.yaml").string(), "--out", (d / "o").string(), "--duration", "1.0e6"},
            d / "rerun.log");
  // Killed once it has written rows of its own.
  ASSERT_TRUE(eventually([&] {
    for (const auto& e : fs::directory_iterator(d / "o"))
      if (e.path().filename().string().rfind(".av1.tmp-", 0) == 0 &&
          fs::exists(e.path() / "states.h5") && fs::file_size(e.path() / "states.h5") > 20000)
        return true;
    return false;
  }));
  ::kill(pid, SIGKILL);
  waitExit(pid);
  EXPECT_EQ(slurp(d / "o" / "av1" / "timeseries.csv"), csv0);
  EXPECT_EQ(slurp(d / "o" / "av1" / "summary.json"), sum0);
  const sail::StateHistory h = sail::readStateHistory((d / "o" / "av1" / "states.h5").string());
  EXPECT_EQ(h.numRows(), 6);  // t = 0..5: the old run's
  // The next run removes the killed run's temporary folder.
  ASSERT_EQ(
      run("sail_run " + (d / "s.yaml").string() + " --out " + (d / "o").string() + " --duration 2",
          d / "third.log"),
      0);
  EXPECT_THAT(leftovers(d / "o"), ::testing::IsEmpty());
  EXPECT_EQ(sail::readStateHistory((d / "o" / "av1" / "states.h5").string()).numRows(), 3);
}

TEST(RunFaults, InterruptedRerunIsPublishedWholeAsInterrupted) {
  const fs::path d = scratch();
  writeFile(d / "s.yaml", scenario(kPaper30, 4, "controllers: [av1]\noutput: {interval_s: 0.5}\n"));
  ASSERT_EQ(
      run("sail_run " + (d / "s.yaml").string() + " --out " + (d / "o").string() + " --duration 6",
          d / "first.log"),
      0);
  // The rerun is interrupted at t = 2.2 s (the same path as SIGINT, at a reproducible time).
  EXPECT_EQ(run("sail_run " + (d / "s.yaml").string() + " --out " + (d / "o").string() +
                    " --duration 6 --set output.plots=false",
                d / "rerun.log", "SAIL_INTERRUPT_AT_S=2.2"),
            1);
  const fs::path r = d / "o" / "av1";
  const auto j = readJson(r / "summary.json");
  EXPECT_EQ(j["status"], "interrupted");
  EXPECT_DOUBLE_EQ(j["sim_time_s"].get<double>(), 2.0);  // the last row before 2.2 s
  EXPECT_EQ(checkCompleteCsv(r / "timeseries.csv"), 5);  // 0, 0.5, ..., 2
  EXPECT_EQ(sail::readStateHistory((r / "states.h5").string()).numRows(), 5);
  // Nothing of the first run survives in the folder (its plots included).
  EXPECT_FALSE(fs::exists(r / "plots")) << "the old run's plots were left beside the new files";
  EXPECT_THAT(leftovers(d / "o"), ::testing::IsEmpty());
}

// ---- item 1: a full disk -------------------------------------------------------------------

class FullDisk : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = scratch();
    mnt_ = dir_ / "full";
    fs::create_directories(mnt_);
    if (::mount("tmpfs", mnt_.c_str(), "tmpfs", 0, "size=200k") != 0)
      GTEST_SKIP() << "cannot mount a 200 kB tmpfs at " << mnt_ << " (" << std::strerror(errno)
                   << "; needs root or CAP_SYS_ADMIN): the full-disk test is skipped";
    mounted_ = true;
  }
  void TearDown() override {
    if (mounted_) ::umount2(mnt_.c_str(), MNT_DETACH);
  }
  fs::path dir_, mnt_;
  bool mounted_ = false;
};

// On a 200 kB tmpfs HDF5 reports no error for some failed writes of states.h5 (rows after 128
// came out zero); the writer reads its time column back on close and the runner removes a file
// that fails that check, so only whole files are published.
TEST_F(FullDisk, RunFailsCleanlyAndPublishesNoTruncatedData) {
  writeFile(dir_ / "r.yaml", scenario(kSmall, 10,
                                      "controllers: [av1]\nsimulation: {duration_s: 50}\n"
                                      "output: {interval_s: 5, plots: false}\n"));
  const int rc = run("sail_run " + (dir_ / "r.yaml").string() + " --out " + (mnt_ / "o").string() +
                         " --duration 2000",
                     dir_ / "log.txt");
  const std::string log = slurp(dir_ / "log.txt");
  EXPECT_NE(rc, 0) << log;
  EXPECT_THAT(log, HasSubstr("No space left on device"));
  EXPECT_THAT(log, HasSubstr((mnt_ / "o").string()));
  EXPECT_THAT(log, Not(HasSubstr("HDF5-DIAG")));
  // Whatever is published is complete: a summary saying failed, and only whole files.
  const fs::path r = mnt_ / "o" / "av1";
  if (fs::exists(r)) {
    ASSERT_TRUE(fs::exists(r / "summary.json")) << "a run folder without its summary";
    const auto j = readJson(r / "summary.json");
    EXPECT_EQ(j["status"], "failed");
    EXPECT_THAT(j["reason"].get<std::string>(), HasSubstr("No space left on device"));
    int csvRows = -1;
    if (fs::exists(r / "timeseries.csv")) csvRows = checkCompleteCsv(r / "timeseries.csv");
    if (fs::exists(r / "states.h5")) {
      const sail::StateHistory h = sail::readStateHistory((r / "states.h5").string());
      if (csvRows >= 0) {
        EXPECT_EQ(h.numRows(), csvRows);
      }
      for (int i = 1; i < h.numRows(); ++i) EXPECT_GT(h.time(i), h.time(i - 1)) << "zero rows";
    }
  }
  EXPECT_THAT(leftovers(mnt_), ::testing::IsEmpty());
}

// ---- item 7: signals stop any run within a second ------------------------------------------

TEST(RunFaults, SigtermStopsASlowIntegratorWithinASecond) {
  const fs::path d = scratch();
  // Accuracy 1e-13 and one output row per 1000 s: a single stepTo takes minutes of wall time,
  // so a flag checked only between output rows would not be seen.
  writeFile(d / "s.yaml",
            scenario(kPaper30, 30,
                     "controllers: [av2]\nsimulation: {duration_s: 1.0e6, "
                     "accuracy: 1.0e-13}\noutput: {interval_s: 1000, plots: false}\n"));
  const pid_t pid = spawn({(d / "s.yaml").string(), "--out", (d / "o").string()}, d / "log.txt");
  ASSERT_TRUE(
      eventually([&] { return slurp(d / "log.txt").find("run: scenario") != std::string::npos; }));
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const auto t0 = std::chrono::steady_clock::now();
  ::kill(pid, SIGTERM);
  bool exited = eventually([&] { return ::waitpid(pid, nullptr, WNOHANG) == pid; }, 5.0);
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!exited) {
    ::kill(pid, SIGKILL);
    waitExit(pid);
  }
  ASSERT_TRUE(exited) << "sail_run ignored SIGTERM for 5 s";
  EXPECT_LT(dt, 1.0);
  EXPECT_EQ(readJson(d / "o" / "av2" / "summary.json")["status"], "interrupted");
}

TEST(RunFaults, PreviousSignalHandlersAreRestored) {
  const fs::path d = scratch();
  struct sigaction mine {
  }, before{}, after{};
  mine.sa_handler = [](int) {};
  sigemptyset(&mine.sa_mask);
  sigaction(SIGTERM, &mine, &before);
  const auto c = sail::parseScenario(scenario(kPaper30, 2,
                                              "controllers: [none]\nsimulation: "
                                              "{duration_s: 0.5}\noutput: {plots: false}\n"),
                                     "s.yaml", ".");
  sail::runScenario(c, (d / "o").string());
  sigaction(SIGTERM, &before, &after);
  EXPECT_EQ(after.sa_handler, mine.sa_handler);
}

// ---- item 9: implausible models, non-finite state ------------------------------------------

namespace {
std::string writeScaled(const fs::path& d, const std::string& name,
                        void (*edit)(sail::ModalModelData&)) {
  sail::ModalModelData data = sail::readModalModel(kSmall).data();
  edit(data);
  const std::string path = (d / name).string();
  sail::writeModalModel(sail::ModalModel::fromData(data, name), path);
  return path;
}
}  // namespace

TEST(RunFaults, ImplausibleModelsAreRefusedAtLoad) {
  const fs::path d = scratch();
  struct Case {
    const char* file;
    void (*edit)(sail::ModalModelData&);
    const char* dataset;
  };
  const Case cases[] = {
      {"bhat.h5", [](sail::ModalModelData& m) { m.B_hat *= 1e150; }, "B_hat"},
      {"omega.h5", [](sail::ModalModelData& m) { m.omega *= 1e8; }, "omega"},
      {"zeta.h5", [](sail::ModalModelData& m) { m.zeta.setConstant(1e12); }, "zeta"},
  };
  for (const auto& k : cases) {
    SCOPED_TRACE(k.file);
    const std::string model = writeScaled(d, k.file, k.edit);
    writeFile(d / "s.yaml",
              scenario(model, 10, "controllers: [av1]\nsimulation: {duration_s: 1}\n"));
    EXPECT_EQ(
        run("sail_run " + (d / "s.yaml").string() + " --out " + (d / "o").string(), d / "log.txt"),
        2);
    const std::string log = slurp(d / "log.txt");
    EXPECT_THAT(log, HasSubstr("implausible model"));
    EXPECT_THAT(log, HasSubstr(std::string("dataset '") + k.dataset + "'"));
    EXPECT_THAT(log, HasSubstr(model));
    EXPECT_FALSE(fs::exists(d / "o" / "av1"));
  }
  // The real models pass.
  EXPECT_NO_THROW(sail::checkModelPlausibility(sail::readModalModel(kPaper30), 30, kPaper30));
  EXPECT_NO_THROW(sail::checkModelPlausibility(sail::readModalModel(kSmall), 20, kSmall));
}

TEST(RunFaults, NonFiniteStateStopsTheRunNamingTimeAndQuantity) {
  const auto c = sail::parseScenario(scenario(kPaper30, 6, "controllers: [none]\n"), "s.yaml", ".");
  const sail::ModalModel model = sail::readModalModel(kPaper30);
  sail::Simulation sim(c, model, "none", kPaper30);
  sim.initialize();
  ASSERT_EQ(sim.advanceTo(1.5), sail::RunStatus::Completed);
  // FlexibleSail::setEta refuses NaN, so the modal block of the State is written directly.
  sim.modifyState([&](SimTK::State& s) { s.updZ()[2] = std::numeric_limits<double>::quiet_NaN(); });
  try {
    sim.advanceTo(3.0);
    FAIL() << "a NaN modal coordinate went unnoticed";
  } catch (const sail::NumericalFailure& e) {
    EXPECT_THAT(e.what(), HasSubstr("t = 1.5 s"));
    EXPECT_THAT(e.what(), HasSubstr("modal"));
  }
}

// ---- item 12: modes 0, duplicate controllers, k = 0, --modes too large ----------------------

TEST(RunFaults, RigidBodyOnlyRunsWithEveryController) {
  const fs::path d = scratch();
  const auto c = sail::parseScenario(
      scenario(kPaper30, 0,
               "controllers: [attitude, av1, av2, none]\nsimulation: {duration_s: 2}\n"
               "output: {interval_s: 0.5, plots: false}\n"),
      "s.yaml", ".");
  const auto results = sail::runScenario(c, (d / "o").string());
  ASSERT_EQ(results.size(), 4u);
  for (const auto& r : results) {
    EXPECT_EQ(r.status, sail::RunStatus::Completed) << r.controller << ": " << r.reason;
    EXPECT_EQ(checkCompleteCsv(d / "o" / r.controller / "timeseries.csv"), 5) << r.controller;
    EXPECT_EQ(sail::readStateHistory((d / "o" / r.controller / "states.h5").string()).info.modes,
              0);
  }
}

TEST(RunFaults, ModesBeyondTheModelAreRefusedBeforeTheRun) {
  const fs::path d = scratch();
  writeFile(d / "s.yaml", scenario(kPaper30, 4, "controllers: [av1]\n"));
  EXPECT_EQ(
      run("sail_run " + (d / "s.yaml").string() + " --out " + (d / "o").string() + " --modes 31",
          d / "log.txt"),
      2);
  const std::string log = slurp(d / "log.txt");
  EXPECT_THAT(log, HasSubstr("model.modes"));
  EXPECT_THAT(log, HasSubstr("31"));
  EXPECT_THAT(log, HasSubstr("30 modes"));
  EXPECT_FALSE(fs::exists(d / "o"));
}

// Issue 24: with parallel runs, what the runs would each refuse is checked in the parent
// first: exit 2 with the same message as --jobs 1, no process started, nothing left behind.
TEST(RunFaults, ParallelRunsCheckTheModelInTheParentFirst) {
  const fs::path d = scratch();
  writeFile(d / "s.yaml", scenario(kPaper30, 4, "controllers: [av1, av2]\n"));
  const std::string base = "sail_run " + (d / "s.yaml").string() + " --out " + (d / "o").string();
  EXPECT_EQ(run(base + " --jobs 2 --modes 31", d / "modes.txt"), 2);
  const std::string modes = slurp(d / "modes.txt");
  EXPECT_THAT(modes, AllOf(HasSubstr("model.modes"), HasSubstr("31"), HasSubstr("30 modes")));
  EXPECT_THAT(modes, Not(HasSubstr("runs:")));  // no run process was started
  EXPECT_FALSE(fs::exists(d / "o"));
  // A model file that is not there: key, value as given, resolved path and folder.
  EXPECT_EQ(run(base + " --jobs 2 --set model.file=no/such.h5", d / "missing.txt"), 2);
  EXPECT_THAT(slurp(d / "missing.txt"),
              AllOf(HasSubstr("key 'model.file' = 'no/such.h5'"),
                    HasSubstr("relative to the working directory " + fs::current_path().string()),
                    HasSubstr("no such file: " + (fs::current_path() / "no/such.h5").string())));
  EXPECT_FALSE(fs::exists(d / "o"));
  writeFile(d / "t.yaml", "name: r\nmodel: {sail: ../sails/none.yaml}\ncontrollers: [av1, av2]\n");
  EXPECT_EQ(run("sail_run " + (d / "t.yaml").string() + " --jobs 2 --out " + (d / "o").string(),
                d / "sail.txt"),
            2);
  EXPECT_THAT(slurp(d / "sail.txt"),
              AllOf(HasSubstr("key 'model.sail' = '../sails/none.yaml'"),
                    HasSubstr("relative to its folder " + d.string()),
                    HasSubstr("no such file: " + (d.parent_path() / "sails/none.yaml").string())));
  EXPECT_FALSE(fs::exists(d / "o"));
}

// Issue 24: a job leaves no lock file, no hidden logs and no empty plots/ behind.
TEST(RunFaults, ParallelJobLeavesNoLockLogsOrEmptyFolders) {
  const fs::path d = scratch();
  writeFile(d / "s.yaml", scenario(kPaper30, 2,
                                   "controllers: [av1, none]\nsimulation: {duration_s: 2}\n"
                                   "output: {plots: false, states: false}\n"));
  ASSERT_EQ(run("sail_run " + (d / "s.yaml").string() + " --jobs 2 --out " + (d / "o").string(),
                d / "log.txt"),
            0)
      << slurp(d / "log.txt");
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(d / "o")) names.push_back(e.path().filename());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"av1", "none"}));
  EXPECT_TRUE(fs::exists(d / "o" / "av1" / "run.log"));
  const nlohmann::json s = nlohmann::json::parse(slurp(d / "o" / "av1" / "summary.json"));
  EXPECT_FALSE(s["settled"].get<bool>());  // 2 s into a 105 deg maneuver
  EXPECT_TRUE(s["settling_time_s"].is_null());
  EXPECT_EQ(s["software"]["git_revision"].get<std::string>().empty(), false);
}

// ---- items 2 (sail_run side), 6 and 14.3: the model cache ---------------------------------

namespace {
std::string sailScenario(const fs::path& cache, const std::string& sail) {
  return "name: r\nmodel: {sail: " + sail + ", export_modes: 12, modes: 4, cache_dir: \"" +
         cache.string() +
         "\"}\ncontrollers: [av1]\nsimulation: {duration_s: 1}\n"
         "output: {plots: false}\n";
}
int countOf(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}
}  // namespace

TEST(ModelCache, ConcurrentRunsExportOnceAndReuse) {
  const fs::path d = scratch();
  const fs::path cache = d / "it's the cache";  // a quote in the path broke the shell command
  writeFile(d / "s.yaml", sailScenario(cache, kSmallSail));
  std::vector<pid_t> pids;
  for (int i = 0; i < 3; ++i)
    pids.push_back(
        spawn({(d / "s.yaml").string(), "--out", (d / ("o" + std::to_string(i))).string()},
              d / ("log" + std::to_string(i) + ".txt")));
  std::string logs;
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(waitExit(pids[i]), 0) << slurp(d / ("log" + std::to_string(i) + ".txt"));
    logs += slurp(d / ("log" + std::to_string(i) + ".txt"));
  }
  EXPECT_EQ(countOf(logs, "model: exporting"), 1) << logs;
  EXPECT_EQ(countOf(logs, "model: using cached"), 2) << logs;
  int entries = 0;
  for (const auto& e : fs::directory_iterator(cache)) entries += e.path().extension() == ".h5";
  EXPECT_EQ(entries, 1);
  EXPECT_THAT(leftovers(cache), ::testing::IsEmpty());
}

TEST(ModelCache, CorruptEntryIsReportedAndExportedAgain) {
  const fs::path d = scratch();
  const fs::path cache = d / "cache";
  writeFile(d / "s.yaml", sailScenario(cache, kSmallSail));
  ASSERT_EQ(
      run("sail_run " + (d / "s.yaml").string() + " --out " + (d / "o").string(), d / "1.log"), 0);
  fs::path entry;
  for (const auto& e : fs::directory_iterator(cache))
    if (e.path().extension() == ".h5") entry = e.path();
  ASSERT_FALSE(entry.empty());
  fs::resize_file(entry, 4096);  // a truncated file (a crash of an older exporter, a full disk)
  ASSERT_EQ(
      run("sail_run " + (d / "s.yaml").string() + " --out " + (d / "o").string(), d / "2.log"), 0)
      << slurp(d / "2.log");
  const std::string log = slurp(d / "2.log");
  EXPECT_THAT(log, HasSubstr("the cached model " + entry.string() + " is unreadable"));
  EXPECT_THAT(log, HasSubstr("model: exporting"));
  EXPECT_NO_THROW(sail::readModalModel(entry.string()));
}

TEST(ModelCache, KeyCoversSailTextOptionsAndVersionsNotTheExporter) {
  const fs::path d = scratch();
  writeFile(d / "a.yaml", "membrane: {divisions: 6}\nboom: {elements: 6}\n");
  writeFile(d / "b.yaml", "membrane: {divisions: 8}\nboom: {elements: 6}\n");
  auto cfg = [&](const std::string& sail, int exportModes) {
    return sail::parseScenario("model: {sail: " + (d / sail).string() + ", export_modes: " +
                                   std::to_string(exportModes) + ", modes: 4}\n",
                               "s.yaml", ".");
  };
  EXPECT_EQ(sail::modelCacheKey(cfg("a.yaml", 12)), sail::modelCacheKey(cfg("a.yaml", 12)));
  EXPECT_NE(sail::modelCacheKey(cfg("a.yaml", 12)), sail::modelCacheKey(cfg("b.yaml", 12)));
  EXPECT_NE(sail::modelCacheKey(cfg("a.yaml", 12)), sail::modelCacheKey(cfg("a.yaml", 13)));
  // The same sail written in another style, with a comment (sail_sweep writes the source path
  // into one), is the same model; a changed value is not.
  writeFile(d / "c.yaml",
            "# resolved from /somewhere/else\nmembrane:\n  divisions: 6\nboom: {elements: 6}\n");
  writeFile(d / "e.yaml", "membrane: {divisions: 6}\nboom: {elements: 7}\n");
  EXPECT_EQ(sail::modelCacheKey(cfg("a.yaml", 12)), sail::modelCacheKey(cfg("c.yaml", 12)));
  EXPECT_NE(sail::modelCacheKey(cfg("a.yaml", 12)), sail::modelCacheKey(cfg("e.yaml", 12)));
  // A model written by another FEM version or another file-contract version is not reused.
  const sail::ModelVersions now = sail::currentModelVersions();
  EXPECT_EQ(sail::modelCacheKey(cfg("a.yaml", 12)), sail::modelCacheKey(cfg("a.yaml", 12), now));
  EXPECT_NE(sail::modelCacheKey(cfg("a.yaml", 12), now),
            sail::modelCacheKey(cfg("a.yaml", 12), {now.schema, now.fem + 1}));
  EXPECT_NE(sail::modelCacheKey(cfg("a.yaml", 12), now),
            sail::modelCacheKey(cfg("a.yaml", 12), {now.schema + 1, now.fem}));
}

// Issue 13: the edge cords are part of the sail file, so switching them on or changing one of
// their values is another cache entry.
TEST(ModelCache, KeyCoversTheEdgeCords) {
  const fs::path d = scratch();
  const std::string base = "membrane: {divisions: 6}\nboom: {elements: 6}\n";
  writeFile(d / "none.yaml", base);
  writeFile(d / "on.yaml", base + "edge_cord: {enabled: true, tension: 0.5}\n");
  writeFile(d / "t.yaml", base + "edge_cord: {enabled: true, tension: 0.6}\n");
  writeFile(d / "sl.yaml",
            base + "edge_cord: {enabled: true, tension: 0.5, attachment: sliding}\n");
  auto key = [&](const std::string& sail) {
    return sail::modelCacheKey(sail::parseScenario(
        "model: {sail: " + (d / sail).string() + ", export_modes: 12, modes: 4}\n", "s.yaml", "."));
  };
  const std::set<std::string> keys{key("none.yaml"), key("on.yaml"), key("t.yaml"), key("sl.yaml")};
  EXPECT_EQ(keys.size(), 4u);
}

TEST(ModelCache, ExportErrorGivesTheRealReason) {
  const fs::path d = scratch();
  writeFile(d / "bad.yaml", "membrane: {divisions: 6, youngs_modulus: -1}\n");
  writeFile(d / "s.yaml", sailScenario(d / "cache", (d / "bad.yaml").string()));
  EXPECT_NE(
      run("sail_run " + (d / "s.yaml").string() + " --out " + (d / "o").string(), d / "log.txt"),
      0);
  const std::string log = slurp(d / "log.txt");
  EXPECT_THAT(log, HasSubstr("youngs_modulus"));
  EXPECT_THAT(log, Not(HasSubstr("exit ")));
  EXPECT_THAT(leftovers(d / "cache"), ::testing::IsEmpty());
}
