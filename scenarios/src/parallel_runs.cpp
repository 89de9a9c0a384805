#include "sail/scenarios/parallel_runs.h"

#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "sail/common/child_process.h"
#include "sail/common/errors.h"
#include "sail/common/files.h"
#include "sail/scenarios/run_folder.h"
#include "sail/scenarios/run_output.h"
#include "sail/scenarios/run_status.h"
#include "sail/scenarios/scenario_runner.h"

namespace fs = std::filesystem;

namespace sail {
namespace {

volatile std::sig_atomic_t gForward = 0;
extern "C" void onParentSignal(int sig) { gForward = sig; }

struct Child {
  std::string controller;
  std::string runDir;
  std::string log;
  pid_t pid = -1;
  bool started = false, done = false;
  int exitCode = 0;
  bool hadOldSummary = false;  // a previous result is in runDir
  std::filesystem::file_time_type oldSummaryTime{};
};

// A follow-up process (FollowUpTask) and its state in the scheduler.
struct FollowUp {
  FollowUpTask* task = nullptr;
  const Child* after = nullptr;  // the run it follows
  pid_t pid = -1;
  bool started = false, done = false;
  bool ready() const { return !started && after && after->done && after->exitCode == 0; }
};

// The progress the child printed last ("...  45%  t = ..."), or "" before the first.
std::string lastProgress(const std::string& log) {
  std::ifstream in(log, std::ios::binary);
  if (!in) return "";
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  const std::streamoff from = std::max<std::streamoff>(0, size - 4096);
  in.seekg(from);
  std::string tail((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::string best;
  std::istringstream lines(tail);
  std::string line;
  while (std::getline(lines, line)) {
    const auto pct = line.find("%  t = ");
    if (pct == std::string::npos || pct < 3) continue;
    best = line.substr(pct - 3, 4);  // e.g. " 45%"
  }
  return best;
}

// The last "frame N/M" a renderer printed ("sail_render: frame 26/167 (t = ...)"), or "".
std::string lastFrameProgress(const std::string& log) {
  std::ifstream in(log, std::ios::binary);
  if (!in) return "";
  std::string line, best;
  while (std::getline(in, line)) {
    const auto at = line.find(": frame ");
    if (at == std::string::npos) continue;
    const auto end = line.find(' ', at + 8);
    best = line.substr(at + 8, end == std::string::npos ? std::string::npos : end - at - 8);
  }
  return best;
}

pid_t spawn(const std::string& exe, const std::vector<std::string>& args, const std::string& log,
            const std::string& lockedOutDir) {
  std::vector<std::string> argv{exe};
  argv.insert(argv.end(), args.begin(), args.end());
  ProcessOptions o;
  o.outputFile = log;
  // A parent killed outright (SIGKILL) cannot forward a signal, and its lock on the output
  // folder is gone: its runs must stop too (each publishes 'interrupted'), or a new run in
  // the same folder would take its leftovers for a killed run's and remove them.
  o.deathSignal = SIGTERM;
  // The parent holds the output folder's lock for all its runs (each child writes only its
  // own controller's folder); tell the child not to take it again.
  o.environment = {"SAIL_PROGRESS_PERIOD_S=0.5",
                   std::string(kInheritedLockVariable) + "=" + lockedOutDir};
  return startProcess(argv, o);
}

}  // namespace

int availableCores() {
  cpu_set_t set;
  if (sched_getaffinity(0, sizeof(set), &set) == 0) {
    const int n = CPU_COUNT(&set);
    if (n > 0) return n;
  }
  const unsigned n = std::thread::hardware_concurrency();
  return n > 0 ? static_cast<int>(n) : 1;
}

RunSummary readRunSummary(const std::string& runDir) {
  RunSummary r;
  r.outDir = runDir;
  const std::string path = runDir + "/summary.json";
  std::ifstream in(path);
  if (!in) throw sail::IoError(path + ": cannot open file");
  const nlohmann::json j = nlohmann::json::parse(in);
  r.controller = j.value("controller", "");
  r.status = parseRunStatus(j.value("status", "failed"));
  r.reason = j.value("reason", "");
  r.modes = j.value("modes", 0);
  r.simTime = j.value("sim_time_s", 0.0);
  r.wallTime = j.value("wall_time_s", 0.0);
  r.finalAttitudeErrorDeg = j.value("final_attitude_error_deg", 0.0);
  r.settled = j.value("settled", true);
  r.settlingTime = j.contains("settling_time_s") && j["settling_time_s"].is_number()
                       ? j["settling_time_s"].get<double>()
                       : std::nan("");
  if (!std::isfinite(r.settlingTime)) r.settled = false;
  r.peakVaneRateDegS = j.value("peak_vane_rate_deg_s", 0.0);
  r.peakVaneAngleRateDegS = j.value("peak_vane_angle_rate_deg_s", 0.0);
  r.meanVaneRateDegS = j.value("mean_vane_rate_deg_s", 0.0);
  if (j.contains("residual_vibration")) {
    r.b1TipVelocityRms = j["residual_vibration"].value("b1_tip_velocity_rms_m_s", 0.0);
    r.s1VelocityRms = j["residual_vibration"].value("s1_velocity_rms_m_s", 0.0);
  }
  return r;
}

namespace {

// One child per controller, its log beside its run folder (the child publishes its folder as
// a whole, replacing it; the log moves into it when the child has finished).
std::vector<Child> planChildren(const ScenarioConfig& config, const std::string& outDir) {
  std::vector<Child> children;
  std::error_code ec;
  for (const RunController& rc : config.controllers) {
    const std::string c = toString(rc);
    Child ch;
    ch.controller = c;
    ch.runDir = (fs::path(outDir) / c).string();
    ch.log = (fs::path(outDir) / ("." + c + ".run.log")).string();
    // A child that dies before publishing leaves the older result in place: remember its
    // summary's time so that it is never read back as this run's.
    const fs::path old = fs::path(ch.runDir) / "summary.json";
    if (fs::exists(old, ec)) {
      ch.oldSummaryTime = fs::last_write_time(old, ec);
      ch.hadOldSummary = true;
    }
    children.push_back(ch);
  }
  return children;
}

// The run processes and their follow-ups, at most `jobs` at a time (runs first), with one
// progress line for all and SIGINT/SIGTERM forwarded to every started process.
class Scheduler {
 public:
  Scheduler(std::vector<Child>& children, std::vector<FollowUpTask>* tasks, int jobs,
            std::string exe, std::vector<std::string> childArgs, std::string outDir,
            std::string lockedOutDir)
      : children_(children),
        jobs_(std::max(1, jobs)),
        exe_(std::move(exe)),
        childArgs_(std::move(childArgs)),
        outDir_(std::move(outDir)),
        lockedOutDir_(std::move(lockedOutDir)),
        tty_(::isatty(2)) {
    if (!tasks) return;
    for (FollowUpTask& t : *tasks) {
      t.exitCode = -1;
      FollowUp f;
      f.task = &t;
      for (const Child& ch : children_)
        if (ch.controller == t.controller) f.after = &ch;
      followUps_.push_back(f);
    }
  }

  // Until every process has ended (or, after a signal, every started one).
  void run() {
    auto last = std::chrono::steady_clock::now() - std::chrono::hours(1);
    for (;;) {
      startWhatFits();
      if (gForward && !forwarded_) forwardSignal();
      const pid_t pid = reapOne();
      const bool all = running_ == 0 && (gForward || (next_ == children_.size() && !ready()));
      const auto now = std::chrono::steady_clock::now();
      if (all || now - last > std::chrono::milliseconds(tty_ ? 300 : 5000)) {
        last = now;
        std::cerr << (tty_ ? "\r" : "") << progressLine() << (tty_ ? "   " : "\n") << std::flush;
      }
      if (all) break;
      if (pid <= 0) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    if (tty_) std::cerr << '\n';
  }

  // After an exception: stops and waits for every process still running.
  void stopAll() {
    for (const Child& ch : children_)
      if (ch.started && !ch.done) ::kill(ch.pid, SIGTERM), ::waitpid(ch.pid, nullptr, 0);
    for (const FollowUp& f : followUps_)
      if (f.started && !f.done) ::kill(f.pid, SIGTERM), ::waitpid(f.pid, nullptr, 0);
  }

 private:
  FollowUp* ready() {
    for (FollowUp& f : followUps_)
      if (f.ready()) return &f;
    return nullptr;
  }

  // Runs first (they are the long part); a follow-up takes a slot that no run needs.
  void startWhatFits() {
    while (running_ < jobs_ && !gForward) {
      if (next_ < children_.size()) {
        Child& ch = children_[next_++];
        std::vector<std::string> args = childArgs_;
        args.insert(args.end(), {"--out", outDir_, "--set", "controllers=[" + ch.controller + "]",
                                 "--jobs", "1", "--no-render"});
        ch.pid = spawn(exe_, args, ch.log, lockedOutDir_);
        ch.started = true;
      } else if (FollowUp* f = ready()) {
        f->pid = spawn(f->task->exe, f->task->args, f->task->log, lockedOutDir_);
        f->started = true;
      } else {
        return;
      }
      ++running_;
    }
  }

  void forwardSignal() {
    for (const Child& ch : children_)
      if (ch.started && !ch.done) ::kill(ch.pid, SIGTERM);
    for (const FollowUp& f : followUps_)
      if (f.started && !f.done) ::kill(f.pid, SIGTERM);
    forwarded_ = true;
  }

  // Collects one ended process if there is one; returns its pid (<= 0: none ended).
  pid_t reapOne() {
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, WNOHANG);
    if (pid <= 0) return pid;
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    for (Child& ch : children_)
      if (ch.pid == pid) {
        ch.done = true;
        ch.exitCode = code;
        --running_;
      }
    for (FollowUp& f : followUps_)
      if (f.pid == pid) {
        f.done = true;
        f.task->exitCode = code;
        --running_;
      }
    return pid;
  }

  // "  runs:  attitude done  av1  45%  av2 waiting  frames(av1) 3/10".
  std::string progressLine() const {
    std::ostringstream line;
    line << "  runs:";
    auto state = [&](bool started, bool done, int code, const std::string& p) {
      if (!started) return std::string("waiting");
      if (done) return code == 0 ? std::string("done") : "exit " + std::to_string(code);
      return p.empty() ? std::string("starting") : p;
    };
    for (const Child& ch : children_)
      line << "  " << ch.controller << ' '
           << state(ch.started, ch.done, ch.exitCode,
                    ch.started && !ch.done ? lastProgress(ch.log) : "");
    for (const FollowUp& f : followUps_)
      if (f.started)
        line << "  " << f.task->label << ' '
             << state(true, f.done, f.task->exitCode, f.done ? "" : lastFrameProgress(f.task->log));
    return line.str();
  }

  std::vector<Child>& children_;
  std::vector<FollowUp> followUps_;
  const int jobs_;
  const std::string exe_;
  const std::vector<std::string> childArgs_;
  const std::string outDir_, lockedOutDir_;
  const bool tty_;
  std::size_t next_ = 0;
  int running_ = 0;
  bool forwarded_ = false;
};

// The lines of a failed run's log that say why ("error: ...", "warning: ..."), else its last
// lines: printed by the parent, so that the reason is not only in a log file.
std::string failureLines(const std::string& log) {
  std::ifstream in(log);
  std::vector<std::string> all, errors;
  for (std::string line; std::getline(in, line);) {
    if (const auto cr = line.rfind('\r'); cr != std::string::npos) line = line.substr(cr + 1);
    if (line.empty()) continue;
    all.push_back(line);
    if (line.rfind("error", 0) == 0 || line.find("reason: ") != std::string::npos)
      errors.push_back(line);
  }
  const std::vector<std::string>& pick = errors.empty() ? all : errors;
  std::string out;
  for (std::size_t i = pick.size() > 5 ? pick.size() - 5 : 0; i < pick.size(); ++i)
    out += "    " + pick[i] + "\n";
  return out;
}

// A run process that ended without publishing its folder: its folder (unless an older
// result is there, which stays untouched) gets a summary.json saying that it failed and why,
// and its log; otherwise the log is removed (its lines were printed).
void recordFailedChild(Child& ch, const std::string& reason) {
  std::error_code ec;
  if (!fs::exists(ch.runDir, ec)) {
    fs::create_directories(ch.runDir, ec);
    const nlohmann::json j{
        {"controller", ch.controller}, {"status", toString(RunStatus::Failed)}, {"reason", reason}};
    try {
      writeFileAtomically(ch.runDir + "/summary.json", j.dump(2) + "\n");
      const std::string finalLog = ch.runDir + "/run.log";
      if (std::rename(ch.log.c_str(), finalLog.c_str()) == 0) ch.log = finalLog;
      return;
    } catch (const std::exception&) {
    }
  }
  fs::remove(ch.log, ec);
}

// The children's summaries, in order; a child without a fresh summary is a failed run, and a
// failed run's error lines are printed.
std::vector<RunSummary> collectSummaries(std::vector<Child>& children) {
  std::vector<RunSummary> results;
  std::error_code ec;
  for (Child& ch : children) {
    if (!ch.started) continue;  // interrupted before it started
    const std::string lines = ch.exitCode != 0 ? failureLines(ch.log) : "";
    const fs::path sum = fs::path(ch.runDir) / "summary.json";
    const bool fresh = fs::exists(sum, ec) &&
                       !(ch.hadOldSummary && fs::last_write_time(sum, ec) == ch.oldSummaryTime);
    if (fresh) {
      const std::string finalLog = ch.runDir + "/run.log";
      if (std::rename(ch.log.c_str(), finalLog.c_str()) == 0) ch.log = finalLog;
    }
    RunSummary r;
    try {
      if (!fresh)
        throw sail::IoError(fs::exists(sum, ec) ? "only the previous run's summary is there"
                                                : "no summary.json");
      r = readRunSummary(ch.runDir);
    } catch (const std::exception& e) {
      r.controller = ch.controller;
      r.outDir = ch.runDir;
      r.status = RunStatus::Failed;
      const std::string first = lines.empty() ? "" : lines.substr(4, lines.find('\n') - 4);
      r.reason = "the run process exited with code " + std::to_string(ch.exitCode) +
                 " without a summary (" + e.what() + ")" + (first.empty() ? "" : ": " + first);
      recordFailedChild(ch, r.reason);
    }
    if (!lines.empty())
      std::cerr << "run " << ch.controller << " failed (exit code " << ch.exitCode << "):\n"
                << lines;
    results.push_back(r);
  }
  return results;
}

}  // namespace

std::vector<RunSummary> runControllersInParallel(const ScenarioConfig& config,
                                                 const std::string& outDir,
                                                 const std::vector<std::string>& childArgs,
                                                 int jobs, std::vector<FollowUpTask>* followUpTasks,
                                                 std::vector<std::string>* failedOutputs) {
  // Export (or find) the model once, so that the children only read the cache, and check in
  // the parent what the runs would each refuse (a missing file, more modes than the file has):
  // one clear message and exit 2, as with --jobs 1, before any process or folder is made.
  const std::string modelFile = prepareModelFile(config);
  checkRunnable(config, readModalModel(modelFile), modelFile);
  fs::create_directories(outDir);
  std::error_code ec;
  const std::string exe = fs::read_symlink("/proc/self/exe", ec).string();
  if (ec) throw sail::IoError("cannot find the running executable (/proc/self/exe)");

  std::optional<OutputFolderLock> lock;  // one parallel job at a time in this folder
  if (!outputLockInherited(outDir)) lock.emplace(outDir);
  std::vector<Child> children = planChildren(config, outDir);
  removeJobOutputs(outDir);
  Scheduler scheduler(children, followUpTasks, jobs, exe, childArgs, outDir,
                      fs::absolute(outDir).lexically_normal().string());
  std::cerr << "run: scenario '" << config.name << "', " << children.size()
            << " controllers as parallel processes (--jobs " << std::max(1, jobs) << "), "
            << config.modes << " modes, " << config.duration
            << " s; logs in <out>/<controller>/run.log\n";

  gForward = 0;
  struct sigaction sa {
  }, oldInt{}, oldTerm{};
  sa.sa_handler = onParentSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, &oldInt);
  sigaction(SIGTERM, &sa, &oldTerm);
  try {
    scheduler.run();
  } catch (...) {
    scheduler.stopAll();
    sigaction(SIGINT, &oldInt, nullptr);
    sigaction(SIGTERM, &oldTerm, nullptr);
    throw;
  }
  sigaction(SIGINT, &oldInt, nullptr);
  sigaction(SIGTERM, &oldTerm, nullptr);
  if (gForward) requestInterrupt();

  std::vector<RunSummary> results = collectSummaries(children);
  const FigureOutcome fig = plotControllerComparison(config, results, outDir);
  if (fig.failed()) {
    if (failedOutputs)
      failedOutputs->push_back(fig.message);
    else
      std::cerr << "plots: " << fig.message << '\n';
  }
  return results;
}

}  // namespace sail
