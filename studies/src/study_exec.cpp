// Running a study's runs as sail_run processes: a local process pool, or one array task.
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "sail/common/child_process.h"
#include "sail/common/errors.h"
#include "sail/scenarios/run_output.h"
#include "sail/studies/study.h"

namespace fs = std::filesystem;

namespace sail::study {
namespace {

volatile std::sig_atomic_t gStop = 0;
extern "C" void onStopSignal(int) { gStop = 1; }

// The text of \p path, "" when it cannot be read (a process that has ended, no boot id).
std::string readTextOrEmpty(const std::string& path) {
  try {
    return readText(path);
  } catch (const IoError&) {
    return "";
  }
}

std::string hostName() {
  char b[256] = {0};
  ::gethostname(b, sizeof b - 1);
  return b;
}

std::string bootId() {
  std::string id = readTextOrEmpty("/proc/sys/kernel/random/boot_id");
  while (!id.empty() && (id.back() == '\n' || id.back() == ' ')) id.pop_back();
  return id;
}

// --- running markers ---------------------------------------------------------------------------
//
// <run>/running, written when a run starts and removed when its process has been reaped:
// {"host", "boot_id", "sail_sweep_pid", "sail_sweep_start", "sail_run_pid", "sail_run_start"}
// (start: the process's start time in clock ticks after boot, /proc/<pid>/stat field 22, so
// that a pid used again by another process does not look like the run). Older sail_sweep
// versions wrote "<host> <pid>".

// The start time of a live process (0 if it is gone, a zombie, or /proc cannot tell).
unsigned long long processStart(long pid) {
  if (pid <= 0) return 0;
  const std::string stat = readTextOrEmpty("/proc/" + std::to_string(pid) + "/stat");
  const auto close = stat.rfind(')');
  if (close == std::string::npos) return 0;
  std::istringstream in(stat.substr(close + 1));
  std::string state;
  in >> state;
  if (state == "Z" || state == "X" || state == "x") return 0;  // ended, not yet reaped
  std::string field;
  for (int i = 4; i <= 21 && in >> field; ++i) {
  }
  unsigned long long start = 0;
  in >> start;
  return start == 0 ? 1 : start;
}

// The process \p pid is alive and (when \p start is known) the same one that was recorded.
bool processAlive(long pid, unsigned long long start) {
  const unsigned long long now = processStart(pid);
  if (now == 0) return false;
  return start == 0 || now == start;
}

struct Marker {
  std::string host, boot;
  long sweepPid = 0, runPid = 0;
  unsigned long long sweepStart = 0, runStart = 0;
};

bool readMarker(const std::string& path, Marker& m) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string t = ss.str();
  try {
    const nlohmann::json j = nlohmann::json::parse(t);
    m.host = j.value("host", "");
    m.boot = j.value("boot_id", "");
    m.sweepPid = j.value("sail_sweep_pid", 0L);
    m.sweepStart = j.value("sail_sweep_start", 0ULL);
    m.runPid = j.value("sail_run_pid", 0L);
    m.runStart = j.value("sail_run_start", 0ULL);
    return true;
  } catch (const std::exception&) {
  }
  std::istringstream old(t);  // "<host> <pid>" of older versions
  old >> m.host >> m.sweepPid;
  return !m.host.empty();
}

void writeMarker(const std::string& runDir, pid_t child) {
  nlohmann::json j{{"host", hostName()},
                   {"boot_id", bootId()},
                   {"sail_sweep_pid", static_cast<long>(::getpid())},
                   {"sail_sweep_start", processStart(::getpid())}};
  if (child > 0) {
    j["sail_run_pid"] = static_cast<long>(child);
    j["sail_run_start"] = processStart(child);
  }
  writeFileAtomically(runDir + "/running", j.dump() + "\n");
}

// Why the run of \p runDir is busy ("" if its marker is absent or stale).
std::string busyReason(const PlannedRun& run, const std::string& studyDir) {
  const std::string marker = run.dir + "/running";
  Marker m;
  if (!readMarker(marker, m)) return "";
  const std::string which = "run " + std::to_string(run.index) + " (" +
                            fs::path(run.dir).lexically_relative(studyDir).string() + ")";
  if (m.host != hostName())
    return which + " has a running marker of host " + m.host + " (sail_sweep pid " +
           std::to_string(m.sweepPid) + "), which cannot be checked from " + hostName() +
           "; skipped. If that run is no longer running, remove " + marker + " and run again";
  if (!m.boot.empty() && m.boot != bootId()) return "";  // written before a reboot
  if (m.runPid > 0 && processAlive(m.runPid, m.runStart))
    return which + " is being run by sail_run pid " + std::to_string(m.runPid) +
           (processAlive(m.sweepPid, m.sweepStart)
                ? " of sail_sweep pid " + std::to_string(m.sweepPid)
                : " (its sail_sweep, pid " + std::to_string(m.sweepPid) + ", is gone)") +
           "; skipped, it runs again on a later resume if it does not finish";
  if (processAlive(m.sweepPid, m.sweepStart))
    return which + " is being run by sail_sweep pid " + std::to_string(m.sweepPid) + "; skipped";
  return "";
}

// The reason of a failed sail_run: its last "error:" line, else its last non-empty line.
std::string reasonFromLog(const std::string& logPath) {
  std::ifstream in(logPath);
  std::string line, lastError, last;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    last = line;
    if (line.rfind("error:", 0) == 0) lastError = line.substr(6);
    const auto f = line.find("FAILED:");
    if (f != std::string::npos) lastError = line.substr(f + 7);
  }
  std::string r = lastError.empty() ? last : lastError;
  while (!r.empty() && r.front() == ' ') r.erase(r.begin());
  return r;
}

