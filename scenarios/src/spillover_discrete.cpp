#include "spillover_discrete.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "sail/common/errors.h"
#include "sail/common/files.h"
#include "sail/controllers/discrete_closed_loop.h"
#include "sail/modal_model/modal_model.h"
#include "sail/scenarios/run_output.h"
#include "sail/scenarios/scenario_runner.h"

namespace sail::spillover {

const ChoiceTable<AllocationModel>& allocationModels() {
  static const ChoiceTable<AllocationModel> table{{AllocationModel::Linearised, "linearised"},
                                                  {AllocationModel::Exact, "exact"}};
  return table;
}

namespace {

// The controllers to analyse and the model, with the allocation linearised at the hold of the
// target attitude (zero lateral demand, the scenario's Sun direction).
struct Setup {
  ModalModel model;
  Gains gains;
  std::vector<ControllerType> controllers;
  Eigen::Matrix<double, 12, 8> J;
  Eigen::Vector3d s_B;
  AllocationModel allocation = AllocationModel::Linearised;
};

Setup prepare(const ScenarioConfig& c, AllocationModel allocation) {
  Setup s{readModalModel(prepareModelFile(c)), {}, {}, {}, {}, allocation};
  s.gains.k = c.k;
  s.gains.kPrime = c.kPrime;
  s.gains.kV = c.kV;
  for (const RunController& rc : c.controllers)
    if (rc) s.controllers.push_back(*rc);
  const Eigen::Matrix3d R_IB =
      calcRotationFromQuaternion(calcQuaternionFromEuler123(c.targetEuler));
  s.s_B = R_IB.transpose() * c.sunDirection_I.normalized();
  VaneAllocationOptions ao;
  ao.w1 = c.w1;
  ao.w2 = c.w2;
  ao.pressure = c.pressure;
  if (s.model.data().vane_area > 0) ao.vaneArea = s.model.data().vane_area;
  // Probe steps of 1 % of a vane's largest force 2 P A_v: well inside the linear range, well
  // above the allocation's tolerances.
  s.J = calcAllocationJacobian(ao, s.s_B, Vector8d::Zero(), 0.02 * ao.pressure * ao.vaneArea);
  return s;
}

DiscreteLoopOptions loopOptions(const ScenarioConfig& c, const Setup& s, ControllerType t,
                                int modes, double rateHz) {
  DiscreteLoopOptions o;
  o.rateHz = rateHz;
  o.estimator = c.estimator && t == ControllerType::Av2;
  o.estimatorOptions.cutoffFrequency = c.estimatorCutoffHz;
  if (s.allocation == AllocationModel::Linearised)
    o.forceInput = calcLinearisedForceInput(s.model, modes, s.J);
  return o;
}

std::vector<int> modeCounts(const ScenarioConfig& c, std::vector<int> wanted) {
  std::vector<int> out;
  for (int n : wanted)
    if (n <= c.modes) out.push_back(n);
  out.push_back(c.modes);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

nlohmann::json finiteOrNull(double v) { return std::isfinite(v) ? nlohmann::json(v) : nullptr; }

nlohmann::json allocationJson(const Setup& s) {
  Eigen::Matrix<double, 8, 8> lateral;
  for (int j = 0; j < 8; ++j) lateral.row(j) = s.J.row(s.model.data().lateral_columns[j]);
  double normal = 0;
  for (int v = 0; v < 4; ++v) normal = std::max(normal, s.J.row(3 * v).cwiseAbs().maxCoeff());
  nlohmann::json J = nlohmann::json::array();  // rows: f1, f2, f3 of vane 1, ... vane 4
  for (int r = 0; r < 12; ++r) {
    std::vector<double> row(8);
    for (int q = 0; q < 8; ++q) row[static_cast<std::size_t>(q)] = s.J(r, q);
    J.push_back(row);
  }
  return {{"model", allocationModels().name(s.allocation)},
          {"sun_direction_B", {s.s_B[0], s.s_B[1], s.s_B[2]}},
          {"jacobian_f_K_per_z", J},
          {"lateral_minus_identity_max",
           (lateral - Eigen::Matrix<double, 8, 8>::Identity()).cwiseAbs().maxCoeff()},
          {"normal_per_lateral_max", normal}};
}

nlohmann::json marginsJson(const DiscreteLoopAnalysis& a) {
  nlohmann::json loops = nlohmann::json::array();
  for (const LoopMargins& m : a.margins)
    loops.push_back({{"channel", m.channel + 1},
                     {"gain_margin_db", finiteOrNull(m.gainMarginDb)},
                     {"gain_margin_frequency_hz", finiteOrNull(m.gainMarginFrequencyHz)},
                     {"lower_gain_margin_db", finiteOrNull(m.lowerGainMarginDb)},
                     {"phase_margin_deg", finiteOrNull(m.phaseMarginDeg)},
                     {"phase_margin_frequency_hz", finiteOrNull(m.phaseMarginFrequencyHz)}});
  return {{"gain_margin_db", finiteOrNull(a.minGainMarginDb)},
          {"phase_margin_deg", finiteOrNull(a.minPhaseMarginDeg)},
          {"loops", loops}};
}

nlohmann::json discreteJson(const DiscreteLoopAnalysis& a, double maxRealContinuous) {
  std::vector<std::complex<double>> ev(a.eigenvalues.data(),
                                       a.eigenvalues.data() + a.eigenvalues.size());
  std::sort(ev.begin(), ev.end(), [](auto x, auto y) {
    return std::abs(x) != std::abs(y) ? std::abs(x) > std::abs(y) : x.imag() > y.imag();
  });
  nlohmann::json e = nlohmann::json::array();
  for (const auto& z : ev) e.push_back({z.real(), z.imag()});
  return {{"controller", toString(a.controller)},
          {"modes", a.modes},
          {"rate_hz", a.rateHz},
          {"max_abs_z", a.maxAbsZ},
          {"stable", a.stable},
          {"marginal_eigenvalues", a.marginal},
          {"max_abs_z_off_unit_circle", a.maxAbsZOffCircle},
          {"growth_rate_1_s", a.rateHz * std::log(a.maxAbsZ)},
          {"slowest_rate_1_s", a.rateHz * std::log(a.maxAbsZOffCircle)},
          {"continuous_max_real_attitude_elastic", maxRealContinuous},
          {"margins", marginsJson(a)},
          {"eigenvalues_z", e}};
}

void publishJson(const std::string& path, const nlohmann::json& j) {
  if (path == "-")
    std::cout << j.dump(2) << '\n';
  else
    writeFileAtomically(path, j.dump(2) + "\n");
}

void writeLoopCsv(const std::string& path, const DiscreteLoopAnalysis& a) {
  std::ostringstream csv;
  csv << "frequency_hz";
  for (int i = 1; i <= 8; ++i)
    csv << ",L" << i << "_re,L" << i << "_im,L" << i << "_mag_db,L" << i << "_phase_deg";
  csv << '\n' << std::setprecision(10);
  for (Eigen::Index k = 0; k < a.frequencyHz.size(); ++k) {
    csv << a.frequencyHz[k];
    for (int i = 0; i < 8; ++i) {
      const std::complex<double> L = a.loopResponse(k, i);
      csv << ',' << L.real() << ',' << L.imag() << ',' << 20 * std::log10(std::abs(L)) << ','
          << std::arg(L) * 180 / kPi;
    }
    csv << '\n';
  }
  writeFileAtomically(path, csv.str());
}

// Bode (magnitude and phase of the 8 broken loops) and Nyquist (near -1) figures of one loop
// response CSV. Returns "" or why a figure failed.
std::string plotLoops(const std::string& csv, const std::string& outDir, const std::string& name,
                      double rateHz) {
  std::ostringstream title;
  title << name << " at " << rateHz << " Hz, loops broken at each vane force input";
  const std::string bode = outDir + "/plots/bode_" + name + ".png";
  const std::string nyq = outDir + "/plots/nyquist_" + name + ".png";
  // Columns (1-based): frequency, then re, im, |L| dB, phase of loop i at 4i-2 .. 4i+1.
  std::ostringstream b2;
  b2 << "set terminal pngcairo noenhanced size 1100,900 font 'Sans,10'\nset output outfile\n"
     << "set datafile separator ','\nset datafile columnheaders\nset logscale x\nset grid\n"
     << "set multiplot layout 2,1 title " << gnuplotString(title.str()) << "\n"
     << "set ylabel '|L| [dB]'\nset key outside right\nplot ";
  for (int i = 1; i <= 8; ++i)
    b2 << (i > 1 ? ", " : "") << gnuplotFileName(csv, bode) << " using 1:" << 4 * i
       << " with lines title 'loop " << i << "'";
  b2 << "\nset xlabel 'frequency [Hz]'\nset ylabel 'phase of L [deg]'\nplot ";
  for (int i = 1; i <= 8; ++i)
    b2 << (i > 1 ? ", " : "") << gnuplotFileName(csv, bode) << " using 1:" << 4 * i + 1
       << " with lines title 'loop " << i << "'";
  b2 << "\nunset multiplot\n";
  std::ostringstream n;
  n << "set terminal pngcairo noenhanced size 900,800 font 'Sans,10'\nset output outfile\n"
    << "set datafile separator ','\nset datafile columnheaders\nset grid\nset size ratio -1\n"
    << "set xrange [-3:1]\nset yrange [-2:2]\nset xlabel 'Re L'\nset ylabel 'Im L'\n"
    << "set title " << gnuplotString("Nyquist, " + title.str() + " (-1 marked)") << "\n"
    << "set object 1 circle at -1,0 size 0.03 fc rgb 'red' fs solid\nplot ";
  for (int i = 1; i <= 8; ++i)
    n << (i > 1 ? ", " : "") << gnuplotFileName(csv, nyq) << " using " << 4 * i - 2 << ":"
      << 4 * i - 1 << " with lines title 'loop " << i << "'";
  n << '\n';
  for (const auto& [gp, png] : {std::pair{b2.str(), bode}, std::pair{n.str(), nyq}}) {
    const FigureOutcome o = drawGnuplotFigure(gp, png);
    if (o.failed()) return o.message;
  }
  return "";
}

double seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

void analyseDiscrete(const ScenarioConfig& c, double rateHz, const std::string& outDir,
                     const std::string& jsonPath, AllocationModel allocation) {
  std::ostream& table = jsonPath == "-" ? std::cerr : std::cout;  // stdout: the JSON alone
  const auto t0 = std::chrono::steady_clock::now();
  const Setup s = prepare(c, allocation);
  nlohmann::json results = nlohmann::json::array();
  table << "controller  modes  rate [Hz]   max |z| - 1  on circle  max |z| off it  stable"
           "  gain margin [dB]  phase margin [deg]\n";
  std::vector<std::pair<std::string, std::string>> figures;
  for (ControllerType t : s.controllers) {
    for (int n : modeCounts(c, {20})) {
      const auto t1 = std::chrono::steady_clock::now();
      const ControlModel cm = ControlModel::fromModalModel(s.model, n);
      const DiscreteLoopAnalysis a =
          analyzeDiscreteLoop(t, cm, s.gains, loopOptions(c, s, t, n, rateHz), true);
      const double dt = seconds(t1);
      const double cont = analyzeClosedLoop(t, cm, s.gains).maxRealAttitudeElastic;
      results.push_back(discreteJson(a, cont));
      results.back()["seconds"] = dt;
      table << std::left << std::setw(10) << toString(t) << std::right << std::setw(7) << n
            << std::setw(11) << rateHz << std::setw(14) << std::setprecision(3) << a.maxAbsZ - 1.0
            << std::setw(11) << a.marginal << std::setw(16) << std::setprecision(10)
            << a.maxAbsZOffCircle << std::setw(8) << (a.stable ? "yes" : "NO")
            << std::setprecision(4) << std::setw(18) << a.minGainMarginDb << std::setw(20)
            << a.minPhaseMarginDeg << '\n';
      if (n == c.modes && !outDir.empty()) {
        const std::string csv = outDir + "/loops_" + toString(t) + ".csv";
        writeLoopCsv(csv, a);
        figures.push_back({csv, toString(t)});
      }
    }
  }
  const double analysisSeconds = seconds(t0);
  nlohmann::json j = {{"rate_hz", rateHz},
                      {"model", c.sailFile.empty() ? c.modelFile : c.sailFile},
                      {"allocation", allocationJson(s)},
                      {"estimator", c.estimator},
                      {"analysis_seconds", analysisSeconds},
                      {"results", results}};
  publishJson(jsonPath, j);
  for (const auto& [csv, name] : figures) {
    const std::string failed = plotLoops(csv, outDir, name, rateHz);
    if (!failed.empty()) throw sail::IoError(failed);
  }
}

void analyseMinRate(const ScenarioConfig& c, const std::string& jsonPath,
                    AllocationModel allocation) {
  std::ostream& table = jsonPath == "-" ? std::cerr : std::cout;  // stdout: the JSON alone
  const auto t0 = std::chrono::steady_clock::now();
  const Setup s = prepare(c, allocation);
  nlohmann::json results = nlohmann::json::array(), perController = nlohmann::json::object();
  const MinRateSearch search{};
  table << "controller  modes  min stable rate [Hz]  highest unstable [Hz]  evaluations"
           "  time [s]\n";
  for (ControllerType t : s.controllers) {
    for (int n : modeCounts(c, {5, 10, 20, 50})) {
      const auto t1 = std::chrono::steady_clock::now();
      const ControlModel cm = ControlModel::fromModalModel(s.model, n);
      const DiscreteLoopOptions o = loopOptions(c, s, t, n, c.controlRateHz);
      const MinRateResult r = findMinStableRate(
          [&](double rate) {
            return calcMaxAbsZ(t, cm, s.gains, o, rate) <= 1.0 + kUnitCircleTolerance;
          },
          search);
      const double dt = seconds(t1);
      results.push_back({{"controller", toString(t)},
                         {"modes", n},
                         {"min_stable_rate_hz", finiteOrNull(r.minStableRateHz)},
                         {"highest_unstable_rate_hz", r.highestUnstableRateHz},
                         {"stable_down_to_scan_end", r.stableAtLow},
                         {"evaluations", r.evaluations},
                         {"seconds", dt}});
      if (n == c.modes)
        perController[toString(t)] = {{"modes", n},
                                      {"min_stable_rate_hz", finiteOrNull(r.minStableRateHz)}};
      table << std::left << std::setw(10) << toString(t) << std::right << std::setw(7) << n
            << std::setw(22) << std::setprecision(6) << r.minStableRateHz << std::setw(23)
            << r.highestUnstableRateHz << std::setw(13) << r.evaluations << std::setw(10)
            << std::setprecision(3) << dt << '\n';
    }
  }
  nlohmann::json j = {{"model", c.sailFile.empty() ? c.modelFile : c.sailFile},
                      {"estimator", c.estimator},
                      {"search",
                       {{"high_hz", search.highHz},
                        {"low_hz", search.lowHz},
                        {"ratio", search.ratio},
                        {"rel_tol", search.relTol}}},
                      {"allocation", allocationJson(s)},
                      {"search_seconds", seconds(t0)},
                      {"controllers", perController},
                      {"results", results}};
  publishJson(jsonPath, j);
}

}  // namespace sail::spillover
