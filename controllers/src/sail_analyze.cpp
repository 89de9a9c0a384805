// sail_analyze: linear closed-loop analysis of one controller on a modal model file
// (paper Eq. 22, 26, 28, 32; docs/controllers.md).
//
//   sail_analyze --model FILE.h5 [--modes N] --controller attitude|av1|av2 [--json]
//                [--k K] [--kprime KP] [--kv KV] [--no-eigenvalues]   (sail_analyze --help)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "sail/common/cli.h"
#include "sail/common/errors.h"
#include "sail/controllers/closed_loop_analysis.h"
#include "sail/geometry/constants.h"
#include "sail/modal_model/modal_model.h"

namespace {

struct CliOptions {
  std::string modelFile, controller;
  int modes = -1;
  bool json = false, eigenvalues = true;
  sail::Gains gains;
};

// The options of sail_analyze into \p o (docs/command_line.md).
void addOptions(CLI::App& app, CliOptions& o) {
  // A gain: finite and > 0 (nan, inf, 0 and negative values used to fall back to the default
  // silently, or gave an open-loop "closed loop").
  const CLI::Validator gain =
      sail::cli::numberIn({0, INFINITY, true, true}, "a finite gain > 0, valid range (0, inf)");
  app.add_option("--model", o.modelFile, "modal model file")->required()->option_text("FILE.h5");
  app.add_option("--controller", o.controller, "the controller analysed")
      ->required()
      ->option_text("attitude|av1|av2");
  app.add_option("--modes", o.modes, "elastic modes kept (default: all in the file)")
      ->check(sail::cli::integerIn({0, 1e9}))
      ->option_text("N");
  app.add_flag("--json", o.json, "the report as JSON on standard output instead of the table");
  app.add_flag("!--no-eigenvalues", o.eigenvalues, "leave the eigenvalues out of the report");
  app.add_option("--k", o.gains.k, "gain k [N m] (default 5)")->check(gain)->option_text("K");
  app.add_option("--kprime", o.gains.kPrime, "gain k' [N m s/rad] (default 2500)")
      ->check(gain)
      ->option_text("KP");
  app.add_option("--kv", o.gains.kV, "tip-velocity gain of av1/av2 [N s/m] (default k'/(2 L_b^2))")
      ->check(gain)
      ->option_text("KV");
}

// The analysis as a table (and the eigenvalues sorted by real part).
void printReport(const CliOptions& o, sail::ControllerType type,
                 const sail::ClosedLoopAnalysis& r) {
  std::printf("closed-loop analysis: controller %s, %d modes, model %s\n",
              sail::toString(type).c_str(), r.modes, o.modelFile.c_str());
  std::printf("gains: k = %g N m, k' = %g N m s/rad, k_v = %g N s/m\n", o.gains.k, o.gains.kPrime,
              r.kV);
  std::printf("%-44s %14s\n", "quantity", "value");
  auto row = [](const char* name, double v) { std::printf("%-44s %14.6e\n", name, v); };
  row("max real part, attitude+elastic [1/s]", r.maxRealAttitudeElastic);
  row("max real part, trajectory [1/s]", r.maxRealTrajectory);
  row("max real part, all [1/s]", r.maxRealAll);
  row("trajectory feedback norm", r.trajectoryFeedbackNorm);
  row("damping sym. part min eig (att+el)", r.dampingSymMinEig);
  row("damping sym. part max eig (att+el)", r.dampingSymMaxEig);
  row("damping skew part max |entry| (att+el)", r.dampingSkewNorm);
  row("stiffness sym. part min eig (att+el)", r.stiffnessSymMinEig);
  row("stiffness sym. part max eig (att+el)", r.stiffnessSymMaxEig);
  row("damping sym. part min eig (all)", r.dampingSymMinEigAll);
  row("hub coords: damping sym min eig (att+el)", r.hubDampingSymMinEig);
  row("hub coords: damping sym min eig (all)", r.hubDampingSymMinEigAll);
  row("Eq. 28 split (hub) reassembly error", r.splitHub.reassemblyError);
  row("Eq. 28 split (hub) P min eig", r.splitHub.P_minEig);
  row("Eq. 28 split (hub) N max eig", r.splitHub.N_maxEig);
  row("Eq. 28 split (modal) reassembly error", r.splitModal.reassemblyError);
  if (o.eigenvalues) {
    const auto eig = sail::sortedByRealPart(r.eigenvalues);
    std::printf("\n%5s %16s %16s %12s %10s\n", "#", "Re [1/s]", "Im [rad/s]", "f [Hz]", "zeta");
    for (std::size_t i = 0; i < eig.size(); ++i) {
      const double w = std::abs(eig[i]);
      std::printf("%5zu %16.8e %16.8e %12.6f %10.6f\n", i + 1, eig[i].real(), eig[i].imag(),
                  eig[i].imag() / (2 * sail::kPi), w > 0 ? -eig[i].real() / w : 0.0);
    }
  }
}

int analyze(const CliOptions& o) {
  try {
    const sail::ControllerType type = sail::parseControllerType(o.controller);
    const sail::ModalModel model = sail::readModalModel(o.modelFile);
    const sail::ControlModel cm = sail::ControlModel::fromModalModel(model, o.modes);
    const sail::ClosedLoopAnalysis r = sail::analyzeClosedLoop(type, cm, o.gains);
    if (o.json)
      std::cout << sail::closedLoopReportJson(type, o.gains, r, o.modelFile, o.eigenvalues) << "\n";
    else
      printReport(o, type, r);
  } catch (const std::exception& e) {
    std::cerr << "sail_analyze: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  sail::cli::Tool tool("sail_analyze",
                       "sail_analyze --model FILE.h5 --controller attitude|av1|av2 [--modes N] "
                       "[--json]\n                    [--k K] [--kprime KP] [--kv KV] "
                       "[--no-eigenvalues]",
                       "Linear closed-loop analysis of one controller on a modal model file "
                       "(paper Eq. 22, 26, 28, 32;\ndocs/controllers.md).");
  CliOptions o;
  addOptions(tool.app(), o);
  return tool.run(argc, argv, [&] { return analyze(o); });
}
