// sail_sweep end to end on the third fault campaign's study cases (issue 27, items 1-7;
// docs/reliability.md, "Third campaign (issue 27)"): refused plans exit 2 and write nothing, a
// replaced model file is refused between invocations (and by Slurm tasks), a corrupt
// result.json is named by collect, status and resume, a second sail_sweep on a study folder is
// refused naming the holder, and `kill -9` of sail_sweep leaves no sail_run behind while a
// resume skips the runs a live sail_run still runs.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <set>
#include <thread>

#include "study_test_util.h"

using namespace studytest;

namespace {

const std::string kPaper =
    (fs::path(SAIL_SOURCE_DIR) / "scenarios/configs/paper_maneuver.yaml").string();

#define EXPECT_HAS(text, part) EXPECT_NE(std::string(text).find(part), std::string::npos) << (text)

// A base scenario on a model file that is never loaded (the tests plan only).
void writeFakeModelStudy(const fs::path& d, const std::string& body) {
  if (!fs::exists(d / "m.h5")) writeText(d / "m.h5", "model bytes, version 1");
  writeText(d / "base.yaml",
            "name: b\nmodel: {file: m.h5, modes: 2}\ncontrollers: [av1, av2]\n"
            "simulation: {duration_s: 10}\n");
  writeText(d / "study.yaml", "name: fake\nscenario: base.yaml\n" + body);
}

// The start time of a live process, 0 if it is gone or a zombie (/proc/<pid>/stat).
bool alive(long pid) {
  const std::string stat = readText("/proc/" + std::to_string(pid) + "/stat");
  const auto close = stat.rfind(')');
  if (close == std::string::npos) return false;
  const char state = stat.size() > close + 2 ? stat[close + 2] : '?';
  return state != 'Z' && state != 'X' && state != 'x';
}

// The process has a SIGTERM handler (/proc/<pid>/status, SigCgt).
bool catchesSigterm(long pid) {
  std::istringstream in(readText("/proc/" + std::to_string(pid) + "/status"));
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("SigCgt:", 0) == 0)
      return (std::stoull(line.substr(7), nullptr, 16) >> (SIGTERM - 1)) & 1u;
  return false;
}

// Waits for \p ok (checked every 100 ms); false after \p limit (a failure, not a measurement).
template <class F>
bool waitFor(F ok, std::chrono::seconds limit) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (!ok()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return true;
}

// The sail_run pid of a run's running marker (0 if none yet).
long markerRunPid(const fs::path& runDir) {
  try {
    const nlohmann::json j = nlohmann::json::parse(readText(runDir / "running"));
    return j.value("sail_run_pid", 0L);
  } catch (const std::exception&) {
    return 0;
  }
}

// Processes this test started or found, killed at the end whatever happens.
struct Reaper {
  std::set<long> pids;
  ~Reaper() {
    for (long p : pids) {
      ::kill(static_cast<pid_t>(p), SIGCONT);
      ::kill(static_cast<pid_t>(p), SIGKILL);
    }
  }
};

}  // namespace

TEST(StudyFaultsCli, RefusedPlansExitTwoAndWriteNothing) {
  const fs::path d = scratch("faults_refused");
  // monte_carlo.runs: 10000000 with --plan-only used to write 30 000 run folders in 20 s.
  writeFakeModelStudy(d, "monte_carlo: {runs: 10000000}\n");
  Cmd r = sh(sweep() + " " + q(d / "study.yaml") + " --plan-only --out " + q(d / "out"));
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_HAS(r.out, "2 grid points x 10000000 samples = 20000000 runs");
  EXPECT_HAS(r.out, "would take about");
  EXPECT_HAS(r.out, "pass --allow-large");
  EXPECT_FALSE(fs::exists(d / "out"));
  r = sh(sweep() + " " + q(d / "study.yaml") + " --plan-only --allow-large --out " + q(d / "out"));
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_HAS(r.out, "more than 10000000 runs");
  EXPECT_FALSE(fs::exists(d / "out"));
  // Three axes of 1300 values: SIGSEGV (int overflow) and an empty runs/ before.
  std::string grid = "grid:\n";
  for (const char* key : {"gains.k", "gains.k_prime", "control.rate_hz"}) {
    grid += std::string("  ") + key + ": [";
    for (int i = 0; i < 1300; ++i) grid += (i ? ", " : "") + std::to_string(1 + i);
    grid += "]\n";
  }
  writeFakeModelStudy(d, grid);
  r = sh(sweep() + " " + q(d / "study.yaml") + " --out " + q(d / "out"));
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_HAS(r.out, "= 4394000000 runs");
  EXPECT_FALSE(fs::exists(d / "out"));
  // A duplicate key.
  writeFakeModelStudy(d, "monte_carlo: {runs: 2, runs: 50}\n");
  r = sh(sweep() + " " + q(d / "study.yaml") + " --plan-only --out " + q(d / "out"));
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_HAS(r.out, "study.yaml: duplicate key 'monte_carlo.runs'");
  EXPECT_FALSE(fs::exists(d / "out"));
  // name: ".." used to write the study into the working directory (out/..), over a study.yaml.
  fs::create_directories(d / "work");
  writeText(d / "work" / "study.yaml", "the user's own file\n");
  writeFakeModelStudy(d, "");
  writeText(d / "dots.yaml", "name: \"..\"\nscenario: base.yaml\n");
  r = sh("cd " + q(d / "work") + " && " + sweep() + " ../dots.yaml --plan-only");
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_HAS(r.out, "key 'name' = '..': must be a non-empty folder name");
  EXPECT_EQ(readText(d / "work" / "study.yaml"), "the user's own file\n");
  EXPECT_FALSE(fs::exists(d / "work" / "out"));
  EXPECT_FALSE(fs::exists(d / "work" / "plan.json"));
  // A newline in the name used to inject keys into every run's scenario.
  writeText(d / "nl.yaml", "name: \"x\\ngains: {k: 0.5}\\n#\"\nscenario: base.yaml\n");
  r = sh("cd " + q(d / "work") + " && " + sweep() + " ../nl.yaml --plan-only");
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_HAS(r.out, "control character (\\n)");
  EXPECT_FALSE(fs::exists(d / "work" / "out"));
}

