// bench_control_interval: where the time of a control interval goes, for the paper maneuver
// (scenarios/configs/paper_maneuver.yaml) on the real sail, through the same sail::Simulation
// that sail_run uses (no outputs). For each mode count it runs, interleaved and repeated
// (best of --repeat), on process CPU time (the machine may be loaded):
//   none      no controller: the integration floor (the integrator takes its own steps)
//   tick      a 10 Hz event handler that does nothing: Simbody's cost of stopping the
//             integrator at every update (one step per interval at least)
//   hold      the same handler rewriting the vane angles unchanged (Stage::Dynamics invalidated)
//   <ctrl>    the controller (attitude, av1, ...)
// and prints sim-s per CPU-s, the ratio to "none", and the per-interval breakdown.
//
// The integrator is the scenario's default for each case (rk3 for the controlled ones: tick,
// hold and the controllers; rk_merson for none; docs/scenarios.md) unless --integrator names one.
// scripts/bench_instructions.py counts the instructions of the same cases under callgrind.
//
// usage: bench_control_interval MODEL.h5 [--modes 20,100] [--duration 500]
//                               [--controllers attitude,av1] [--repeat 3] [--integrator NAME]
#include <Simbody.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "sail/common/cli.h"
#include "sail/controllers/controllers.h"
#include "sail/modal_model/modal_model.h"
#include "sail/scenarios/scenario_cli.h"
#include "sail/scenarios/scenario_config.h"
#include "sail/scenarios/simulation.h"

namespace {

double cpuSeconds() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// A periodic handler that does nothing (or rewrites the angles unchanged).
class Tick : public SimTK::PeriodicEventHandler {
 public:
  Tick(double period, const sail::FlexibleSail* sail) : PeriodicEventHandler(period), sail_(sail) {}
  void handleEvent(SimTK::State& s, SimTK::Real, bool& terminate) const override {
    terminate = false;
    if (sail_) sail_->setVaneAngles(s, sail_->getVaneAngles(s));
  }

