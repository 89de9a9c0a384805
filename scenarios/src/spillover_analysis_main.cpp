// spillover_analysis [--modes N] [--out DIR] [--set key=value ...]: the linear closed-loop
// analysis of each controller (controllers/closed_loop_analysis.h) on the scenario's model,
// with 20 modes and with model.modes; writes spillover.json, eigenvalues_<controller>.csv and
// plots/eigenvalues.png to out/spillover_analysis/ and prints a table.
// --discrete [--rate-hz R] [--json FILE]: the sampled loop (controllers/discrete_closed_loop.h);
// --min-rate [--json FILE]: the lowest stable control rate (spillover_discrete.h).
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "sail/common/cli.h"
#include "sail/common/errors.h"
#include "sail/controllers/closed_loop_analysis.h"
#include "sail/controllers/control.h"
#include "sail/modal_model/modal_model.h"
#include "sail/scenarios/run_output.h"
#include "sail/scenarios/scenario_cli.h"
#include "sail/scenarios/scenario_config.h"
#include "sail/scenarios/scenario_runner.h"
#include "spillover_discrete.h"

namespace fs = std::filesystem;

namespace {

// One row of the printed table.
void printRow(const std::string& name, int n, const sail::ClosedLoopAnalysis& a) {
  std::cout << std::left << std::setw(10) << name << std::right << std::setw(7) << n
            << std::scientific << std::setprecision(3) << std::setw(22) << a.maxRealAttitudeElastic
            << std::setw(21) << a.maxRealTrajectory << "  [" << a.dampingSymMinEig << ", "
            << a.dampingSymMaxEig << "]" << std::setw(16) << a.stiffnessSymMinEig << std::setw(17)
            << a.dampingSymMinEigAll << std::setw(18) << a.splitModal.reassemblyError
            << std::defaultfloat << '\n';
}

nlohmann::json analysisJson(const std::string& name, int n, const sail::ClosedLoopAnalysis& a) {
  return {{"controller", name},
          {"modes", n},
          {"k_v_N_s_m", a.kV},
          {"max_real_all", a.maxRealAll},
          {"max_real_attitude_elastic", a.maxRealAttitudeElastic},
          {"max_real_trajectory", a.maxRealTrajectory},
          {"damping_sym_min_eig", a.dampingSymMinEig},
          {"damping_sym_max_eig", a.dampingSymMaxEig},
          {"stiffness_sym_min_eig", a.stiffnessSymMinEig},
          {"damping_sym_min_eig_all", a.dampingSymMinEigAll},
          {"damping_skew_norm", a.dampingSkewNorm},
          {"eq28_split_modal",
           {{"reassembly_error", a.splitModal.reassemblyError},
            {"P_min_eig", a.splitModal.P_minEig},
            {"N_max_eig", a.splitModal.N_maxEig}}},
          {"eq28_split_hub",
           {{"reassembly_error", a.splitHub.reassemblyError},
            {"P_min_eig", a.splitHub.P_minEig},
            {"N_max_eig", a.splitHub.N_maxEig}}}};
}

void writeEigenvalueCsv(const std::string& csvPath, const sail::ClosedLoopAnalysis& a) {
  std::ostringstream csv;
  csv << "real_1_s,imag_1_s\n" << std::setprecision(12);
  for (int i = 0; i < a.eigenvalues.size(); ++i)
    csv << a.eigenvalues[i].real() << ',' << a.eigenvalues[i].imag() << '\n';
  sail::writeFileAtomically(csvPath, csv.str());
}

// Eigenvalue map (gnuplot without a shell, complete PNGs only: run_output.h; skipped when it
// is missing). Returns "" or why the figure failed.
std::string plotEigenvalues(const std::string& outDir, int modes,
                            const std::vector<std::string>& csvs,
                            const std::vector<std::string>& labels) {
  if (csvs.empty()) return "";
  const std::string png = outDir + "/plots/eigenvalues.png";
  std::ostringstream gp;
  gp << "set terminal pngcairo noenhanced size 1200,700 font 'Sans,10'\nset output outfile\n"
     << "set datafile separator ','\n"
     << "set datafile columnheaders\nset grid\nset xlabel 'real part [1/s]'\n"
     << "set ylabel 'imaginary part [rad/s]'\nset title 'Closed-loop eigenvalues, " << modes
     << " modes (all in the left half-plane or on the axis)'\nplot ";
  const char* pts[] = {"7", "6", "2"};
  for (size_t i = 0; i < csvs.size(); ++i)
    gp << (i ? ", " : "") << sail::gnuplotFileName(csvs[i], png) << " using 1:2 with points pt "
       << pts[i % 3] << " ps 0.8 title " << sail::gnuplotString(labels[i]);
  gp << "\n";
  const sail::FigureOutcome o = sail::drawGnuplotFigure(gp.str(), png);
  return o.failed() ? o.message : "";
}

// Analyses each controller with 20 modes and with model.modes; writes the files, prints the
// table.
void analyse(const sail::ScenarioConfig& c, const std::string& outDir) {
  const std::string modelFile = sail::prepareModelFile(c);
  const sail::ModalModel model = sail::readModalModel(modelFile);
  sail::Gains gains;
  gains.k = c.k;
  gains.kPrime = c.kPrime;
  gains.kV = c.kV;

  std::vector<int> modeCounts{std::min(20, c.modes)};
  if (c.modes != modeCounts[0]) modeCounts.push_back(c.modes);
  nlohmann::json all = nlohmann::json::array();
  std::cout << "controller  modes  max Re (att+elastic)  max Re (trajectory)  D_sym eig range "
               "(att+el)        K_sym min eig  D_sym min (all)  Eq.28 reassembly\n";
  std::vector<std::string> csvs, labels;
  for (const sail::RunController& rc : c.controllers) {
    if (!rc) continue;  // "none": nothing to analyse
    const sail::ControllerType type = *rc;
    const std::string name = sail::toString(type);
    for (int n : modeCounts) {
      const sail::ControlModel cm = sail::ControlModel::fromModalModel(model, n);
      const sail::ClosedLoopAnalysis a = sail::analyzeClosedLoop(type, cm, gains);
      printRow(name, n, a);
      all.push_back(analysisJson(name, n, a));
      if (n == modeCounts.back()) {
        const std::string csvPath = outDir + "/eigenvalues_" + name + ".csv";
        writeEigenvalueCsv(csvPath, a);
        csvs.push_back(csvPath);
        labels.push_back(name);
      }
    }
  }
  sail::writeFileAtomically(outDir + "/spillover.json", all.dump(2) + "\n");
  const std::string failed = plotEigenvalues(outDir, modeCounts.back(), csvs, labels);
  if (!failed.empty()) throw sail::IoError(failed);
}

}  // namespace

