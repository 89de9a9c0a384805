#include "sail/scenarios/scenario_cli.h"

#include "sail/render/comparison.h"

#include "sail/scenarios/parallel_runs.h"
#include "sail/scenarios/scenario_config.h"
#include "sail/scenarios/scenario_runner.h"
#include "sail/common/errors.h"

#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <string>
#include <vector>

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
/// The comparison video of the runs that wrote their outputs (render/comparison.h).
void writeComparisonVideo(const std::vector<RunSummary>& results, const std::string& outDir) {
  std::vector<ComparisonRun> runs;
  for (const auto& r : results)
    if (fs::exists(fs::path(r.outDir) / "states.h5") &&
        fs::exists(fs::path(r.outDir) / "timeseries.csv"))
      runs.push_back({r.outDir, r.controller});
  if (runs.empty()) return;
  const std::string dir = (fs::path(outDir) / "comparison").string();
  try {
    const ComparisonResult c = renderComparison(runs, dir, ComparisonOptions{});
    std::cout << "  comparison video: " << (c.mp4.empty() ? dir + " (PNG frames)" : c.mp4) << " ("
              << c.frames << " frames rendered in " << std::fixed << std::setprecision(1)
              << c.renderSeconds << " s)\n";
  } catch (const std::exception& e) {
    std::cout << "  (comparison video failed: " << e.what() << ")\n";
  }
}
}  // namespace