TEST(StudyFaultsCli, ReplacedModelFileIsRefusedBetweenInvocationsAndByTasks) {
  const fs::path d = scratch("faults_model_file");
  writeFakeModelStudy(d, "");
  const std::string cmd =
      sweep() + " " + q(d / "study.yaml") + " --plan-only --out " + q(d / "out");
  Cmd r = sh(cmd);
  ASSERT_EQ(r.rc, 0) << r.out;
  const auto planTime = fs::last_write_time(d / "out" / "plan.json");
  writeText(d / "m.h5", "model bytes, version 2: another sail");
  r = sh(cmd);
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_HAS(r.out, "the model file " + (d / "m.h5").string() +
                        " changed since this study folder was made");
  EXPECT_EQ(fs::last_write_time(d / "out" / "plan.json"), planTime);
  // A Slurm array task started after the replacement refuses to run too.
  writeText(d / "tasks.txt", "0 1\n");
  r = sh(sweep() + " run-task " + q(d / "out") + " --tasks " + q(d / "tasks.txt") + " --task 0");
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_HAS(r.out, (d / "m.h5").string());
  EXPECT_FALSE(fs::exists(d / "out" / "runs" / "00000" / "result.json"));
  writeText(d / "m.h5", "model bytes, version 1");
  r = sh(cmd);
  EXPECT_EQ(r.rc, 0) << r.out;
}

TEST(StudyFaultsCli, CorruptResultIsNamedByCollectStatusAndResume) {
  const fs::path d = scratch("faults_corrupt_result");
  writeFakeModelStudy(d, "");
  const std::string cmd =
      sweep() + " " + q(d / "study.yaml") + " --plan-only --out " + q(d / "out");
  ASSERT_EQ(sh(cmd).rc, 0);
  const fs::path runs = d / "out" / "runs";
  writeText(runs / "00000" / "result.json",
            "{\"index\": 0, \"status\": \"completed\", \"wall_time_s\": 2, \"metrics\": {}}\n");
  writeText(runs / "00001" / "result.json", "{\"index\": 1, \"status\": \"compl");  // torn
  const std::string file = (runs / "00001" / "result.json").string();
  Cmd r = sh(sweep() + " collect " + q(d / "out") + " --no-plots");
  EXPECT_EQ(r.rc, 1) << r.out;
  EXPECT_HAS(r.out, "run 1: unreadable result: " + file + ": not valid JSON");
  const CsvTable t = readCsvTable(d / "out" / "study.csv");
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows[0][t.col("status")], "completed");
  EXPECT_EQ(t.rows[1][t.col("status")], "unreadable");
  EXPECT_HAS(t.rows[1][t.col("reason")], file + ": not valid JSON");
  r = sh(sweep() + " status " + q(d / "out"));
  EXPECT_EQ(r.rc, 0) << r.out;
  EXPECT_HAS(r.out, "1 completed, 0 failed, 0 running, 0 not run, 1 with an unreadable result");
  EXPECT_HAS(r.out, file);
  r = sh(cmd);
  EXPECT_EQ(r.rc, 0) << r.out;
  EXPECT_HAS(r.out, "note: run 1: " + file + ": not valid JSON");
  EXPECT_HAS(r.out, "2 runs (2 grid points x 1 samples), 1 to run");
}

