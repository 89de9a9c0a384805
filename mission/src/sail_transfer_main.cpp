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
#include "sail/mission/min_time_transfer.h"
#include "sail/mission/orbit.h"

namespace {

/// Kelley's Earth-Mars problem as Bryson works it (Dynamic Optimization, 1999): a_c = 0.17
/// mu/AU^2, 1 AU to 1.5237 AU, and the published minimum time and transfer angle.
constexpr double kBenchmarkAccel = 0.17;
constexpr double kBenchmarkTo = 1.5237;
constexpr double kPublishedTime = 6.9925;
constexpr double kPublishedAngle = 4.3223;

struct Options {
  std::string benchmark, json, profile;
  double accel_mm_s2 = NAN, from = NAN, to = NAN;
};

void addOptions(CLI::App& app, Options& o) {
  app.add_option("--benchmark", o.benchmark, "a case with a published answer")
      ->check(sail::cli::oneOf({"earth-mars-min-time"}))->option_text("earth-mars-min-time");
  app.add_option("--sail-accel", o.accel_mm_s2,
                 "characteristic acceleration at 1 AU [mm/s^2] (facing the Sun)")
      ->check(sail::cli::numberIn({0, 59.3, true, false}))->option_text("MM_S2");
  app.add_option("--from", o.from, "radius of the circular departure orbit [AU]")
      ->check(sail::cli::numberIn({0.05, 100, true, false}))->option_text("R0_AU");
  app.add_option("--to", o.to, "radius of the circular arrival orbit [AU]")
      ->check(sail::cli::numberIn({0.05, 100, true, false}))->option_text("RF_AU");
  app.add_option("--json", o.json, "the result as JSON into FILE")->option_text("FILE");
  app.add_option("--profile", o.profile,
                 "the optimal profile table (CSV) into FILE (default: beside --json, "
                 "<json stem>_profile.csv)")
      ->option_text("FILE.csv");
}

sail::mission::PlanarTransferProblem problemOf(const Options& o) {
  using sail::cli::UsageError;
  const bool custom = !std::isnan(o.accel_mm_s2) || !std::isnan(o.from) || !std::isnan(o.to);
  if (o.benchmark.empty() == !custom)
    throw UsageError("give either --benchmark earth-mars-min-time or all of --sail-accel, "
                     "--from and --to");
  if (!o.benchmark.empty()) return {kBenchmarkAccel, 1.0, kBenchmarkTo};
  if (std::isnan(o.accel_mm_s2) || std::isnan(o.from) || std::isnan(o.to))
    throw UsageError("--sail-accel, --from and --to go together: give all three");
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
    j["published"] = {
        {"source", "Kelley (1962) as worked in Bryson, Dynamic Optimization (1999)"},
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