int scenarioMain(int argc, char** argv, const ScenarioCliDefaults& d) {
  std::string file = d.builtinScenario, outDir, resumeDir;
  std::vector<Override> overrides;
  std::vector<std::string> childArgs;  // the arguments a parallel run process repeats
  int jobs = availableCores();
  bool render = true;
  const std::vector<std::string> args(argv + 1, argv + argc);
  try {
    bool haveFile = !d.builtinScenario.empty();
    for (size_t i = 0; i < args.size(); ++i) {
      const std::string& a = args[i];
      auto value = [&]() -> std::string {
        if (i + 1 >= args.size()) throw sail::InputError(a + " needs a value");
        return args[++i];
      };
      if (a == "--help" || a == "-h") {
        std::cout << "usage: " << d.usage << "\n\n"
                  << "  --out DIR          output folder (default out/<scenario name>)\n"
                  << "  --modes N          elastic modes kept (model.modes)\n"
                  << "  --duration S       simulated time [s] (simulation.duration_s)\n"
                  << "  --set key=value    override any scenario key, e.g. --set gains.k=4,\n"
                  << "                     --set controllers=[av1] (value parsed as YAML)\n"
                  << "  --jobs N           run up to N controllers at once as separate processes\n"
                  << "                     (default: the number of cores, " << availableCores()
                  << " here; 1: one after another in this process)\n"
                  << "  --no-render        no frames/video after the runs\n"
                  << "  --resume DIR       continue the interrupted run DIR (<out>/<controller>) from\n"
                  << "                     its checkpoint.json; give the scenario and options of the\n"
                  << "                     original run (output.checkpoint_interval_s; docs/checkpoints.md)\n"
                  << "Outputs per controller in <out>/<controller>/: timeseries.csv, summary.json,\n"
                  << "states.h5, plots/; see docs/scenarios.md.\n";
        return 0;
      } else if (a == "--out") {
        outDir = value();
      } else if (a == "--jobs") {
        const std::string v = value();
        std::size_t used = 0;
        int n = 0;
        try {
          n = std::stoi(v, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used != v.size() || n < 1 || n > 256)
          throw sail::InputError("--jobs: value '" + v + "' is not an integer in [1, 256]");
        jobs = n;
      } else if (a == "--resume") {
        resumeDir = value();
      } else if (a == "--no-render") {
        render = false;
      } else if (a == "--modes") {
        const std::string v = value();
        childArgs.insert(childArgs.end(), {a, v});
        overrides.push_back({"model.modes", v});
      } else if (a == "--duration") {
        const std::string v = value();
        childArgs.insert(childArgs.end(), {a, v});
        overrides.push_back({"simulation.duration_s", v});
      } else if (a == "--set") {
        const std::string v = value();
        childArgs.insert(childArgs.end(), {a, v});
        overrides.push_back(parseOverride(v));
      } else if (a.rfind("--", 0) == 0) {
        throw sail::InputError("unknown option '" + a + "' (see --help)");
      } else if (!haveFile) {
        file = a;
        childArgs.insert(childArgs.begin(), a);
        haveFile = true;
      } else {
        throw sail::InputError("unexpected argument '" + a + "' (see --help)");
      }
    }
    if (!haveFile) throw sail::InputError("no scenario file given (see --help)");
    if (!d.builtinScenario.empty()) file = (fs::path(findScenarioDir()) / file).string();
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\nusage: " << d.usage << '\n';
    return 2;
  }

  ScenarioConfig config;
  try {
    config = loadScenario(file, overrides);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << '\n';
    return 2;
  }
  if (!resumeDir.empty()) {
    if (!outDir.empty()) {
      std::cerr << "error: --resume continues the run in its own folder; --out cannot be given\n";
      return 2;
    }
    outDir = fs::path(resumeDir).lexically_normal().parent_path().string();
    if (outDir.empty()) outDir = ".";
  }
  if (outDir.empty()) outDir = (fs::path("out") / config.name).string();

  std::vector<RunSummary> results;
  try {
    // Several controllers and more than one job: one process per controller (HDF5 is not
    // thread-safe); otherwise one after another in this process.
    if (!resumeDir.empty())
      results = {resumeRun(config, resumeDir)};
    else if (jobs > 1 && config.controllers.size() > 1)
      results = runControllersInParallel(config, outDir, childArgs, jobs);
    else
      results = runScenario(config, outDir);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << '\n';
    return 2;
  }

  bool allOk = !results.empty();
  std::cout << "\nscenario '" << config.name << "': results in " << fs::absolute(outDir).string()
            << "\n";
  std::cout << "  controller  status       sim [s]  wall [s]  sim/wall  final err [deg]  "
               "settle [s]  b1 rms [mm/s]  s1 rms [mm/s]\n";
  for (const auto& r : results) {
    allOk = allOk && r.status == RunStatus::Completed;
    std::cout << "  " << std::left << std::setw(10) << r.controller << "  " << std::setw(11)
              << toString(r.status) << std::right << std::fixed << std::setprecision(0) << std::setw(8)
              << r.simTime << std::setprecision(1) << std::setw(10) << r.wallTime
              << std::setprecision(0) << std::setw(10)
              << (r.wallTime > 0 ? r.simTime / r.wallTime : 0.0) << std::setprecision(3)
              << std::setw(17) << r.finalAttitudeErrorDeg << std::setprecision(0) << std::setw(12)
              << r.settlingTime << std::setprecision(4) << std::setw(15)
              << 1e3 * r.b1TipVelocityRms << std::setw(15) << 1e3 * r.s1VelocityRms << '\n';
    if (!r.reason.empty()) std::cout << "      reason: " << r.reason << '\n';
  }

  // After all runs (sequential or parallel): frames of one run, then the comparison video
  // (one call here, once, for all runs).
  if (render && !d.renderController.empty() && !interruptRequested()) {
    for (const auto& r : results) {
      if (r.controller != d.renderController) continue;
      std::error_code ec;
      const fs::path self = fs::read_symlink("/proc/self/exe", ec);
      const fs::path tool = ec ? fs::path("sail_render") : self.parent_path() / "sail_render";
      const std::string framesDir = r.outDir + "/frames";
      const std::string cmd = "'" + tool.string() + "' --run '" + r.outDir + "' --frames '" +
                              framesDir + "' --every 60";
      std::cerr << "render: " << cmd << '\n';
      if (std::system(cmd.c_str()) == 0)
        std::cout << "  frames of the " << r.controller << " run: " << framesDir << '\n';
      else
        std::cout << "  (rendering frames failed; see the messages above)\n";
    }
  }
  if (d.comparisonVideo && !interruptRequested()) writeComparisonVideo(results, outDir);
  if (interruptRequested()) std::cout << "  interrupted: outputs hold the rows written so far\n";
  return allOk ? 0 : 1;
}

}  // namespace sail