// Keeps rows of timeseries.csv at multiples of dt (and the last row) in series.csv.
void decimateSeries(const std::string& in, const std::string& out, double dt) {
  std::ifstream f(in);
  if (!f) return;
  std::ostringstream o;
  std::string line, lastRow;
  bool header = false, lastKept = false;
  double next = 0;
  while (std::getline(f, line)) {
    if (line.empty()) continue;
    if (line[0] == '#') {
      o << line << '\n';
      continue;
    }
    if (!header) {
      o << "# decimated to every " << dt << " s by sail_sweep\n" << line << '\n';
      header = true;
      continue;
    }
    const double t = std::strtod(line.c_str(), nullptr);
    if (t >= next - 1e-6 * dt) {
      o << line << '\n';
      while (next <= t + 1e-6 * dt) next += dt;
      lastKept = true;
    } else {
      lastKept = false;
    }
    lastRow = line;
  }
  if (!lastKept && !lastRow.empty()) o << lastRow << '\n';
  writeFileAtomically(out, o.str());
}

struct Finished {
  bool haveResult = false;
  RunResult result;
};

void writeResult(const PlannedRun& run, const RunResult& r) {
  nlohmann::json j;
  j["index"] = r.index;
  j["status"] = toString(r.status);
  j["reason"] = r.reason;
  j["wall_time_s"] = r.wallTime;
  j["seed"] = run.seed;
  j["host"] = hostName();
  nlohmann::json m = nlohmann::json::object();
  for (const auto& [k, v] : r.metrics) m[k] = v;
  j["metrics"] = m;
  writeFileAtomically(run.dir + "/result.json", j.dump(1) + "\n");
}

