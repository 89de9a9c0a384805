#include "sail/scenarios/scenario_cli.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "sail/common/child_process.h"
#include "sail/common/cli.h"
#include "sail/common/errors.h"
#include "sail/common/files.h"
#include "sail/render/comparison.h"
#include "sail/scenarios/parallel_runs.h"
#include "sail/scenarios/run_folder.h"
#include "sail/scenarios/scenario_config.h"
#include "sail/scenarios/scenario_runner.h"

namespace fs = std::filesystem;

namespace sail {

std::string findScenarioDir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  std::vector<fs::path> candidates;
  if (!ec) {
    const fs::path bin = exe.parent_path();
    candidates.push_back(bin.parent_path().parent_path() / "scenarios" / "configs");
    candidates.push_back(bin.parent_path() / "share" / "sailsim" / "scenarios");
  }
#ifdef SAIL_SOURCE_DIR
  candidates.push_back(fs::path(SAIL_SOURCE_DIR) / "scenarios" / "configs");
#endif
  for (const auto& c : candidates)
    if (fs::is_directory(c)) return c.string();
  throw sail::IoError("cannot find the shipped scenario files (scenarios/configs)");
}

namespace {

// sail_render beside the running executable (the build's bin/ or the install's), else on PATH.
std::string sailRenderExecutable() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("sail_render") : (self.parent_path() / "sail_render").string();
}

// What a stopped or killed sail_render left in \p runDir: its temporary frames folders
// ("frames.tmp-<pid>-N", sail/common/files.h); the frames folder itself is only ever whole.
void removeFrameTemporaries(const std::string& runDir) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(runDir, ec))
    if (e.path().filename().string().rfind("frames.tmp-", 0) == 0) removeQuietly(e.path().string());
}

// sail_render's arguments for the frames of the run in \p runDir (every 60th saved state).
std::vector<std::string> frameRenderArgs(const std::string& runDir) {
  return {"--run", runDir, "--frames", runDir + "/frames", "--every", "60"};
}

// Runs \p exe with \p args (no shell: any path works), its output on ours, and waits; it dies
// with this process, and SIGINT/SIGTERM reaching this process are passed on to it (then the
// job is interrupted). Returns its exit code, 128 + the signal that ended it, or 127 if it
// could not start.
int runAndWait(const std::string& exe, const std::vector<std::string>& args) {
  std::vector<std::string> argv{exe};
  argv.insert(argv.end(), args.begin(), args.end());
  try {
    const ProcessResult r = runProcess(argv);
    if (r.interrupted) requestInterrupt();
    return r.termSignal ? 128 + r.termSignal : r.exitCode;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << '\n';
    return 127;
  }
}

/// The comparison video of the runs that wrote their outputs (render/comparison.h), made in a
/// staging folder and published as <out>/comparison as a whole (frames and video) when it was
/// made completely. Returns "" or why it failed (an interruption also requests the job's
/// interrupt).
std::string writeComparisonVideo(const std::vector<RunSummary>& results,
                                 const std::string& outDir) {
  std::vector<ComparisonRun> runs;
  for (const auto& r : results)
    if (fs::exists(fs::path(r.outDir) / "states.h5") &&
        fs::exists(fs::path(r.outDir) / "timeseries.csv"))
      runs.push_back({r.outDir, r.controller});
  if (runs.empty()) return "";
  const std::string dir = (fs::path(outDir) / "comparison").string();
  // SIGINT/SIGTERM while it is made (reading, rendering, encoding) stop it: nothing published.
  const SignalCatcher signals;
  std::string staging;
  // Messages name the published place, not the staging folder (which is gone by then).
  auto published = [&](std::string msg) {
    for (std::size_t at; !staging.empty() && (at = msg.find(staging)) != std::string::npos;)
      msg.replace(at, staging.size(), dir);
    return msg;
  };
  try {
    StagedFolder stage(dir);
    staging = stage.path();
    const ComparisonResult c = renderComparison(runs, stage.path(), ComparisonOptions{});
    if (signals.caught())
      throw InterruptedError(signals.caught(), "interrupted by " + signalName(signals.caught()));
    stage.publish();
    std::cout << "  comparison video: "
              << (c.mp4.empty() ? dir + " (PNG frames)" : dir + "/comparison.mp4") << " ("
              << c.frames << " frames rendered in " << std::fixed << std::setprecision(1)
              << c.renderSeconds << " s)\n";
    return "";
  } catch (const InterruptedError& e) {
    requestInterrupt();
    return published(std::string("comparison video not made: ") + e.what());
  } catch (const std::exception& e) {
    return published(std::string("comparison video failed: ") + e.what());
  }
}
}  // namespace

