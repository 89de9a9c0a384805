// sail_sweep: parameter sweeps and Monte Carlo studies (docs/monte_carlo.md).
#include <sys/resource.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "sail/common/child_process.h"
#include "sail/common/cli.h"
#include "sail/common/errors.h"
#include "sail/scenarios/run_output.h"
#include "sail/studies/study.h"

namespace fs = std::filesystem;
using namespace sail::study;
using sail::writeFileAtomically;

namespace {

const char* kUsage =
    "sail_sweep STUDY.yaml [--jobs N] [--executor local|slurm] [--out DIR]\n"
    "                  [--retry-failed] [--no-plots] [--plan-only] [--allow-large]\n"
    "                  [--runs-per-task N] [--partition P] [--time T] [--mem M] [--throttle N] "
    "[--wait]\n"
    "       sail_sweep status DIR\n"
    "       sail_sweep collect DIR [--no-plots]";

// A command-line mistake (sail/common/errors.h): the message, then the usage text, exit 2.
using sail::UsageError;

// A file or folder that could not be read or written (disk full, permissions, ...): exit 1
// with the message (it names the file and the system's reason), never the usage text.
bool isIoFailure(const std::exception& e) {
  if (dynamic_cast<const sail::FolderInUseError*>(&e)) return false;  // a refused invocation
  return dynamic_cast<const sail::IoError*>(&e) ||
         dynamic_cast<const std::filesystem::filesystem_error*>(&e) ||
         dynamic_cast<const std::ios_base::failure*>(&e);
}

std::string shellQuote(const std::string& s) {
  std::string o = "'";
  for (char c : s) o += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return o + "'";
}

// Runs \p argv (no shell) and returns its standard output without the trailing newline;
// \p rc is its exit status (-1: it could not start or was killed). Its stderr is ours, or
// discarded when \p quiet.
std::string runCapture(const std::vector<std::string>& argv, int& rc, bool quiet = false) {
  sail::ProcessOptions o;
  o.captureOutput = true;
  o.stdinFromNull = true;
  o.discardOutput = quiet;
  std::string out;
  try {
    const sail::ProcessResult r = sail::runProcess(argv, o);
    rc = r.termSignal || r.interrupted ? -1 : r.exitCode;
    out = r.output;
  } catch (const sail::IoError& e) {
    rc = -1;
    if (!quiet) std::cerr << "error: " << e.what() << '\n';
  }
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  return out;
}

std::string shown(const std::vector<std::string>& argv) {
  std::string s;
  for (const std::string& a : argv) s += (s.empty() ? "" : " ") + shellQuote(a);
  return s;
}

double selfCpuSeconds() {
  rusage u{};
  ::getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

int statusMain(const std::string& dir) {
  const Plan plan = readPlan(dir);
  int completed = 0, failed = 0, running = 0, missing = 0, unreadable = 0;
  std::vector<std::string> notes;
  for (const auto& r : plan.runs) {
    RunResult res;
    std::string why;
    const ResultState st = readResultFile(r.dir, r.index, res, &why);
    if (st == ResultState::Ok)
      (res.status == sail::RunStatus::Completed ? completed : failed)++;
    else if (!runBusy(plan, r.index).empty())
      ++running;
    else if (st == ResultState::Unreadable)
      ++unreadable, notes.push_back("run " + std::to_string(r.index) + ": " + why);
    else
      ++missing;
  }
  std::cout << "study " << plan.studyDir << ": " << plan.runs.size() << " runs: " << completed
            << " completed, " << failed << " failed, " << running << " running, " << missing
            << " not run, " << unreadable << " with an unreadable result\n";
  for (const auto& n : notes) std::cout << "  unreadable: " << n << '\n';
  const fs::path jobs = fs::path(plan.studyDir) / "slurm" / "jobs.txt";
  if (fs::exists(jobs)) {
    std::ifstream in(jobs);
    std::string line, ids;
    while (std::getline(in, line)) {
      std::istringstream ls(line);
      std::string a, c;
      ls >> a >> c;
      if (!a.empty()) ids += (ids.empty() ? "" : ",") + a;
      if (!c.empty()) ids += "," + c;
    }
    int rc = 0;
    const std::string q = runCapture({"squeue", "-h", "-o", "%i %T %j", "-j", ids}, rc, true);
    std::cout << "slurm jobs " << ids << ": "
              << (rc != 0 ? "squeue unavailable or jobs finished"
                          : (q.empty() ? "none queued or running" : "\n" + q))
              << '\n';
  }
  if (fs::exists(plan.studyDir + "/study.csv"))
    std::cout << "collected: " << plan.studyDir << "/study.csv\n";
  return 0;
}

int submitSlurm(const StudyFile& study, const Plan& plan, const std::vector<int>& pending,
                SlurmOptions so, bool wait, bool plots) {
  const fs::path sd = fs::path(plan.studyDir) / "slurm";
  fs::create_directories(sd / "logs");
  int k = 0;
  while (fs::exists(sd / ("tasks-" + std::to_string(k) + ".txt"))) ++k;
  const std::string tag = std::to_string(k);
  const int per = std::max(1, so.runsPerTask);
  const int tasks = (static_cast<int>(pending.size()) + per - 1) / per;
  std::ostringstream tl;
  for (int t = 0; t < tasks; ++t) {
    for (int i = t * per; i < std::min<int>(pending.size(), (t + 1) * per); ++i)
      tl << (i > t * per ? " " : "") << pending[i];
    tl << '\n';
  }
  const std::string taskFile = (sd / ("tasks-" + tag + ".txt")).string();
  writeFileAtomically(taskFile, tl.str());
  const std::string self = toolPath("sail_sweep");
  const std::string absSelf = fs::absolute(self).string();
  std::ostringstream arr;
  arr << "#!/bin/sh\n# array task of study '" << study.name << "' (submission " << tag << ")\n"
      << "exec " << shellQuote(absSelf) << " run-task " << shellQuote(plan.studyDir) << " --tasks "
      << shellQuote(taskFile) << " --task \"$SLURM_ARRAY_TASK_ID\"\n";
  const std::string arrScript = (sd / ("array-" + tag + ".sh")).string();
  writeFileAtomically(arrScript, arr.str());
  std::ostringstream col;
  col << "#!/bin/sh\nexec " << shellQuote(absSelf) << " collect " << shellQuote(plan.studyDir)
      << (plots ? "" : " --no-plots") << "\n";
  const std::string colScript = (sd / ("collect-" + tag + ".sh")).string();
  writeFileAtomically(colScript, col.str());
  fs::permissions(arrScript, fs::perms::owner_all, fs::perm_options::add);
  fs::permissions(colScript, fs::perms::owner_all, fs::perm_options::add);

  std::vector<std::string> common{"--chdir=" + plan.studyDir};
  if (!so.partition.empty()) common.push_back("--partition=" + so.partition);
  if (!so.time.empty()) common.push_back("--time=" + so.time);
  if (!so.mem.empty()) common.push_back("--mem=" + so.mem);
  std::string array = "0-" + std::to_string(tasks - 1);
  if (so.throttle > 0) array += "%" + std::to_string(so.throttle);
  int rc = 0;
  std::string jobId;
  if (tasks > 0) {
    std::vector<std::string> cmd{"sbatch",           "--parsable", "--job-name=sweep-" + study.name,
                                 "--array=" + array, "--ntasks=1", "--cpus-per-task=1"};
    cmd.insert(cmd.end(), common.begin(), common.end());
    cmd.insert(cmd.end(), {"--output=" + (sd / "logs" / "task-%A_%a.out").string(), arrScript});
    std::cerr << "slurm: $ " << shown(cmd) << '\n';
    jobId = runCapture(cmd, rc);
    if (rc != 0 || jobId.empty()) {
      std::cerr << "error: sbatch failed (exit " << rc << "): " << jobId << '\n';
      return 1;
    }
    jobId = jobId.substr(0, jobId.find(';'));
  }
  std::vector<std::string> ccmd{"sbatch", "--parsable", "--job-name=collect-" + study.name};
  if (!jobId.empty()) ccmd.push_back("--dependency=afterany:" + jobId);
  ccmd.push_back("--ntasks=1");
  ccmd.insert(ccmd.end(), common.begin(), common.end());
  if (wait) ccmd.push_back("--wait");
  ccmd.insert(ccmd.end(), {"--output=" + (sd / "logs" / "collect-%j.out").string(), colScript});
  std::cerr << "slurm: $ " << shown(ccmd) << '\n';
  {
    std::ofstream j(sd / "jobs.txt", std::ios::app);
    j << (jobId.empty() ? "-" : jobId) << '\n';
  }
  if (wait) std::cerr << "slurm: waiting for the collect job\n";
  const std::string cid = runCapture(ccmd, rc);
  if (rc != 0) {
    std::cerr << "error: sbatch (collect) failed (exit " << rc << "): " << cid << '\n';
    return 1;
  }
  std::cout << "submitted " << pending.size() << " runs as " << tasks << " array tasks (job "
            << (jobId.empty() ? "-" : jobId) << ", " << per
            << " runs per task) and the collect job " << cid << "; follow with: sail_sweep status "
            << plan.studyDir << '\n';
  return 0;
}

int runTaskMain(const std::string& dir, const std::string& taskFile, int task) {
  const Plan plan = readPlan(dir);
  // A task may start long after the submission: the model and sail files must still be the
  // ones the study was planned with.
  try {
    checkInputsUnchanged(dir);
  } catch (const sail::InputError& e) {
    std::cerr << "error: " << e.what() << '\n';
    return 2;
  }
  nlohmann::json pj = nlohmann::json::parse(std::ifstream(plan.studyDir + "/plan.json"));
  const bool keepFull = pj.value("keep_full", false);
  std::ifstream in(taskFile);
  std::string line;
  for (int i = 0; i <= task; ++i)
    if (!std::getline(in, line)) {
      std::cerr << "error: " << taskFile << ": no line for task " << task << '\n';
      return 2;
    }
  std::istringstream ls(line);
  int idx, bad = 0;
  while (ls >> idx) {
    if (idx < 0 || idx >= static_cast<int>(plan.runs.size())) {
      std::cerr << "error: " << taskFile << ": run " << idx << " is not a run of the study (0.."
                << plan.runs.size() - 1 << ")\n";
      return 2;
    }
    RunResult res;
    if (readResult(plan.runs.at(idx).dir, res)) continue;  // done meanwhile (resubmission)
    if (const std::string busy = runBusy(plan, idx); !busy.empty()) {
      std::cerr << "run-task " << task << ": " << busy << '\n';
      continue;
    }
    std::cerr << "run-task " << task << ": run " << idx << '\n';
    if (!runOneBlocking(plan, idx, keepFull)) ++bad;
    if (stopRequested()) {
      std::cerr << "run-task " << task
                << ": interrupted; the interrupted run has no result and "
                   "runs again when the study is submitted again\n";
      return 130;
    }
  }
  std::cerr << "run-task " << task << ": done, " << bad << " failed\n";
  return 0;  // failures are recorded in result.json; the task itself succeeded
}

int collectMain(const std::string& dir, bool plots) {
  CollectTimes t;
  int unreadable = 0;
  const int n = collect(dir, plots, &t, &unreadable);
  std::cout << "collected " << n << " run results into " << fs::absolute(dir).string()
            << "/study.csv, study.json" << (plots ? ", plots/" : "") << " (read " << t.read
            << " s, write " << t.write << " s, plots " << t.plots << " s)\n";
  if (unreadable > 0) {
    std::cerr << "collect: " << unreadable << " result file(s) unreadable (listed above; status "
              << "'unreadable' in study.csv); rerun the study to run them again\n";
    return 1;
  }
  return 0;
}

// Options of `sail_sweep STUDY.yaml ...`.
struct SweepOptions {
  std::string studyPath, out;
  Executor executor = Executor::Local;
  int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  bool retryFailed = false, noPlots = false, wait = false, planOnly = false, allowLarge = false;
  SlurmOptions cli;  // Slurm options given on the command line (override the study file's)
  bool haveRpt = false, haveThrottle = false;
};

// The options of `sail_sweep STUDY.yaml ...` into \p o (docs/command_line.md).
void addSweepOptions(CLI::App& app, SweepOptions& o) {
  app.add_option("study", o.studyPath, "the study file (docs/monte_carlo.md)")
      ->option_text("STUDY.yaml");
  app.add_option("--jobs", o.jobs, "local processes (default: all cores)")
      ->check(sail::cli::integerIn({1, 1e6}))
      ->option_text("N");
  sail::cli::addChoice(app, "--executor", o.executor, executors(),
                       "local, or slurm: submit a job array (runs-per-task runs per task, "
                       "throttle) and a dependent collect job")
      ->option_text("local|slurm");
  app.add_option("--out", o.out, "study folder (default out/<study name>); a rerun resumes it")
      ->option_text("DIR");
  app.add_flag("--retry-failed", o.retryFailed, "also rerun runs that failed");
  app.add_flag("--no-plots", o.noPlots, "no plots in the collection");
  app.add_flag("--plan-only", o.planOnly, "write the plan and the run folders, run nothing");
  app.add_flag("--allow-large", o.allowLarge,
               "accept plans of more than 100000 runs (at most 10000000)");
  app.add_flag("--wait", o.wait, "slurm: return when the collect job has ended");
  app.add_option("--runs-per-task", o.cli.runsPerTask, "slurm: runs per array task")
      ->check(sail::cli::integerIn({1, 1e9}))
      ->option_text("N");
  app.add_option("--throttle", o.cli.throttle, "slurm: most array tasks at once (0: no limit)")
      ->check(sail::cli::integerIn({0, 1e9}))
      ->option_text("N");
  app.add_option("--partition", o.cli.partition, "slurm: partition")->option_text("P");
  app.add_option("--time", o.cli.time, "slurm: time limit per task")->option_text("T");
  app.add_option("--mem", o.cli.mem, "slurm: memory per task")->option_text("M");
}

// The study file's Slurm options with the command line's on top.
SlurmOptions slurmOptions(const StudyFile& study, const SweepOptions& o) {
  SlurmOptions so = study.slurm;
  if (o.haveRpt) so.runsPerTask = o.cli.runsPerTask;
  if (o.haveThrottle) so.throttle = o.cli.throttle;
  if (!o.cli.partition.empty()) so.partition = o.cli.partition;
  if (!o.cli.time.empty()) so.time = o.cli.time;
  if (!o.cli.mem.empty()) so.mem = o.cli.mem;
  return so;
}

// Runs the pending runs here, collects, and records the study's own cost in overhead.json.
int runStudyLocally(const StudyFile& study, const Plan& plan, const std::vector<int>& pending,
                    const SweepOptions& o) {
  const double cpu0 = selfCpuSeconds();
  const auto w0 = std::chrono::steady_clock::now();
  const int failed = runLocal(plan, pending, o.jobs, study.keepFull);
  const double runWall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  const double cpuRun = selfCpuSeconds() - cpu0;
  if (failed < 0) {
    std::cerr << "interrupted: finished runs are kept; rerun the same command to resume\n";
    return 130;
  }
  CollectTimes t;
  const double cpu1 = selfCpuSeconds();
  int unreadable = 0;
  const int n = collect(plan.studyDir, !o.noPlots, &t, &unreadable);
  const double cpuCollect = selfCpuSeconds() - cpu1;
  std::cout << "study '" << study.name << "': " << n << "/" << plan.runs.size()
            << " runs with results, " << failed << " of the " << pending.size()
            << " run now failed; results in " << plan.studyDir
            << "/study.csv, study.json, plots/\n";
  // The study's own cost (planning, process management, post-processing, collection), not
  // the runs': CPU seconds of this process, excluding its children.
  nlohmann::json ov{{"runs_executed", pending.size()},
                    {"jobs", o.jobs},
                    {"wall_s", runWall},
                    {"sweep_cpu_s_running", cpuRun},
                    {"sweep_cpu_s_collect", cpuCollect},
                    {"collect_wall_s", t.read + t.write + t.plots},
                    {"collect_plots_s", t.plots}};
  writeFileAtomically(plan.studyDir + "/overhead.json", ov.dump(2) + "\n");
  return failed > 0 || unreadable > 0 ? 1 : 0;
}

int studyMain(SweepOptions& o) {
  if (o.studyPath.empty()) throw UsageError("no study file given");
  StudyFile study;
  Plan plan;
  // The study folder is locked for the whole invocation (planning, running or submitting),
  // and only once the plan is accepted: a refused plan writes nothing, not even the folder.
  std::optional<StudyLock> lock;
  try {
    study = loadStudy(o.studyPath);
    if (o.out.empty()) o.out = (fs::path("out") / study.name).string();
    PlanOptions po;
    po.allowLarge = o.allowLarge;
    plan = planStudy(study, o.out, po);
    lock.emplace(plan.studyDir);
    writePlan(study, plan);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << '\n';
    return isIoFailure(e) ? 1 : 2;  // writing the plan failed (a full disk): not bad input
  }
  const PendingRuns pending = findPendingRuns(plan, o.retryFailed);
  for (const auto& u : pending.unreadable) std::cerr << "note: " << u << "; running it again\n";
  for (const auto& b : pending.busy) std::cerr << "warning: " << b.why << '\n';
  std::cerr << "study '" << study.name << "': " << plan.runs.size() << " runs (" << plan.gridPoints
            << " grid points x " << plan.samples << " samples), " << pending.runs.size()
            << " to run";
  if (!pending.busy.empty())
    std::cerr << " (" << pending.busy.size() << " skipped: being run by another process)";
  std::cerr << ", folder " << plan.studyDir << " (about "
            << bytesText(static_cast<double>(plan.estimatedBytes)) << " of disk for all runs)\n";
  if (o.planOnly) return 0;
  int rc = o.executor == Executor::Slurm
               ? submitSlurm(study, plan, pending.runs, slurmOptions(study, o), o.wait, !o.noPlots)
               : runStudyLocally(study, plan, pending.runs, o);
  if (rc == 0 && !pending.busy.empty()) {
    std::cerr << "sail_sweep: " << pending.busy.size() << " run(s) were skipped because another "
              << "process runs them (listed above); rerun the same command when they have ended\n";
    rc = 1;
  }
  return rc;
}

// The subcommand given, or the study; exit codes: 0 done; 1 a run or figure failed, or a file
// could not be read or written; 2 a usage error (with the usage) or a bad study file or folder;
// 130 interrupted.
int dispatch(const CLI::App& app, SweepOptions& o, const std::string& dir, bool noPlots,
             const std::string& taskFile, int task) {
  try {
    if (app.got_subcommand("status")) return statusMain(dir);
    if (app.got_subcommand("collect")) return collectMain(dir, !noPlots);
    if (app.got_subcommand("run-task")) return runTaskMain(dir, taskFile, task);
    o.haveRpt = app.count("--runs-per-task") > 0;
    o.haveThrottle = app.count("--throttle") > 0;
    return studyMain(o);
  } catch (const UsageError&) {
    throw;
  } catch (const std::invalid_argument& e) {
    std::cerr << "error: " << e.what() << '\n';
    return 2;
  } catch (const sail::FolderInUseError& e) {  // another sail_sweep holds the study folder
    std::cerr << "error: " << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << '\n';
    return 1;
  }
}

}  // namespace

int main(int argc, char** argv) {
  sail::cli::Tool tool("sail_sweep", kUsage,
                       "Parameter sweeps and Monte Carlo studies (docs/monte_carlo.md).");
  CLI::App& app = tool.app();
  SweepOptions o;
  addSweepOptions(app, o);
  std::string dir, taskFile;
  bool noPlots = false;
  int task = -1;
  CLI::App* status = app.add_subcommand("status", "sail_sweep status DIR: the runs' states");
  status->add_option("dir", dir, "the study folder")->required()->option_text("DIR");
  CLI::App* collect =
      app.add_subcommand("collect", "sail_sweep collect DIR: study.csv, study.json, plots/");
  collect->add_option("dir", dir, "the study folder")->required()->option_text("DIR");
  collect->add_flag("--no-plots", noPlots, "no plots");
  // The array task of a Slurm submission (written into its script by sail_sweep itself).
  CLI::App* runTask = app.add_subcommand("run-task", "")->group("");
  runTask->add_option("dir", dir)->required();
  runTask->add_option("--tasks", taskFile)->required();
  runTask->add_option("--task", task)->required()->check(sail::cli::integerIn({0, 1e9}));
  app.require_subcommand(0, 1);
  return tool.run(argc, argv, [&] { return dispatch(app, o, dir, noPlots, taskFile, task); });
}