// Turns a finished sail_run process into a result (or none, if it was interrupted).
Finished finishRun(const Plan& plan, const PlannedRun& run, int waitStatus, double wall,
                   bool keepFull) {
  Finished f;
  std::error_code ec;
  fs::remove(run.dir + "/running", ec);
  if (WIFSIGNALED(waitStatus) &&
      (gStop || WTERMSIG(waitStatus) == SIGINT || WTERMSIG(waitStatus) == SIGTERM))
    return f;  // interrupted: no result, runs again on resume
  RunResult& r = f.result;
  r.index = run.index;
  r.wallTime = wall;
  const fs::path out = fs::path(run.dir) / "out";
  fs::path summaryDir;
  if (fs::is_directory(out))
    for (const auto& e : fs::directory_iterator(out))
      if (e.is_directory() && fs::exists(e.path() / "summary.json")) summaryDir = e.path();
  nlohmann::json s;
  bool haveSummary = false;
  if (!summaryDir.empty()) {
    try {
      s = nlohmann::json::parse(readText((summaryDir / "summary.json").string()));
      haveSummary = true;
    } catch (const std::exception&) {
    }
  }
  const int code = WIFEXITED(waitStatus) ? WEXITSTATUS(waitStatus) : -1;
  if (haveSummary) {
    const std::optional<RunStatus> st =
        runStatuses().find(s.value("status", toString(RunStatus::Failed)));
    if (st == RunStatus::Interrupted && gStop) return f;
    r.status = st == RunStatus::Completed && code == 0 ? RunStatus::Completed : RunStatus::Failed;
    r.reason = s.value("reason", "");
    if (r.status == RunStatus::Failed && r.reason.empty())
      r.reason =
          "sail_run exit code " + std::to_string(code) + ": " + reasonFromLog(run.dir + "/run.log");
    auto num = [&](const nlohmann::json& j, const char* k) {
      return j.contains(k) && j[k].is_number() ? j[k].get<double>() : NAN;
    };
    r.metrics["final_attitude_error_deg"] = num(s, "final_attitude_error_deg");
    r.metrics["settling_time_s"] = num(s, "settling_time_s");
    r.metrics["b1_tip_velocity_rms_m_s"] =
        s.contains("residual_vibration") ? num(s["residual_vibration"], "b1_tip_velocity_rms_m_s")
                                         : NAN;
    r.metrics["s1_velocity_rms_m_s"] = s.contains("residual_vibration")
                                           ? num(s["residual_vibration"], "s1_velocity_rms_m_s")
                                           : NAN;
    r.metrics["mean_vane_rate_deg_s"] = num(s, "mean_vane_rate_deg_s");
    r.metrics["peak_vane_rate_deg_s"] = num(s, "peak_vane_rate_deg_s");
    r.metrics["sim_time_s"] = num(s, "sim_time_s");
    // Runs with faults (summary.json fault_outcome; NaN for runs without): booleans as 1/0.
    const nlohmann::json fo = s.value("fault_outcome", nlohmann::json::object());
    auto flag = [&](const char* k) {
      return fo.contains(k) && fo[k].is_boolean() ? (fo[k].get<bool>() ? 1.0 : 0.0) : NAN;
    };
    r.metrics["fault_reaches_target"] = flag("reaches_target");
    r.metrics["fault_damps"] = flag("damps");
    r.metrics["fault_peak_error_deg"] = num(fo, "peak_attitude_error_after_fault_deg");
    const double after = num(fo, "b1_tip_velocity_rms_after_fault_m_s");
    r.metrics["fault_vibration_ratio"] =
        after > 0 ? num(fo, "b1_tip_velocity_rms_end_m_s") / after : NAN;
    // Issue 25: the pointing over the run and what moving the vanes cost (summary.json).
    const nlohmann::json none = nlohmann::json::object();
    const nlohmann::json& pe = s.contains("pointing_error_deg") ? s["pointing_error_deg"] : none;
    r.metrics["pointing_error_rms_deg"] = num(pe, "rms");
    r.metrics["pointing_error_max_deg"] = num(pe, "max");
    const nlohmann::json& act = s.contains("actuation") && s["actuation"].contains("total")
                                    ? s["actuation"]["total"]
                                    : none;
    r.metrics["vane_travel_deg"] = num(act, "travel_deg");
    r.metrics["seam_flips"] = num(act, "seam_flips");
    const fs::path ts = summaryDir / "timeseries.csv";
    try {
      decimateSeries(ts.string(), run.dir + "/series.csv", plan.seriesInterval);
    } catch (const std::exception& e) {
      r.reason += std::string(r.reason.empty() ? "" : "; ") + "series: " + e.what();
    }
    if (!keepFull) fs::remove(ts, ec);
  } else {
    r.status = RunStatus::Failed;
    r.reason = (WIFSIGNALED(waitStatus)
                    ? "sail_run killed by signal " + std::to_string(WTERMSIG(waitStatus))
                    : "sail_run exit code " + std::to_string(code)) +
               ": " + reasonFromLog(run.dir + "/run.log");
  }
  f.haveResult = true;
  writeResult(run, r);
  return f;
}