int main(int argc, char** argv) {
  sail::cli::Tool tool(
      "spillover_analysis",
      "spillover_analysis [--discrete [--rate-hz R] | --min-rate] [--json FILE] [--modes N] "
      "[--out DIR] [--set key=value ...]",
      "The linear closed-loop analysis of each controller on the model of\n"
      "scenarios/configs/spillover_analysis.yaml, with 20 modes and with model.modes:\n"
      "spillover.json, eigenvalues_<controller>.csv and plots/eigenvalues.png in the\n"
      "output folder, and a table. --discrete: the sampled loop at R Hz (z-plane\n"
      "eigenvalues, margins, Bode and Nyquist figures); --min-rate: the lowest stable\n"
      "control rate per controller and mode count (docs/controllers.md).");
  CLI::App& app = tool.app();
  std::string outDir;
  std::vector<std::string> modes, sets;
  bool discrete = false, minRate = false;
  double rateHz = 0;
  std::string jsonPath;
  CLI::Option* discreteOpt =
      app.add_flag("--discrete", discrete, "analyse the sampled (discrete-time) closed loop");
  app.add_flag("--min-rate", minRate, "find the lowest stable control rate (bisection)")
      ->excludes(discreteOpt);
  app.add_option("--rate-hz", rateHz, "control rate of --discrete (default control.rate_hz)")
      ->check(sail::cli::numberIn({0, 1e6, true, false}, "a rate in (0, 1e6] Hz"))
      ->needs(discreteOpt)
      ->option_text("R");
  sail::spillover::AllocationModel allocation = sail::spillover::AllocationModel::Linearised;
  sail::cli::addChoice(app, "--allocation", allocation, sail::spillover::allocationModels(),
                       "vane allocation in the sampled loop: linearised at the hold of the "
                       "target (default) or exact (the demand achieved, nothing else)")
      ->option_text("linearised|exact");
  app.add_option("--json", jsonPath,
                 "JSON result of --discrete/--min-rate ('-': standard output; default "
                 "discrete.json / min_rate.json in the output folder)")
      ->option_text("FILE");
  app.add_option("--out", outDir, "output folder (default out/spillover_analysis)")
      ->option_text("DIR");
  app.add_option("--modes", modes, "elastic modes kept (model.modes)")
      ->allow_extra_args(false)
      ->option_text("N");
  app.add_option("--set", sets, "override any scenario key (value parsed as YAML); repeatable")
      ->allow_extra_args(false)
      ->option_text("key=value");
  if (const std::optional<int> rc = tool.parse(argc, argv)) return *rc;
  try {
    // --modes and --set in the order given (a later one wins).
    std::vector<sail::Override> overrides;
    std::size_t m = 0, k = 0;
    for (const CLI::Option* o : app.parse_order())
      if (o->get_name() == "--modes")
        overrides.push_back({"model.modes", modes.at(m++)});
      else if (o->get_name() == "--set")
        overrides.push_back(sail::parseOverride(sets.at(k++)));
    const sail::ScenarioConfig c = sail::loadScenario(
        (fs::path(sail::findScenarioDir()) / "spillover_analysis.yaml").string(), overrides);
    if (outDir.empty()) outDir = (fs::path("out") / c.name).string();
    fs::create_directories(outDir + "/plots");
    if (discrete)
      sail::spillover::analyseDiscrete(c, rateHz > 0 ? rateHz : c.controlRateHz, outDir,
                                       jsonPath.empty() ? outDir + "/discrete.json" : jsonPath,
                                       allocation);
    else if (minRate)
      sail::spillover::analyseMinRate(c, jsonPath.empty() ? outDir + "/min_rate.json" : jsonPath,
                                      allocation);
    else
      analyse(c, outDir);
    (jsonPath == "-" ? std::cerr : std::cout)
        << "\nresults in " << fs::absolute(outDir).string() << "\n";
    return 0;
  } catch (const std::invalid_argument& e) {
    std::cerr << "error: " << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {  // a file or figure that could not be written
    std::cerr << "error: " << e.what() << '\n';
    return 1;
  }
}