namespace {

// The command line of scenarioMain, parsed.
struct CliArgs {
  std::string file, outDir, resumeDir;
  std::vector<Override> overrides;
  std::vector<std::string> childArgs;  // the arguments a parallel run process repeats
  int jobs = availableCores();
  bool noRender = false;
  bool render = true;
  std::string framesOf;  // the controller whose run gets frames ("" = none)
  std::vector<std::string> modes, durations, sets;  // as given, in parse order below
};

// The options of the scenario executables into \p c (docs/command_line.md).
void addOptions(CLI::App& app, CliArgs& c, const ScenarioCliDefaults& d) {
  if (d.builtinScenario.empty())
    app.add_option("scenario", c.file, "the scenario file (YAML, docs/scenarios.md)")
        ->required()
        ->option_text("SCENARIO.yaml");
  // A single-valued option given twice: the later one wins, as with --set (scripts append
  // options to a command line they were given).
  const auto last = CLI::MultiOptionPolicy::TakeLast;
  app.add_option("--out", c.outDir, "output folder (default out/<scenario name>)")
      ->multi_option_policy(last)
      ->option_text("DIR");
  app.add_option("--modes", c.modes, "elastic modes kept (model.modes)")
      ->allow_extra_args(false)
      ->option_text("N");
  app.add_option("--duration", c.durations, "simulated time [s] (simulation.duration_s)")
      ->allow_extra_args(false)
      ->option_text("S");
  app.add_option("--set", c.sets,
                 "override any scenario key, e.g. --set gains.k=4, "
                 "--set controllers=[av1] (value parsed as YAML); repeatable")
      ->allow_extra_args(false)
      ->option_text("key=value");
  app.add_option("--jobs", c.jobs,
                 "run up to N controllers at once as separate processes "
                 "(default: the number of cores, " +
                     std::to_string(availableCores()) +
                     " here; 1: one after another in this process)")
      ->check(cli::integerIn({1, 256}))
      ->multi_option_policy(last)
      ->option_text("N");
  app.add_option("--frames-of", c.framesOf,
                 "render frames of controller NAME's run with sail_render (into "
                 "<out>/NAME/frames; with --jobs > 1 as soon as that run completes, beside the "
                 "remaining runs)" +
                     (d.renderController.empty() ? "" : "; default " + d.renderController))
      ->option_text("NAME");
  app.add_flag("--no-render", c.noRender, "no frames/video after the runs");
  app.add_option("--resume", c.resumeDir,
                 "continue the interrupted run DIR (<out>/<controller>) from its checkpoint.json; "
                 "give the scenario and options of the original run "
                 "(output.checkpoint_interval_s; docs/checkpoints.md)")
      ->option_text("DIR");
  app.footer(
      "Outputs per controller in <out>/<controller>/: timeseries.csv, summary.json,\n"
      "states.h5, plots/; see docs/scenarios.md.");
}

// The overrides (--modes, --duration, --set in the order given: a later one wins) and the
// arguments each run process repeats. Throws InputError for a bad --set or --frames-of.
void finishArgs(const CLI::App& app, CliArgs& c, const ScenarioCliDefaults& d) {
  std::map<std::string, std::size_t> used;
  for (const CLI::Option* o : app.parse_order()) {
    const std::string name = o->get_name();
    const std::string key = name == "--modes"      ? "model.modes"
                            : name == "--duration" ? "simulation.duration_s"
                                                   : "";
    if (name != "--modes" && name != "--duration" && name != "--set") continue;
    const std::string v = o->results().at(used[name]++);
    c.childArgs.insert(c.childArgs.end(), {name, v});
    c.overrides.push_back(key.empty() ? parseOverride(v) : Override{key, v});
  }
  c.render = !c.noRender;
  if (c.framesOf.empty())
    c.framesOf = d.renderController;
  else
    c.framesOf = toString(parseRunController(c.framesOf));
  if (d.builtinScenario.empty()) {
    c.childArgs.insert(c.childArgs.begin(), c.file);
  } else {
    c.file = (fs::path(findScenarioDir()) / d.builtinScenario).string();
  }
}

// The checks that need the scenario; fills in the output folder. Throws InputError.
void resolveOutputs(CliArgs& a, const ScenarioConfig& config) {
  if (!a.resumeDir.empty()) {
    if (!a.outDir.empty())
      throw sail::InputError("--resume continues the run in its own folder; --out cannot be given");
    a.outDir = fs::path(a.resumeDir).lexically_normal().parent_path().string();
    if (a.outDir.empty()) a.outDir = ".";
  }
  if (a.outDir.empty()) a.outDir = (fs::path("out") / config.name).string();
  if (!a.render || a.framesOf.empty() || !a.resumeDir.empty()) {
    a.framesOf.clear();
    return;
  }
  bool listed = false;
  for (const RunController& rc : config.controllers) listed = listed || toString(rc) == a.framesOf;
  if (!listed) {
    std::string names;
    for (const RunController& rc : config.controllers)
      names += (names.empty() ? "" : ", ") + toString(rc);
    throw sail::InputError("--frames-of: controller '" + a.framesOf +
                           "' is not one of the scenario's controllers (" + names + ")");
  }
}

// The runs: a resume, parallel processes, or one after another in this process. With parallel
// processes the frames of a.framesOf are made as soon as that run completes, in a free slot
// beside the remaining runs (the main job: during the third run on two cores); \p frames then
// says how that went.
std::vector<RunSummary> runAll(const ScenarioConfig& config, const CliArgs& a,
                               std::vector<FollowUpTask>& frames,
                               std::vector<std::string>& failed) {
  if (!a.resumeDir.empty()) return {resumeRun(config, a.resumeDir)};
  if (a.jobs > 1 && config.controllers.size() > 1) {
    if (!a.framesOf.empty()) {
      const std::string runDir = (fs::path(a.outDir) / a.framesOf).string();
      frames.push_back({a.framesOf, "frames(" + a.framesOf + ")", sailRenderExecutable(),
                        frameRenderArgs(runDir),
                        (fs::path(a.outDir) / ("." + a.framesOf + ".render.log")).string()});
    }
    return runControllersInParallel(config, a.outDir, a.childArgs, a.jobs, &frames, &failed);
  }
  return runScenario(config, a.outDir, &failed);
}

// The settling time for the table: "never" when the run ended more than 1 deg off, "-" for a
// run without samples.
std::string settleText(const RunSummary& r) {
  if (r.simTime <= 0 && r.status != RunStatus::Completed) return "-";
  if (!r.settled || !std::isfinite(r.settlingTime)) return "never";
  std::ostringstream s;
  s << std::fixed << std::setprecision(0) << r.settlingTime;
  return s.str();
}

// The results table; true when every run completed.
bool printResults(const ScenarioConfig& config, const std::string& outDir,
                  const std::vector<RunSummary>& results) {
  bool allOk = !results.empty();
  std::cout << "\nscenario '" << config.name << "': results in " << fs::absolute(outDir).string()
            << "\n";
  std::cout << "  controller  status       sim [s]  wall [s]  sim/wall  final err [deg]  "
               "settle [s]  b1 rms [mm/s]  s1 rms [mm/s]\n";
  for (const auto& r : results) {
    allOk = allOk && r.status == RunStatus::Completed;
    std::cout << "  " << std::left << std::setw(10) << r.controller << "  " << std::setw(11)
              << toString(r.status) << std::right << std::fixed << std::setprecision(0)
              << std::setw(8) << r.simTime << std::setprecision(1) << std::setw(10) << r.wallTime
              << std::setprecision(0) << std::setw(10)
              << (r.wallTime > 0 ? r.simTime / r.wallTime : 0.0) << std::setprecision(3)
              << std::setw(17) << r.finalAttitudeErrorDeg << std::setprecision(0) << std::setw(12)
              << settleText(r) << std::setprecision(4) << std::setw(15) << 1e3 * r.b1TipVelocityRms
              << std::setw(15) << 1e3 * r.s1VelocityRms << '\n';
    if (!r.reason.empty()) std::cout << "      reason: " << r.reason << '\n';
  }
  return allOk;
}

// The frames of \p controller's run, unless they were rendered during the parallel runs
// (\p frames says how that went; its log moves into the run folder as render.log). Returns ""
// or why they failed.
std::string renderFramesAfterRuns(const std::string& controller,
                                  const std::vector<RunSummary>& results,
                                  std::vector<FollowUpTask>& frames) {
  for (const auto& r : results) {
    if (r.controller != controller) continue;
    if (r.status != RunStatus::Completed) {
      // Frames of a run that failed would show a maneuver that did not happen as planned.
      std::cout << "  frames of the " << r.controller << " run: not rendered, the run "
                << toString(r.status) << (r.reason.empty() ? "" : " (" + r.reason + ")") << '\n';
      continue;
    }
    int code = 0;
    std::string see = " (see the messages above)";
    if (!frames.empty() && frames[0].exitCode >= 0) {
      const std::string log = r.outDir + "/render.log";
      std::error_code ec;
      fs::rename(frames[0].log, log, ec);
      code = frames[0].exitCode;
      see = "; see " + (ec ? frames[0].log : log);
    } else {  // sequential runs: render now
      const std::vector<std::string> args = frameRenderArgs(r.outDir);
      std::cerr << "render: " << sailRenderExecutable();
      for (const std::string& a : args) std::cerr << ' ' << a;
      std::cerr << '\n';
      code = runAndWait(sailRenderExecutable(), args);
    }
    if (code != 0) {
      removeFrameTemporaries(r.outDir);
      return "rendering the frames (and run.mp4) of the " + r.controller +
             " run failed with exit code " + std::to_string(code) + see +
             "; no frames folder published";
    }
    std::cout << "  frames of the " << r.controller << " run: " << r.outDir << "/frames\n";
  }
  return "";
}

// The planned runs that did not start (a signal came first): named, so that the job can say
// so and exit non-zero; a job is complete only when every planned run completed.
std::vector<std::string> runsNotStarted(const ScenarioConfig& config,
                                        const std::vector<RunSummary>& results) {
  std::vector<std::string> missing;
  for (const RunController& c : config.controllers) {
    const std::string name = toString(c);
    bool ran = false;
    for (const RunSummary& r : results) ran = ran || r.controller == name;
    if (!ran) missing.push_back(name);
  }
  return missing;
}

}  // namespace