pid_t spawnRun(const PlannedRun& run, const std::string& tool) {
  std::error_code ec;
  fs::remove_all(fs::path(run.dir) / "out", ec);
  // The marker names this process before the child exists and both after, so that a resume
  // never takes a run for abandoned while either lives.
  writeMarker(run.dir, 0);
  ProcessOptions o;
  o.workingDirectory = run.dir;
  o.outputFile = run.dir + "/run.log";
  o.stdinFromNull = true;
  // Killed outright (SIGKILL), sail_sweep cannot stop its runs: the kernel does, with
  // SIGTERM (sail_run then publishes 'interrupted'), so no run goes on beside a resume.
  o.deathSignal = SIGTERM;
  const std::string program = findProgram(tool).empty() ? "sail_run" : tool;
  const pid_t pid = startProcess({program, "scenario.yaml", "--out", "out"}, o);
  writeMarker(run.dir, pid);
  return pid;
}

void recordInvalid(const PlannedRun& run) {
  RunResult r;
  r.index = run.index;
  r.status = RunStatus::Failed;
  r.reason = run.invalid;
  writeResult(run, r);
}

std::string hms(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const long t = std::lround(s);
  std::ostringstream o;
  o << t / 3600 << ":" << std::setw(2) << std::setfill('0') << (t / 60) % 60 << ":" << std::setw(2)
    << t % 60;
  return o.str();
}

}  // namespace

const std::vector<std::string>& metricNames() {
  static const std::vector<std::string> m{"final_attitude_error_deg",
                                          "settling_time_s",
                                          "b1_tip_velocity_rms_m_s",
                                          "s1_velocity_rms_m_s",
                                          "mean_vane_rate_deg_s",
                                          "peak_vane_rate_deg_s",
                                          "sim_time_s",
                                          "fault_reaches_target",
                                          "fault_damps",
                                          "fault_peak_error_deg",
                                          "fault_vibration_ratio",
                                          "pointing_error_rms_deg",
                                          "pointing_error_max_deg",
                                          "vane_travel_deg",
                                          "seam_flips"};
  return m;
}

std::string toolPath(const std::string& name) {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    for (const fs::path& p :
         {self.parent_path() / name, self.parent_path().parent_path() / "bin" / name})
      if (fs::exists(p)) return p.string();
  }
  return name;
}

ResultState readResultFile(const std::string& runDir, int expectedIndex, RunResult& out,
                           std::string* why) {
  const std::string p = runDir + "/result.json";
  std::error_code ec;
  if (!fs::exists(p, ec)) return ResultState::Missing;
  const auto bad = [&](const std::string& reason) {
    if (why) *why = p + ": " + reason;
    return ResultState::Unreadable;
  };
  std::ifstream in(p, std::ios::binary);
  if (!in) return bad(std::string("cannot be read: ") + std::strerror(errno));
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  if (text.find_first_not_of(" \t\r\n") == std::string::npos)
    return bad("is empty (" + std::to_string(text.size()) + " bytes)");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    return bad(std::string("not valid JSON (") + e.what() + ")");
  }
  if (!j.is_object()) return bad("not a JSON object");
  if (!j.contains("index") || !j["index"].is_number_integer())
    return bad("key 'index' is missing or not an integer");
  if (expectedIndex >= 0 && j["index"].get<long long>() != expectedIndex)
    return bad("key 'index' = " + j["index"].dump() + ", but this is the folder of run " +
               std::to_string(expectedIndex));
  // A finished run is completed or failed (RunStatus names).
  const std::vector<std::string> finished{toString(RunStatus::Completed),
                                          toString(RunStatus::Failed)};
  const std::optional<RunStatus> status = j.contains("status") && j["status"].is_string()
                                              ? runStatuses().find(j["status"].get<std::string>())
                                              : std::nullopt;
  if (status != RunStatus::Completed && status != RunStatus::Failed)
    return bad(
        "key 'status' = " + (j.contains("status") ? j["status"].dump() : std::string("(missing)")) +
        " is not one of " + joinNames(finished) +
        (j.contains("status") && j["status"].is_string()
             ? didYouMean(j["status"].get<std::string>(), finished)
             : ""));
  if (!j.contains("metrics") || !j["metrics"].is_object())
    return bad("key 'metrics' is missing or not an object");
  if (j.contains("reason") && !j["reason"].is_string()) return bad("key 'reason' is not a text");
  if (j.contains("wall_time_s") && !j["wall_time_s"].is_number())
    return bad("key 'wall_time_s' is not a number");
  out.index = j["index"].get<int>();
  out.status = *status;
  out.reason = j.value("reason", "");
  out.wallTime = j.value("wall_time_s", 0.0);
  out.metrics.clear();
  for (const auto& [k, v] : j["metrics"].items())
    out.metrics[k] = v.is_number() ? v.get<double>() : NAN;
  return ResultState::Ok;
}