 private:
  const sail::FlexibleSail* sail_;
};

struct Result {
  double cpu = 1e300;  // [s] best of the repeats
  long steps = 0, realizations = 0, updates = 0;
  std::string integrator;
  sail::ControllerTimings timings;
};

Result runOnce(const sail::ScenarioConfig& c, const sail::ModalModel& model,
               const std::string& what) {
  const bool isController = what != "none" && what != "tick" && what != "hold";
  sail::Simulation sim(c, model, isController ? what : "none");
  if (what == "tick") sim.addEventHandler(new Tick(1.0 / c.controlRateHz, nullptr));
  if (what == "hold") sim.addEventHandler(new Tick(1.0 / c.controlRateHz, &sim.getSail()));
  sim.initialize();
  const double t0 = cpuSeconds();
  sim.advanceTo(c.duration);
  Result r;
  r.cpu = cpuSeconds() - t0;
  r.integrator = sail::toString(sim.getIntegratorType());
  r.steps = sim.getIntegrator().getNumStepsTaken();
  r.realizations = sim.getIntegrator().getNumRealizations();
  if (sim.getController()) {
    r.updates = sim.getController()->getNumUpdates();
    r.timings = sim.getController()->getTimings();
  }
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  sail::cli::Tool tool("bench_control_interval",
                       "bench_control_interval MODEL.h5 [--modes 20,100] [--duration 500] "
                       "[--controllers attitude,av1] [--repeat 3] [--integrator NAME]",
                       "Where the time of a control interval goes (docs/performance.md).");
  CLI::App& app = tool.app();
  std::string modelFile;
  std::vector<std::string> modes{"20", "100"}, controllers{"attitude", "av1"};
  std::string duration = "500", integrator;
  int repeat = 3;
  app.add_option("model", modelFile, "modal model file")->required()->option_text("MODEL.h5");
  app.add_option("--modes", modes, "mode counts (default 20,100)")
      ->delimiter(',')
      ->allow_extra_args(false)
      ->option_text("N,N,...");
  app.add_option("--duration", duration, "simulated time [s] (default 500)")->option_text("S");
  app.add_option("--controllers", controllers, "controllers (default attitude,av1)")
      ->delimiter(',')
      ->allow_extra_args(false)
      ->option_text("A,B,...");
  app.add_option("--repeat", repeat, "interleaved repeats, best taken (default 3)")
      ->check(sail::cli::integerIn({1, 1000}))
      ->option_text("N");
  app.add_option("--integrator", integrator,
                 "integrator of every case (default: the scenario's default per case)")
      ->option_text("NAME");
  if (const std::optional<int> rc = tool.parse(argc, argv)) return *rc;
  setenv("SAIL_CONTROLLER_TIMINGS", "1", 1);  // the allocation/update split below
  const sail::ModalModel model = sail::readModalModel(modelFile);
  const std::string scenario =
      (std::filesystem::path(sail::findScenarioDir()) / "paper_maneuver.yaml").string();
  std::vector<std::string> cases{"none", "tick", "hold"};
  cases.insert(cases.end(), controllers.begin(), controllers.end());

  std::printf(
      "paper maneuver, %s s simulated, accuracy 1e-6, 10 Hz; process CPU time, best of %d "
      "interleaved repeats\n",
      duration.c_str(), repeat);
  for (const std::string& m : modes) {
    std::vector<sail::Override> set{{"model.file", modelFile},
                                    {"model.sail", "''"},
                                    {"model.modes", m},
                                    {"simulation.duration_s", duration}};
    if (!integrator.empty()) set.emplace_back("simulation.integrator", integrator);
    const sail::ScenarioConfig c = sail::loadScenario(scenario, set);
    std::map<std::string, Result> best;
    for (int k = 0; k < repeat; ++k)
      for (const std::string& what : cases) {
        const Result r = runOnce(c, model, what);
        Result& b = best[what];
        if (r.cpu < b.cpu) b = r;
      }
    const double T = c.duration, intervals = T * c.controlRateHz;
    const Result& none = best["none"];
    std::printf("\n%s modes\n  %-9s %-11s %12s %10s %8s %12s %14s\n", m.c_str(), "case",
                "integrator", "sim-s/CPU-s", "vs none", "steps", "realizations", "us/interval*");
    for (const std::string& what : cases) {
      const Result& r = best[what];
      std::printf("  %-9s %-11s %12.0f %10.2f %8ld %12ld %14.1f\n", what.c_str(),
                  r.integrator.c_str(), T / r.cpu, none.cpu / r.cpu, r.steps, r.realizations,
                  1e6 * (r.cpu - none.cpu) / intervals);
    }
    std::printf("  * CPU time per 0.1 s interval above the 'none' floor\n");
    const Result& tick = best["tick"];
    const Result& hold = best["hold"];
    for (const std::string& ctrl : controllers) {
      const Result& r = best[ctrl];
      const double perInterval = 1e6 * (r.cpu - none.cpu) / intervals;
      const double update = r.updates ? 1e6 * r.timings.totalSeconds / r.updates : 0;
      const double alloc = r.updates ? 1e6 * r.timings.allocationSeconds / r.updates : 0;
      std::printf(
          "  %s per-interval breakdown [us]: total %.1f = allocation %.1f + sensors/law/"
          "state I/O %.1f + event handling and integrator restart %.1f + extra integration"
          " %.1f\n",
          ctrl.c_str(), perInterval, alloc, update - alloc, 1e6 * (hold.cpu - none.cpu) / intervals,
          perInterval - update - 1e6 * (hold.cpu - none.cpu) / intervals);
      std::printf(
          "    (of the event handling: %.1f us is Simbody's stop at a no-op event, 'tick')\n",
          1e6 * (tick.cpu - none.cpu) / intervals);
    }
  }
  return 0;
}
