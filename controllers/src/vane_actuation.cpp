#include "sail/controllers/vane_actuation.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "sail/common/errors.h"
#include "sail/geometry/constants.h"

namespace sail {
namespace {

void requireRange(const char* name, double v, double lo, double hi, const char* unit,
                  bool loOpen = false) {
  const bool ok = std::isfinite(v) && (loOpen ? v > lo : v >= lo) && v <= hi;
  if (!ok)
    throw sail::InputError(std::string("VaneActuatorOptions: ") + name + " = " +
                           sail::formatNumber(v) + (*unit ? " " : "") + unit +
                           " is outside the valid range " + (loOpen ? "(" : "[") +
                           sail::formatNumber(lo) + ", " + sail::formatNumber(hi) + "]");
}

constexpr double kHalfPi = 0.5 * kPi;

// The accounting shared by both kinds of vane: seam flips of the command and flagged times.
void recordCommand(ActuationRecord& rec, const ActuationUpdate& u) {
  const VaneAngleVector& prevCommand = rec.updates == 0 ? u.previous : rec.lastCommand;
  for (int v = 0; v < 4; ++v) {
    VaneActuationTotals& t = rec.vanes[static_cast<std::size_t>(v)];
    if (std::abs(u.command[2 * v] - prevCommand[2 * v]) > kHalfPi) ++t.seamFlips;
    if (u.saturated[static_cast<std::size_t>(v)]) t.saturatedTime += u.period;
    if (u.rateLimited[static_cast<std::size_t>(v)]) t.rateLimitedTime += u.period;
  }
  rec.lastCommand = u.command;
  ++rec.updates;
}

// The axis torque tau(alpha, rate) and whether the motor is at its limit.
double axisTorque(const VaneActuatorOptions& o, double command, double angle, double rate,
                  bool& limited) {
  const double demand = o.kp() * (command - angle) - o.kd() * rate;
  const double lim = o.torqueLimit();
  limited = std::abs(demand) > lim;
  return std::clamp(demand, -lim, lim);
}

}  // namespace

void VaneActuatorOptions::validate() const {
  requireRange("vaneInertia", vaneInertia, 0.0, 1e9, "kg m^2", true);
  requireRange("motorInertia", motorInertia, 0.0, 1e9, "kg m^2");
  requireRange("gearRatio", gearRatio, 0.0, 1e7, "", true);
  requireRange("damping", damping, 0.0, 1e9, "N m s/rad");
  requireRange("motorTorqueLimit", motorTorqueLimit, 0.0, 1e9, "N m", true);
  requireRange("bandwidthHz", bandwidthHz, 0.0, 1e3, "Hz", true);
  requireRange("dampingRatio", dampingRatio, 0.0, 100.0, "");
  requireRange("stepsPerPeriod", stepsPerPeriod, 4.0, 1e6, "");
}

double VaneActuatorOptions::omegaN() const { return 2.0 * kPi * bandwidthHz; }
double VaneActuatorOptions::kp() const { return axisInertia() * omegaN() * omegaN(); }
double VaneActuatorOptions::kd() const {
  return std::max(0.0, 2.0 * dampingRatio * omegaN() * axisInertia() - damping);
}

double advanceVaneAxis(const VaneActuatorOptions& o, double command, double duration, double& angle,
                       double& rate, double& travel, double& work, double& torqueLimited) {
  if (!(duration > 0)) return angle;
  const int n =
      std::max(1, static_cast<int>(std::ceil(duration * o.bandwidthHz * o.stepsPerPeriod)));
  const double h = duration / n;
  const double J = o.axisInertia(), c = o.damping;
  bool lim = false;
  auto accel = [&](double a, double w) { return (axisTorque(o, command, a, w, lim) - c * w) / J; };
  double integral = 0;  // of the angle over the duration
  for (int i = 0; i < n; ++i) {
    const double a0 = angle, w0 = rate;
    const double tau0 = axisTorque(o, command, a0, w0, lim);
    if (lim) torqueLimited += h;
    // Classical RK4 on (alpha, alpha').
    const double k1a = w0, k1w = (tau0 - c * w0) / J;
    const double k2a = w0 + 0.5 * h * k1w, k2w = accel(a0 + 0.5 * h * k1a, k2a);
    const double k3a = w0 + 0.5 * h * k2w, k3w = accel(a0 + 0.5 * h * k2a, k3a);
    const double k4a = w0 + h * k3w, k4w = accel(a0 + h * k3a, k4a);
    angle = a0 + h / 6.0 * (k1a + 2 * k2a + 2 * k3a + k4a);
    rate = w0 + h / 6.0 * (k1w + 2 * k2w + 2 * k3w + k4w);
    if (std::abs(angle) >= kHalfPi) {  // the gimbal's end stop
      angle = std::copysign(kHalfPi, angle);
      rate = 0.0;
    }
    const double tau1 = axisTorque(o, command, angle, rate, lim);
    // Travel: through the turning point when the rate changes sign within the step (rate
    // linear over the step, so the angle is quadratic there).
    if (w0 * rate < 0) {
      const double turn = a0 + 0.5 * w0 * h * w0 / (w0 - rate);
      travel += std::abs(turn - a0) + std::abs(angle - turn);
    } else {
      travel += std::abs(angle - a0);
    }
    work += std::abs(0.5 * (tau0 + tau1) * (angle - a0));
    // The angle's integral by the Hermite (end-corrected) trapezoid, fourth order.
    integral += 0.5 * h * (a0 + angle) + h * h * (w0 - rate) / 12.0;
  }
  return integral / duration;
}

VaneAngleVector recordKinematicUpdate(ActuationRecord& rec, const ActuationUpdate& u) {
  for (int v = 0; v < 4; ++v)
    for (int a = 0; a < 2; ++a)
      rec.vanes[static_cast<std::size_t>(v)].travel[static_cast<std::size_t>(a)] +=
          std::abs(u.command[2 * v + a] - u.previous[2 * v + a]);
  recordCommand(rec, u);
  return u.command;
}

VaneAngleVector recordActuatedUpdate(ActuationRecord& rec, const ActuationUpdate& u,
                                     const VaneActuatorOptions& o) {
  if (rec.updates == 0) {
    rec.angle = u.previous;
    rec.rate.setZero();
  }
  VaneAngleVector held;
  for (int v = 0; v < 4; ++v) {
    VaneActuationTotals& t = rec.vanes[static_cast<std::size_t>(v)];
    double limited[2] = {0, 0};  // per axis; the vane counts the longer of the two
    for (int a = 0; a < 2; ++a) {
      const int k = 2 * v + a;
      held[k] = advanceVaneAxis(o, u.command[k], u.period, rec.angle[k], rec.rate[k],
                                t.travel[static_cast<std::size_t>(a)], t.work, limited[a]);
    }
    t.torqueLimitedTime += std::max(limited[0], limited[1]);
  }
  recordCommand(rec, u);
  return held.cwiseMax(-kHalfPi).cwiseMin(kHalfPi);
}

}  // namespace sail