bool readResult(const std::string& runDir, RunResult& out) {
  return readResultFile(runDir, -1, out) == ResultState::Ok;
}

std::vector<BusyRun> busyRuns(const Plan& plan) {
  std::vector<BusyRun> v;
  for (const auto& r : plan.runs)
    if (std::string why = busyReason(r, plan.studyDir); !why.empty()) v.push_back({r.index, why});
  return v;
}

std::string runBusy(const Plan& plan, int index) {
  return busyReason(plan.runs.at(index), plan.studyDir);
}

PendingRuns findPendingRuns(const Plan& plan, bool retryFailed) {
  PendingRuns p;
  for (const auto& r : plan.runs) {
    RunResult res;
    std::string why;
    const ResultState st = readResultFile(r.dir, r.index, res, &why);
    if (st == ResultState::Ok && !(retryFailed && res.status != RunStatus::Completed)) continue;
    if (std::string busy = busyReason(r, plan.studyDir); !busy.empty()) {
      p.busy.push_back({r.index, busy});
      continue;
    }
    if (st == ResultState::Unreadable)
      p.unreadable.push_back("run " + std::to_string(r.index) + ": " + why);
    p.runs.push_back(r.index);
  }
  std::stable_sort(p.runs.begin(), p.runs.end(), [&](int a, int b) {
    const PlannedRun &x = plan.runs.at(a), &y = plan.runs.at(b);
    return x.sample != y.sample ? x.sample < y.sample : x.gridPoint < y.gridPoint;
  });
  return p;
}

std::vector<int> pendingRuns(const Plan& plan, bool retryFailed) {
  return findPendingRuns(plan, retryFailed).runs;
}

bool stopRequested() { return gStop != 0; }

bool runOneBlocking(const Plan& plan, int index, bool keepFull) {
  const PlannedRun& run = plan.runs.at(index);
  if (!run.invalid.empty()) {
    recordInvalid(run);
    return false;
  }
  // SIGINT/SIGTERM (Ctrl-C, scancel, a Slurm time limit) are passed on to the run, which is
  // interrupted and reaped: its running marker goes, and it runs again on resubmission.
  struct sigaction sa {
  }, oldInt{}, oldTerm{};
  sa.sa_handler = onStopSignal;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGINT, &sa, &oldInt);
  ::sigaction(SIGTERM, &sa, &oldTerm);
  bool ok = false;
  if (!gStop) {
    const auto t0 = std::chrono::steady_clock::now();
    const pid_t pid = spawnRun(run, toolPath("sail_run"));
    int st = 0;
    bool forwarded = false;
    while (::waitpid(pid, &st, 0) < 0 && errno == EINTR)
      if (gStop && !forwarded) ::kill(pid, SIGTERM), forwarded = true;
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const Finished f = finishRun(plan, run, st, wall, keepFull);
    ok = f.haveResult && f.result.status == RunStatus::Completed;
  }
  ::sigaction(SIGINT, &oldInt, nullptr);
  ::sigaction(SIGTERM, &oldTerm, nullptr);
  return ok;
}

namespace {

// Local execution: at most `jobs` child sail_run processes, with progress on stderr.
class LocalRunner {
 public:
  LocalRunner(const Plan& plan, const std::vector<int>& runs, int jobs, bool keepFull, bool quiet)
      : plan_(plan),
        jobs_(jobs),
        keepFull_(keepFull),
        quiet_(quiet),
        tool_(toolPath("sail_run")),
        tty_(::isatty(2)),
        start_(std::chrono::steady_clock::now()),
        total_(static_cast<int>(runs.size())),
        last_(start_ - std::chrono::seconds(60)),
        queue_(runs.begin(), runs.end()) {
    for (int i : runs) {
      const std::string sp = plan.runs.at(i).dir + "/sail.yaml";
      if (fs::exists(sp)) sailOf_[i] = readText(sp);
    }
  }

