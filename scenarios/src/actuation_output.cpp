#include "actuation_output.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "sail/geometry/constants.h"

namespace sail {

namespace {

nlohmann::json totalsJson(const VaneActuationTotals& t) {
  const double a1 = t.travel[0] * kRadToDeg, a2 = t.travel[1] * kRadToDeg;
  return {{"travel_deg", a1 + a2},
          {"travel_alpha1_deg", a1},
          {"travel_alpha2_deg", a2},
          {"seam_flips", t.seamFlips},
          {"rate_limited_s", t.rateLimitedTime},
          {"saturated_s", t.saturatedTime},
          {"torque_limited_s", t.torqueLimitedTime},
          {"work_J", t.work}};
}

nlohmann::json actuatorModelJson(const VaneActuatorOptions& a) {
  if (!a.enabled) return "kinematic (the vanes take the commanded angles at each update)";
  return {{"vane_inertia_kg_m2", a.vaneInertia},
          {"motor_inertia_kg_m2", a.motorInertia},
          {"gear_ratio", a.gearRatio},
          {"damping_N_m_s_rad", a.damping},
          {"motor_torque_limit_N_m", a.motorTorqueLimit},
          {"bandwidth_hz", a.bandwidthHz},
          {"damping_ratio", a.dampingRatio},
          {"axis_inertia_kg_m2", a.axisInertia()},
          {"kp_N_m_rad", a.kp()},
          {"kd_N_m_s_rad", a.kd()}};
}

}  // namespace

nlohmann::json actuationJson(const ActuationRecord& record, const ScenarioConfig& config) {
  nlohmann::json vanes = nlohmann::json::array();
  VaneActuationTotals total;
  for (const VaneActuationTotals& t : record.vanes) {
    vanes.push_back(totalsJson(t));
    total.travel[0] += t.travel[0];
    total.travel[1] += t.travel[1];
    total.seamFlips += t.seamFlips;
    total.rateLimitedTime += t.rateLimitedTime;
    total.saturatedTime += t.saturatedTime;
    total.torqueLimitedTime += t.torqueLimitedTime;
    total.work += t.work;
  }
  return {{"vanes", vanes},
          {"total", totalsJson(total)},
          {"updates", record.updates},
          {"actuator", actuatorModelJson(config.actuator)},
          {"definition",
           "travel: integral of |d alpha/dt| (kinematic vanes: the sum of the jumps at the "
           "updates); seam_flips: updates whose commanded alpha1 jumps by more than 90 deg; "
           "rate_limited_s, saturated_s: updates (times the control period) with an axis at "
           "allocation.slew_rate_limit_deg_s, with the lateral force demand missed by more "
           "than 1 % of 2 P A_v; torque_limited_s: time at the motor torque limit (the longer "
           "of the two axes); work_J: integral of |tau d alpha/dt| over both axes (actuator "
           "only); total: the sum over the vanes (docs/scenarios.md)"}};
}

nlohmann::json pointingJson(const PointingStats& p) {
  return {{"mean", p.meanDeg},
          {"rms", p.rmsDeg},
          {"max", p.maxDeg},
          {"p95", p.p95Deg},
          {"samples", p.samples},
          {"window", "every output sample of the run (principal attitude error)"}};
}

nlohmann::json cmOffsetJson(const CmOffset& offset) {
  return {
      {"b1_m", offset.inPlane_B[0]}, {"b2_m", offset.inPlane_B[1]}, {"billow_m", offset.billow}};
}

FigureOutcome plotActuationFigure(const ActuationRecord& record, const std::string& title,
                                  const std::string& pngPath) {
  std::ostringstream s;
  s << "set terminal pngcairo noenhanced size 900,360 font 'Sans,9'\nset output outfile\n"
    << "set multiplot layout 1,2 title " << gnuplotString(title) << " font 'Sans,11'\n"
    << "set style data histograms\nset style histogram clustered gap 1\n"
    << "set style fill solid 0.8 border -1\nset boxwidth 0.9\nset grid ytics\n"
    << "set key top left\nset yrange [0:*]\n"
    << "set title 'angle travel per vane'\nset ylabel '[deg]'\n"
    << "plot '-' using 2:xtic(1) title 'alpha1', '' using 3 title 'alpha2'\n";
  for (int pass = 0; pass < 2; ++pass) {
    for (std::size_t v = 0; v < 4; ++v)
      s << "\"vane " << v + 1 << "\" " << record.vanes[v].travel[0] * kRadToDeg << " "
        << record.vanes[v].travel[1] * kRadToDeg << "\n";
    s << "e\n";
  }
  s << "set title 'seam flips per vane'\nset ylabel '[-]'\nunset key\n"
    << "plot '-' using 2:xtic(1) title 'flips'\n";
  for (std::size_t v = 0; v < 4; ++v)
    s << "\"vane " << v + 1 << "\" " << record.vanes[v].seamFlips << "\n";
  s << "e\nunset multiplot\n";
  return drawGnuplotFigure(s.str(), pngPath);
}

}  // namespace sail