int scenarioMain(int argc, char** argv, const ScenarioCliDefaults& d) {
  cli::Tool tool(d.name, d.usage, d.description);
  CliArgs a;
  addOptions(tool.app(), a, d);
  if (const std::optional<int> rc = tool.parse(argc, argv)) return *rc;
  try {
    finishArgs(tool.app(), a, d);
  } catch (const std::exception& e) {
    return tool.usageError(e.what());
  }
  ScenarioConfig config;
  std::vector<RunSummary> results;
  std::vector<FollowUpTask> frames;  // frames rendered during the parallel runs
  std::vector<std::string> failed;   // outputs of the job (not of one run) that failed
  try {
    config = loadScenario(a.file, a.overrides);
    resolveOutputs(a, config);
    results = runAll(config, a, frames, failed);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << '\n';
    return 2;
  }
  bool allOk = printResults(config, a.outDir, results);
  if (a.resumeDir.empty()) {
    const std::vector<std::string> missing = runsNotStarted(config, results);
    for (const std::string& m : missing)
      std::cout << "  " << m << ": not run (the job was stopped before it started)\n";
    allOk = allOk && missing.empty();
  }
  // After all runs: the frames of one run, then the comparison video (once, for all runs),
  // holding the output folder's lock as the runs did.
  const bool post =
      (!a.framesOf.empty() || (a.render && d.comparisonVideo)) && !interruptRequested();
  if (post) {
    std::optional<OutputFolderLock> lock;
    try {
      if (!outputLockInherited(a.outDir)) lock.emplace(a.outDir);
      if (!a.framesOf.empty() && !interruptRequested()) {
        const std::string why = renderFramesAfterRuns(a.framesOf, results, frames);
        if (!why.empty()) failed.push_back(why);
      }
      if (a.render && d.comparisonVideo && !interruptRequested()) {
        const std::string why = writeComparisonVideo(results, a.outDir);
        if (!why.empty()) failed.push_back(why);
      }
    } catch (const std::exception& e) {
      failed.push_back(std::string("frames and comparison video not made: ") + e.what());
    }
  }
  for (const std::string& f : failed) std::cout << "  FAILED output: " << f << '\n';
  if (interruptRequested()) std::cout << "  interrupted: outputs hold the rows written so far\n";
  return allOk && failed.empty() && !interruptRequested() ? 0 : 1;
}

}  // namespace sail