TEST(StudyFaultsCli, LockedFolderRefusedAndKilledSweepLeavesNoRunBehind) {
  const fs::path d = scratch("faults_lock_kill");
  // Two runs on two sails (so that both start at once), long enough to be killed while running.
  writeText(d / "study.yaml",
            "name: long\nscenario: " + kPaper +
                "\n"
                "set: {model.export_modes: 6, model.modes: 6, control.rate_hz: 1, "
                "simulation.duration_s: 1000000, output.interval_s: 2, sail.boom.elements: 8}\n"
                "grid:\n  controllers: [av1]\n  sail.membrane.divisions: [8, 10]\n");
  const fs::path out = d / "out", log = d / "sweep.log";
  Reaper reaper;
  // The orphaned sail_run children come to this process (not to init), and sail_sweep gets a
  // process group of its own: then that group is never orphaned, and the kernel does not send
  // SIGHUP + SIGCONT to the child stopped below when its parent dies.
  ASSERT_EQ(::prctl(PR_SET_CHILD_SUBREAPER, 1), 0);
  const pid_t sweepPid = ::fork();
  ASSERT_GE(sweepPid, 0);
  if (sweepPid == 0) {
    ::setpgid(0, 0);
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    const std::string tool = bin("sail_sweep"), study = (d / "study.yaml").string(),
                      o = out.string();
    ::execl(tool.c_str(), "sail_sweep", study.c_str(), "--jobs", "2", "--out", o.c_str(), nullptr);
    _exit(127);
  }
  reaper.pids.insert(sweepPid);
  const fs::path run0 = out / "runs" / "00000", run1 = out / "runs" / "00001";
  ASSERT_TRUE(waitFor([&] { return markerRunPid(run0) > 0 && markerRunPid(run1) > 0; },
                      std::chrono::seconds(300)))
      << readText(log);
  const long child0 = markerRunPid(run0), child1 = markerRunPid(run1);
  reaper.pids.insert(child0);
  reaper.pids.insert(child1);
  ASSERT_TRUE(alive(child0) && alive(child1));

  // A second sail_sweep on the same folder: exit 2, naming the holder; it changes nothing.
  const Cmd second = sh(sweep() + " " + q(d / "study.yaml") + " --plan-only --out " + q(out));
  EXPECT_EQ(second.rc, 2) << second.out;
  EXPECT_HAS(second.out,
             "study folder " + out.string() + " in use by pid " + std::to_string(sweepPid));
  EXPECT_EQ(markerRunPid(run0), child0);

  // Run 1's sail_run is stopped, so that it outlives its parent for a while; then kill -9. (Only
  // once it handles SIGTERM: a SIGTERM without a handler kills even a stopped process.)
  ASSERT_TRUE(waitFor([&] { return catchesSigterm(child1); }, std::chrono::seconds(300)));
  ASSERT_EQ(::kill(static_cast<pid_t>(child1), SIGSTOP), 0);
  ASSERT_EQ(::kill(sweepPid, SIGKILL), 0);
  int st = 0;
  ASSERT_EQ(::waitpid(sweepPid, &st, 0), sweepPid);
  reaper.pids.erase(sweepPid);
  // The kernel stops the children with their parent (PR_SET_PDEATHSIG): run 0's sail_run ends.
  EXPECT_TRUE(waitFor([&] { return !alive(child0); }, std::chrono::seconds(120)))
      << "sail_run pid " << child0 << " still runs after its sail_sweep was killed";

  // A resume while run 1's sail_run lives: skipped and reported, not run a second time beside it.
  Cmd resume = sh(sweep() + " " + q(d / "study.yaml") + " --plan-only --out " + q(out));
  EXPECT_EQ(resume.rc, 0) << resume.out;
  EXPECT_HAS(resume.out, "run 1 (runs/00001) is being run by sail_run pid " +
                             std::to_string(child1) + " (its sail_sweep, pid " +
                             std::to_string(sweepPid) + ", is gone)")
      << "/proc/" << child1 << "/stat: " << readText("/proc/" + std::to_string(child1) + "/stat")
      << "\nmarker: " << readText(run1 / "running");
  EXPECT_HAS(resume.out, "1 to run (1 skipped: being run by another process)");

  // Let it go on: its pending SIGTERM stops it; then both runs are to run again.
  ::kill(static_cast<pid_t>(child1), SIGCONT);
  EXPECT_TRUE(waitFor([&] { return !alive(child1); }, std::chrono::seconds(120)));
  resume = sh(sweep() + " " + q(d / "study.yaml") + " --plan-only --out " + q(out));
  EXPECT_EQ(resume.rc, 0) << resume.out;
  EXPECT_HAS(resume.out, "2 runs (2 grid points x 1 samples), 2 to run, folder");
}