  // Runs the queue to its end (or until a stop signal); returns the number of failed runs.
  int run() {
    bool forwarded = false;
    while (true) {
      startRuns();
      if (gStop && !forwarded) {
        for (const auto& [pid, a] : active_) ::kill(pid, SIGTERM);
        forwarded = true;
      }
      if (active_.empty()) break;
      int st = 0;
      const pid_t pid = ::waitpid(-1, &st, WNOHANG);
      if (pid > 0 && active_.count(pid)) {
        reap(pid, st);
        progress(true);
        continue;
      }
      progress(false);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    progress(true);
    if (!quiet_ && tty_) std::cerr << '\n';
    return failed_;
  }

 private:
  struct Active {
    int index;
    std::chrono::steady_clock::time_point t0;
  };

  void progress(bool force) {
    if (quiet_) return;
    const auto now = std::chrono::steady_clock::now();
    if (!force && std::chrono::duration<double>(now - last_).count() < (tty_ ? 0.5 : 10.0)) return;
    last_ = now;
    const double el = std::chrono::duration<double>(now - start_).count();
    const int remaining = total_ - done_;
    const double eta = done_ > 0 ? el / done_ * remaining : NAN;
    std::ostringstream l;
    l << "sweep: " << done_ << "/" << total_ << " done, " << failed_ << " failed, "
      << active_.size() << " running, elapsed " << hms(el) << ", ETA " << hms(eta);
    std::cerr << (tty_ ? "\r" : "") << l.str() << (tty_ ? "   " : "\n") << std::flush;
  }

  // Starts queued runs while slots are free. Runs of one sail (paired samples share it) never
  // start while the first run of that sail is still running: it exports the model into the
  // cache, the others then read it.
  void startRuns() {
    for (auto it = queue_.begin();
         !gStop && it != queue_.end() && static_cast<int>(active_.size()) < jobs_;) {
      const PlannedRun& run = plan_.runs.at(*it);
      if (!run.invalid.empty()) {
        recordInvalid(run);
        ++done_, ++failed_;
        it = queue_.erase(it);
        continue;
      }
      const auto s = sailOf_.find(run.index);
      if (s != sailOf_.end() && !exported_.count(s->second)) {
        if (exporting_.count(s->second)) {
          ++it;
          continue;
        }
        exporting_.insert(s->second);
      }
      active_[spawnRun(run, tool_)] = {run.index, std::chrono::steady_clock::now()};
      it = queue_.erase(it);
    }
  }

  // A child ended: record its result.
  void reap(pid_t pid, int st) {
    const Active a = active_[pid];
    active_.erase(pid);
    if (const auto s = sailOf_.find(a.index); s != sailOf_.end() && exporting_.erase(s->second))
      exported_.insert(s->second);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - a.t0).count();
    const Finished f = finishRun(plan_, plan_.runs.at(a.index), st, wall, keepFull_);
    if (f.haveResult) {
      ++done_;
      if (f.result.status != RunStatus::Completed) ++failed_;
    }
  }

  const Plan& plan_;
  const int jobs_;
  const bool keepFull_, quiet_;
  const std::string tool_;
  const bool tty_;
  const std::chrono::steady_clock::time_point start_;
  std::map<pid_t, Active> active_;
  int done_ = 0, failed_ = 0;
  const int total_;
  std::chrono::steady_clock::time_point last_;
  std::vector<int> queue_;
  std::map<int, std::string> sailOf_;
  std::set<std::string> exporting_, exported_;
};

}  // namespace

int runLocal(const Plan& plan, const std::vector<int>& runs, int jobs, bool keepFull, bool quiet) {
  gStop = 0;
  auto oldInt = std::signal(SIGINT, onStopSignal);
  auto oldTerm = std::signal(SIGTERM, onStopSignal);
  int failed = 0;
  {
    LocalRunner runner(plan, runs, jobs, keepFull, quiet);
    failed = runner.run();
  }
  std::signal(SIGINT, oldInt);
  std::signal(SIGTERM, oldTerm);
  return gStop ? -1 : failed;
}

}  // namespace sail::study
