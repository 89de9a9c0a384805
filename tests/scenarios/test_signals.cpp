// Interrupts without wall-clock timing, on the real paper sail (30-mode model of the
// scenarios.export_model fixture):
// - a real SIGTERM or SIGINT sent to sail_run once its time series has reached a set
//   simulated time (the parent watches the rows, so the signal always lands mid-run, however
//   loaded the machine): the run is published as interrupted, complete and consistent, and
//   the remaining controllers do not start;
// - an interrupt requested at a simulated time (requestInterruptAt) stops runScenario there;
// - runScenario restores the SIGINT/SIGTERM handlers it found, also when it throws.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "sail/render/state_history.h"
#include "sail/scenarios/run_status.h"
#include "sail/scenarios/scenario_config.h"
#include "sail/scenarios/scenario_runner.h"
#include "sail_test_scratch.h"

namespace fs = std::filesystem;

namespace {

const std::string kModel = std::string(SAIL_BINARY_DIR) + "/tests/scenario_paper_30.h5";

std::string scenarioText(const std::string& extra) {
  return "name: signals\nmodel: {file: " + kModel + ", modes: 30}\n" + extra;
}

nlohmann::json readJson(const fs::path& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  return nlohmann::json::parse(in);
}

// Times of the complete data rows of a time-series file (header and comments skipped).
std::vector<double> rowTimes(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  std::vector<double> t;
  std::size_t start = 0;
  for (std::size_t nl; (nl = text.find('\n', start)) != std::string::npos; start = nl + 1) {
    const std::string line = text.substr(start, nl - start);
    if (line.empty() || !(std::isdigit(static_cast<unsigned char>(line[0])) || line[0] == '-'))
      continue;
    t.push_back(std::stod(line.substr(0, line.find(','))));
  }
  return t;
}

// Largest simulated time written so far by any time series under \p dir (whatever name the
// runner gives the file while it is being written).
double progress(const fs::path& dir) {
  double t = -1;
  std::error_code ec;
  for (fs::recursive_directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (it->path().filename().string().rfind("timeseries.csv", 0) != 0) continue;
    for (double x : rowTimes(it->path())) t = std::max(t, x);
  }
  return t;
}

pid_t spawn(const std::vector<std::string>& args, const fs::path& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return pid;
}

void signalAtSimulatedTime(int sig, const std::string& name) {
  const sail::test::ScratchDir dir(name);
  const fs::path file = dir / "s.yaml";
  // Endless first run, rows every 0.05 s (the series is flushed every 200 rows = 10 s).
  std::ofstream(file) << scenarioText(
      "controllers: [attitude, av1]\nsimulation: {duration_s: 1.0e6}\n"
      "output: {interval_s: 0.05, plots: false}\n");
  const fs::path out = dir / "run";
  // --jobs 1: the sequential path (the parallel one has its own test in test_scenario_run).
  const pid_t pid = spawn({std::string(SAIL_BINARY_DIR) + "/bin/sail_run", file.string(), "--jobs",
                           "1", "--out", out.string()},
                          dir / "log.txt");
  ASSERT_GT(pid, 0);
  const double tSignal = 20.0;  // [s] simulated
  int status = 0;
  bool exited = false;
  // Safety net only (never reached on a working build): 10 min for 20 simulated seconds.
  const auto giveUp = std::chrono::steady_clock::now() + std::chrono::minutes(10);
  while (progress(out) < tSignal) {
    if (::waitpid(pid, &status, WNOHANG) == pid) {
      exited = true;
      break;
    }
    if (std::chrono::steady_clock::now() > giveUp) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      FAIL() << "sail_run made no progress to t = " << tSignal << " s";
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_FALSE(exited) << "sail_run ended before the signal; see " << (dir / "log.txt");
  ASSERT_EQ(::kill(pid, sig), 0);
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  // Handled (not killed by the signal), reported as not completed: exit status 1.
  ASSERT_TRUE(WIFEXITED(status)) << "terminated by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 1);
  const fs::path run = out / "attitude";
  const auto j = readJson(run / "summary.json");
  EXPECT_EQ(j["status"], "interrupted");
  EXPECT_TRUE(j.contains("reason"));
  const std::vector<double> t = rowTimes(run / "timeseries.csv");
  ASSERT_GT(t.size(), 2u);
  EXPECT_GE(t.back(), tSignal);
  EXPECT_NEAR(j["sim_time_s"].get<double>(), t.back(), 1e-9);
  for (std::size_t k = 1; k + 1 < t.size(); ++k) ASSERT_NEAR(t[k] - t[k - 1], 0.05, 1e-9) << k;
  EXPECT_LE(t.back() - t[t.size() - 2], 0.05 + 1e-9);
  EXPECT_FALSE(fs::exists(run / "timeseries.csv.partial"));
  EXPECT_FALSE(fs::exists(out / "av1"));  // the remaining run did not start
}

std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// summary.json without what a restart changes by nature (docs/checkpoints.md).
nlohmann::json comparableSummary(nlohmann::json j) {
  for (const char* k : {"wall_time_s", "sim_seconds_per_wall_second", "resumes"}) j.erase(k);
  for (const char* k : {"wall_time_s", "realizations", "events_handled"})
    j["integrator_statistics"].erase(k);
  return j;
}

int gTestSignals = 0;
extern "C" void testHandler(int) { ++gTestSignals; }

struct Handlers {
  struct sigaction intr {
  }, term{};
};
Handlers currentHandlers() {
  Handlers h;
  ::sigaction(SIGINT, nullptr, &h.intr);
  ::sigaction(SIGTERM, nullptr, &h.term);
  return h;
}

}  // namespace

TEST(Signals, SigtermAtASimulatedTimeInterruptsTheRun) { signalAtSimulatedTime(SIGTERM, ""); }

TEST(Signals, SigintAtASimulatedTimeInterruptsTheRun) { signalAtSimulatedTime(SIGINT, ""); }

// A real SIGTERM at an arbitrary point of an av1 run with checkpoints, then `sail_run
// --resume`: the published run is byte for byte the uninterrupted one (time series, states.h5)
// and its summary the same but for wall times and the restart's own work counters.
TEST(Signals, SigtermThenResumeGivesTheUninterruptedRun) {
  const sail::test::ScratchDir dir;
  const fs::path file = dir / "s.yaml";
  std::ofstream(file) << "name: resume\nmodel: {file: " << kModel << ", modes: 6}\n"
                      << "controllers: [av1]\nsimulation: {duration_s: 2000}\n"
                      << "output: {interval_s: 0.1, plots: false, checkpoint_interval_s: 100}\n";
  const std::string exe = std::string(SAIL_BINARY_DIR) + "/bin/sail_run";
  auto runToEnd = [&](const std::vector<std::string>& args, const fs::path& log) {
    const pid_t pid = spawn(args, log);
    int status = 0;
    EXPECT_EQ(::waitpid(pid, &status, 0), pid);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  };
  ASSERT_EQ(runToEnd({exe, file.string(), "--no-render", "--out", (dir / "full").string()},
                     dir / "full.txt"),
            0);
  const fs::path out = dir / "part";
  const pid_t pid =
      spawn({exe, file.string(), "--no-render", "--out", out.string()}, dir / "part.txt");
  int status = 0;
  while (progress(out) < 30.0) {  // signalled once 30 simulated seconds are on disk
    ASSERT_NE(::waitpid(pid, &status, WNOHANG), pid) << "sail_run ended before the signal";
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(::kill(pid, SIGTERM), 0);
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);
  const fs::path run = out / "av1";
  ASSERT_EQ(readJson(run / "summary.json")["status"], "interrupted");
  ASSERT_TRUE(fs::exists(run / "checkpoint.json"));
  ASSERT_EQ(
      runToEnd({exe, file.string(), "--no-render", "--resume", run.string()}, dir / "res.txt"), 0)
      << readText(dir / "res.txt");
  EXPECT_EQ(readText(dir / "full" / "av1" / "timeseries.csv"), readText(run / "timeseries.csv"));
  const sail::StateHistory ha =
      sail::readStateHistory((dir / "full" / "av1" / "states.h5").string());
  const sail::StateHistory hb = sail::readStateHistory((run / "states.h5").string());
  ASSERT_EQ(ha.numRows(), hb.numRows());
  EXPECT_TRUE((ha.time.array() == hb.time.array()).all() && (ha.q.array() == hb.q.array()).all() &&
              (ha.u.array() == hb.u.array()).all() && (ha.eta.array() == hb.eta.array()).all() &&
              (ha.etaDot.array() == hb.etaDot.array()).all() &&
              (ha.alpha.array() == hb.alpha.array()).all());
  const auto a = readJson(dir / "full" / "av1" / "summary.json"),
             b = readJson(run / "summary.json");
  EXPECT_EQ(comparableSummary(a), comparableSummary(b));
  EXPECT_EQ(b["resumes"], 1);
  // A second --resume of the completed run is refused (exit 2), and changes nothing.
  const std::string csv = readText(run / "timeseries.csv");
  EXPECT_EQ(runToEnd({exe, file.string(), "--resume", run.string()}, dir / "again.txt"), 2);
  EXPECT_NE(readText(dir / "again.txt").find("completed"), std::string::npos);
  EXPECT_EQ(readText(run / "timeseries.csv"), csv);

  // SIGKILL once a periodic checkpoint (100 s) exists: nothing is published, the staging
  // folder keeps the checkpoint and the rows it counts; --resume continues from there.
  const fs::path killedOut = dir / "killed";
  const pid_t victim =
      spawn({exe, file.string(), "--no-render", "--out", killedOut.string()}, dir / "killed.txt");
  while (progress(killedOut) < 250.0) {  // two periodic checkpoints are behind
    ASSERT_NE(::waitpid(victim, &status, WNOHANG), victim) << "sail_run ended before SIGKILL";
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(::kill(victim, SIGKILL), 0);
  ASSERT_EQ(::waitpid(victim, &status, 0), victim);
  EXPECT_FALSE(fs::exists(killedOut / "av1"));
  ASSERT_EQ(runToEnd({exe, file.string(), "--no-render", "--resume", (killedOut / "av1").string()},
                     dir / "res_killed.txt"),
            0)
      << readText(dir / "res_killed.txt");
  EXPECT_NE(readText(dir / "res_killed.txt").find("killed run"), std::string::npos);
  EXPECT_EQ(readText(dir / "full" / "av1" / "timeseries.csv"),
            readText(killedOut / "av1" / "timeseries.csv"));
  const sail::StateHistory hk = sail::readStateHistory((killedOut / "av1" / "states.h5").string());
  ASSERT_EQ(ha.numRows(), hk.numRows());
  EXPECT_TRUE((ha.q.array() == hk.q.array()).all() && (ha.eta.array() == hk.eta.array()).all());
  EXPECT_EQ(comparableSummary(a), comparableSummary(readJson(killedOut / "av1" / "summary.json")));
  for (const auto& e : fs::directory_iterator(killedOut))  // the killed run's folder is gone
    EXPECT_EQ(e.path().filename().string().find(".av1."), std::string::npos) << e.path();
}

TEST(Signals, InterruptAtSimulatedTimeAndHandlersRestored) {
  const sail::test::ScratchDir dir;
  const Handlers before = currentHandlers();
  struct sigaction mine {};
  mine.sa_handler = testHandler;
  sigemptyset(&mine.sa_mask);
  ASSERT_EQ(::sigaction(SIGINT, &mine, nullptr), 0);
  ASSERT_EQ(::sigaction(SIGTERM, &mine, nullptr), 0);

  sail::clearInterrupt();
  sail::requestInterruptAt(1.5);
  const auto c = sail::parseScenario(
      scenarioText("controllers: [attitude, av1]\nsimulation: {duration_s: 10}\n"
                   "output: {interval_s: 0.25, plots: false, states: false}\n"),
      "interrupt.yaml", ".");
  const auto results = sail::runScenario(c, (dir / "run").string());
  ASSERT_EQ(results.size(), 1u);  // av1 did not start
  EXPECT_EQ(results[0].status, sail::RunStatus::Interrupted) << results[0].reason;
  // Stopped inside the step that reached 1.5 s: the last row is the one at or before it.
  EXPECT_GE(results[0].simTime, 1.25 - 1e-9);
  EXPECT_LE(results[0].simTime, 1.5 + 1e-9);
  const auto j = readJson(dir / "run" / "attitude" / "summary.json");
  EXPECT_EQ(j["status"], "interrupted");
  sail::clearInterrupt();

  // Our handlers are back, and a signal now reaches them, not the runner's.
  Handlers after = currentHandlers();
  EXPECT_EQ(after.intr.sa_handler, testHandler);
  EXPECT_EQ(after.term.sa_handler, testHandler);
  ::raise(SIGTERM);
  ::raise(SIGINT);
  EXPECT_EQ(gTestSignals, 2);
  EXPECT_FALSE(sail::interruptRequested());

  // Also when the run throws (no such model file).
  const auto bad = sail::parseScenario(
      "name: bad\nmodel: {file: " + (dir / "none.h5").string() + "}\ncontrollers: [attitude]\n",
      "bad.yaml", ".");
  EXPECT_ANY_THROW(sail::runScenario(bad, (dir / "bad").string()));
  after = currentHandlers();
  EXPECT_EQ(after.intr.sa_handler, testHandler);
  EXPECT_EQ(after.term.sa_handler, testHandler);

  ::sigaction(SIGINT, &before.intr, nullptr);
  ::sigaction(SIGTERM, &before.term, nullptr);
}
