// sail_transfer: the minimum-time coplanar transfer of an ideal flat sail between two circular
// heliocentric orbits, by indirect shooting (docs/mission.md).
//
//   sail_transfer --benchmark earth-mars-min-time [--json FILE] [--profile FILE.csv]
//   sail_transfer --sail-accel MM_S2 --from R0_AU --to RF_AU [--json FILE] [--profile FILE.csv]
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "sail/common/cli.h"
#include "sail/common/errors.h"
#include "sail/common/files.h"
#include "sail/common/version.h"
#include "sail/mission/min_time_transfer.h"
#include "sail/mission/orbit.h"
#include "sail/scenarios/run_output.h"

namespace {

/// Kelley's Earth-Mars problem as Bryson works it (Dynamic Optimization, 1999): a_c = 0.17
/// mu/AU^2, 1 AU to 1.5237 AU, and the published minimum time and transfer angle.
constexpr double kBenchmarkAccel = 0.17;
constexpr double kBenchmarkTo = 1.5237;
constexpr double kPublishedTime = 6.9925;
constexpr double kPublishedAngle = 4.3223;

struct Options {
  std::string benchmark, json, profile, plot;
  double accel_mm_s2 = NAN, from = NAN, to = NAN;
};

void addOptions(CLI::App& app, Options& o) {
  app.add_option("--benchmark", o.benchmark, "a case with a published answer")
      ->check(sail::cli::oneOf({"earth-mars-min-time"}))
      ->option_text("earth-mars-min-time");
  app.add_option("--sail-accel", o.accel_mm_s2,
                 "characteristic acceleration at 1 AU [mm/s^2] (facing the Sun)")
      ->check(sail::cli::numberIn({0, 59.3, true, false}))
      ->option_text("MM_S2");
  app.add_option("--from", o.from, "radius of the circular departure orbit [AU]")
      ->check(sail::cli::numberIn({0.05, 100, true, false}))
      ->option_text("R0_AU");
  app.add_option("--to", o.to, "radius of the circular arrival orbit [AU]")
      ->check(sail::cli::numberIn({0.05, 100, true, false}))
      ->option_text("RF_AU");
  app.add_option("--json", o.json, "the result as JSON into FILE")->option_text("FILE");
  app.add_option("--profile", o.profile,
                 "the optimal profile table (CSV) into FILE (default: beside --json, "
                 "<json stem>_profile.csv)")
      ->option_text("FILE.csv");
  app.add_option("--plot", o.plot,
                 "a figure (PNG): the transfer in the ecliptic plane with the sail drawn along "
                 "it, and the cone angle over time (needs gnuplot and a profile file)")
      ->option_text("FILE.png");
}

/// The figure of the transfer: the path in the ecliptic plane with the sail's trace (the line
/// of the membrane, perpendicular to its normal) every 1/16 of the way, the departure and
/// arrival circles; and the cone angle over time.
sail::FigureOutcome plotTransfer(const sail::mission::PlanarTransferProblem& p,
                                 const sail::mission::PlanarTransferSolution& s,
                                 const std::string& profile, const std::string& png,
                                 const std::string& title) {
  const double days = s.time_of_flight * sail::mission::canonicalTime_s() / sail::mission::kDay;
  const std::string data = sail::gnuplotFileName(profile, png);
  const int every = 25;  // of the 400 rows: 16 sails along the way
  std::string g =
      "set terminal pngcairo size 1400,640 font 'Sans,11'\nset output outfile\n"
      "set datafile separator ','\nset multiplot layout 1,2 title " +
      sail::gnuplotString(title) +
      "\nd2r = pi/180\n"
      "set size ratio -1\nset xlabel 'x [AU]'\nset ylabel 'y [AU]'\nset grid\n"
      "set key outside bottom center horizontal\nset parametric\nset trange [0:2*pi]\n"
      "set title 'transfer in the ecliptic plane (Sun at the origin; the sail edge-on every " +
      sail::formatNumber(std::round(every * days / (s.profile.size() - 1))) +
      " days)'\n"
      "L = 0.16\n"
      "px(r,t) = r*cos(t*d2r)\npy(r,t) = r*sin(t*d2r)\n"
      // The membrane's trace: perpendicular to the normal, at theta + cone from the x axis.
      "sx(t,c) = -L*sin((t+c)*d2r)\nsy(t,c) = L*cos((t+c)*d2r)\n"
      "plot " +
      std::to_string(p.r0) + "*cos(t), " + std::to_string(p.r0) +
      "*sin(t) lc rgb '#3070c0' dt 2 title 'departure orbit', " + std::to_string(p.rf) +
      "*cos(t), " + std::to_string(p.rf) + "*sin(t) lc rgb '#c04020' dt 2 title 'arrival orbit', " +
      data + " using (px($3,$6)):(py($3,$6)) with lines lw 2 lc rgb 'black' title 'sail path', " +
      data + " every " + std::to_string(every) +
      " using (px($3,$6)-sx($6,$7)/2):(py($3,$6)-sy($6,$7)/2):(sx($6,$7)):(sy($6,$7)) "
      "with vectors nohead lw 3 lc rgb '#208020' title 'sail (edge-on)', "
      "'+' using (0):(0) every ::0::0 with points pt 7 ps 2 lc rgb '#e0a000' title 'Sun'\n"
      "unset parametric\nset size noratio\nset autoscale\n"
      "set title 'cone angle (positive: tilted towards the motion)'\n"
      "set xlabel 'time since departure [days]'\nset ylabel 'cone angle [deg]'\n"
      "set key inside top right\n"
      "plot " +
      data +
      " using 2:7 with lines lw 2 lc rgb 'black' title 'optimal cone angle', "
      "0 with lines lc rgb 'gray' notitle\nunset multiplot\n";
  return sail::drawGnuplotFigure(g, png);
}

sail::mission::PlanarTransferProblem problemOf(const Options& o) {
  using sail::cli::UsageError;
  const bool custom = !std::isnan(o.accel_mm_s2) || !std::isnan(o.from) || !std::isnan(o.to);
  if (o.benchmark.empty() == !custom)
    throw UsageError(
        "give either --benchmark earth-mars-min-time or all of --sail-accel, "
        "--from and --to");
  if (!o.benchmark.empty()) return {kBenchmarkAccel, 1.0, kBenchmarkTo};
  if (std::isnan(o.accel_mm_s2) || std::isnan(o.from) || std::isnan(o.to))
    throw UsageError("--sail-accel, --from and --to go together: give all three");
  if (!o.plot.empty() && o.profile.empty() && o.json.empty())
    throw UsageError("--plot draws the profile table: give --profile FILE.csv or --json FILE");
  const double accel = o.accel_mm_s2 * 1e-3 / sail::mission::canonicalAcceleration_m_s2();
  return {accel, o.from, o.to};
}

std::string profilePathOf(const Options& o) {
  if (!o.profile.empty()) return o.profile;
  if (o.json.empty()) return "";
  const std::string stem = o.json.size() > 5 && o.json.substr(o.json.size() - 5) == ".json"
                               ? o.json.substr(0, o.json.size() - 5)
                               : o.json;
  return stem + "_profile.csv";
}

nlohmann::ordered_json report(const Options& o, const sail::mission::PlanarTransferProblem& p,
                              const sail::mission::PlanarTransferSolution& s,
                              const std::string& profile) {
  using namespace sail::mission;
  nlohmann::ordered_json j;
  j["problem"] = {{"sail_accel_canonical", p.sail_accel},
                  {"sail_accel_mm_s2", p.sail_accel * canonicalAcceleration_m_s2() * 1e3},
                  {"from_AU", p.r0},
                  {"to_AU", p.rf}};
  j["time_of_flight_canonical"] = s.time_of_flight;
  j["time_of_flight_days"] = s.time_of_flight * canonicalTime_s() / kDay;
  j["transfer_angle_rad"] = s.transfer_angle;
  j["profile"] = profile.empty() ? nlohmann::ordered_json() : nlohmann::ordered_json(profile);
  j["costates0"] = {s.costates0[0], s.costates0[1], s.costates0[2]};
  j["terminal_residual"] = s.terminal_residual;
  j["hamiltonian_spread"] = s.hamiltonian_spread;
  j["step_refinement_change"] = s.step_refinement_change;
  j["newton_iterations"] = s.newton_iterations;
  if (!o.benchmark.empty())
    j["published"] = {{"source", "Kelley (1962) as worked in Bryson, Dynamic Optimization (1999)"},
                      {"time_of_flight_canonical", kPublishedTime},
                      {"transfer_angle_rad", kPublishedAngle},
                      {"time_relative_difference", s.time_of_flight / kPublishedTime - 1},
                      {"angle_relative_difference", s.transfer_angle / kPublishedAngle - 1}};
  j["version"] = sail::versionString();
  return j;
}

int solve(const Options& o) {
  const sail::mission::PlanarTransferProblem p = problemOf(o);
  const sail::mission::PlanarTransferSolution s = sail::mission::solveMinTimeTransfer(p);
  const std::string profile = profilePathOf(o);
  // The profile first: a JSON result on disk always names a profile that is there.
  if (!profile.empty())
    sail::writeFileAtomically(profile, sail::mission::transferProfileCsv(s), "transfer profile");
  const nlohmann::ordered_json j = report(o, p, s, profile);
  if (!o.plot.empty()) {
    const sail::FigureOutcome f =
        plotTransfer(p, s, profile, o.plot,
                     o.benchmark.empty() ? "minimum-time transfer"
                                         : "Kelley's Earth-Mars minimum-time transfer");
    if (f.status != sail::FigureStatus::Drawn) std::cerr << "sail_transfer: " << f.message << "\n";
    if (f.failed()) return 1;
  }
  if (!o.json.empty()) sail::writeFileAtomically(o.json, j.dump(2) + "\n", "transfer result");
  std::printf("time of flight %.6f (%.2f days), transfer angle %.6f rad, residual %.1e\n",
              s.time_of_flight, j["time_of_flight_days"].get<double>(), s.transfer_angle,
              s.terminal_residual);
  if (j.contains("published"))
    std::printf("published 6.9925 / 4.3223: relative differences %.2e / %.2e\n",
                j["published"]["time_relative_difference"].get<double>(),
                j["published"]["angle_relative_difference"].get<double>());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  sail::cli::Tool tool(
      "sail_transfer",
      "sail_transfer --benchmark earth-mars-min-time [--json FILE] [--profile FILE.csv]\n"
      "       sail_transfer --sail-accel MM_S2 --from R0_AU --to RF_AU [--json FILE] "
      "[--profile FILE.csv]",
      "Minimum-time coplanar transfer of an ideal flat sail between circular heliocentric "
      "orbits\n(indirect shooting on Pontryagin's costates; docs/mission.md).");
  Options o;
  addOptions(tool.app(), o);
  try {
    return tool.run(argc, argv, [&] { return solve(o); });
  } catch (const sail::InputError& e) {
    std::cerr << "sail_transfer: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "sail_transfer: " << e.what() << "\n";
    return 1;
  }
}
