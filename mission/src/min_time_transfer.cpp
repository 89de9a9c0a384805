#include "sail/mission/min_time_transfer.h"

#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>

#include "sail/common/errors.h"
#include "sail/mission/orbit.h"

namespace sail::mission {

namespace {

constexpr double kPi = 3.14159265358979323846;

/// State and costates of the shooting: r, u, v, theta, lambda_r, lambda_u, lambda_v.
using Y = Eigen::Matrix<double, 7, 1>;

/// lambda_u cos^3 a + lambda_v cos^2 a sin a: the part of the Hamiltonian the cone angle sets.
double thrustTerm(double lu, double lv, double a) {
  const double c = std::cos(a);
  return c * c * (lu * c + lv * std::sin(a));
}

/// The dynamics of state and costates for the optimal cone angle.
Y rhs(const Y& y, double A) {
  const double r = y[0], u = y[1], v = y[2], lr = y[4], lu = y[5], lv = y[6];
  const double a = optimalConeAngle(lu, lv);
  const double c = std::cos(a), s = std::sin(a);
  const double r2 = r * r, r3 = r2 * r;
  Y d;
  d[0] = u;
  d[1] = v * v / r - 1 / r2 + A * c * c * c / r2;
  d[2] = -u * v / r + A * c * c * s / r2;
  d[3] = v / r;
  d[4] = -(lu * (-v * v / r2 + 2 / r3 - 2 * A * c * c * c / r3) +
           lv * (u * v / r2 - 2 * A * c * c * s / r3));
  d[5] = -lr + lv * v / r;
  d[6] = -2 * lu * v / r + lv * u / r;
  return d;
}

/// lambda . f (the Hamiltonian without the running cost 1).
double lambdaDotF(const Y& y, double A) {
  const Y d = rhs(y, A);
  return y[4] * d[0] + y[5] * d[1] + y[6] * d[2];
}

Y rk4Step(const Y& y, double h, double A) {
  const Y k1 = rhs(y, A);
  const Y k2 = rhs(y + 0.5 * h * k1, A);
  const Y k3 = rhs(y + 0.5 * h * k2, A);
  const Y k4 = rhs(y + h * k3, A);
  return y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
}

/// Unit costate direction from two sphere angles.
Eigen::Vector3d direction(double az, double el) {
  return {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
}

Y initialY(const PlanarTransferProblem& p, const Eigen::Vector3d& lambda) {
  Y y;
  y << p.r0, 0, 1 / std::sqrt(p.r0), 0, lambda[0], lambda[1], lambda[2];
  return y;
}

Eigen::Vector3d residual(const Y& y, const PlanarTransferProblem& p) {
  return {y[0] - p.rf, y[1], y[2] - 1 / std::sqrt(p.rf)};
}

/// Unknowns of the shooting: costate azimuth, elevation, time of flight.
using Z = Eigen::Vector3d;

Y integrate(const PlanarTransferProblem& p, const Z& z, int steps) {
  Y y = initialY(p, direction(z[0], z[1]));
  const double h = z[2] / steps;
  for (int k = 0; k < steps; ++k) y = rk4Step(y, h, p.sail_accel);
  return y;
}

/// A starting point for Newton: a coarse grid of costate directions (those with lambda . f < 0
/// at departure, so that the Hamiltonian can be scaled to zero with a positive multiplier),
/// each integrated once over a long horizon; the time and direction with the smallest terminal
/// residual along the way. Candidates sorted, best first.
std::vector<Z> gridCandidates(const PlanarTransferProblem& p, double horizon) {
  constexpr int kAz = 48, kEl = 24, kSteps = 1500, kKeep = 6;
  std::vector<std::pair<double, Z>> found;
  const double h = horizon / kSteps;
  for (int i = 0; i < kAz; ++i) {
    for (int j = 0; j < kEl; ++j) {
      const double az = 2 * kPi * (i + 0.5) / kAz, el = kPi * ((j + 0.5) / kEl - 0.5);
      Y y = initialY(p, direction(az, el));
      if (!(lambdaDotF(y, p.sail_accel) < 0)) continue;
      double best = std::numeric_limits<double>::infinity(), bestT = 0;
      for (int k = 1; k <= kSteps && y[0] > 0.02 && y[0] < 200; ++k) {
        y = rk4Step(y, h, p.sail_accel);
        const double res = residual(y, p).norm();
        if (res < best) best = res, bestT = k * h;
      }
      if (bestT > 0) found.push_back({best, Z(az, el, bestT)});
    }
  }
  std::sort(found.begin(), found.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<Z> out;
  for (int k = 0; k < kKeep && k < static_cast<int>(found.size()); ++k)
    out.push_back(found[k].second);
  return out;
}

struct NewtonResult {
  Z z;
  double residual;
  int iterations;
};

/// Damped Newton on the three terminal conditions, central-difference Jacobian.
NewtonResult newton(const PlanarTransferProblem& p, Z z, const TransferSolverOptions& o) {
  auto F = [&](const Z& w) { return residual(integrate(p, w, o.steps), p); };
  Eigen::Vector3d f = F(z);
  int it = 0;
  for (; it < o.max_newton_iterations && f.norm() > o.tolerance; ++it) {
    Eigen::Matrix3d J;
    for (int c = 0; c < 3; ++c) {
      const double step = 1e-6 * std::max(1.0, std::abs(z[c]));
      Z zp = z, zm = z;
      zp[c] += step;
      zm[c] -= step;
      J.col(c) = (F(zp) - F(zm)) / (2 * step);
    }
    const Eigen::Vector3d dz = J.fullPivLu().solve(-f);
    if (!dz.allFinite()) break;
    double lambda = 1;
    bool improved = false;
    for (int k = 0; k < 30 && !improved; ++k, lambda *= 0.5) {
      Z trial = z + lambda * dz;
      if (!(trial[2] > 0)) continue;
      const Eigen::Vector3d ft = F(trial);
      if (ft.allFinite() && ft.norm() < f.norm()) z = trial, f = ft, improved = true;
    }
    if (!improved) break;
  }
  return {z, f.norm(), it};
}

void checkProblem(const PlanarTransferProblem& p, const TransferSolverOptions& o) {
  const char* src = "transfer problem";
  checkRange(src, "sail_accel", p.sail_accel, Range{0, 10, true, false}, "mu/AU^2");
  checkRange(src, "r0", p.r0, Range{0.05, 100, true, false}, "AU");
  checkRange(src, "rf", p.rf, Range{0.05, 100, true, false}, "AU");
  if (std::abs(p.rf / p.r0 - 1) < 1e-6)
    throw InputError(std::string(src) + ": rf = " + formatNumber(p.rf) +
                     " AU equals r0 = " + formatNumber(p.r0) + " AU: nothing to transfer");
  checkRange("transfer solver", "steps", o.steps, Range{100, 1e7});
  checkRange("transfer solver", "profile_samples", o.profile_samples, Range{2, 1e6});
}

/// A horizon long enough for the grid: a few times the speed change over the thrust available
/// at the far end (at most cos^2 sin = 0.385 of A/r^2 is tangential).
double gridHorizon(const PlanarTransferProblem& p) {
  const double dv = std::abs(1 / std::sqrt(p.r0) - 1 / std::sqrt(p.rf));
  const double rmax = std::max(p.r0, p.rf);
  const double accel = 0.385 * p.sail_accel / (rmax * rmax);
  return std::clamp(4 * dv / accel, 4.0, 2000.0);
}

/// Samples, costate scale, Hamiltonian spread of the converged shooting.
void fillSolution(const PlanarTransferProblem& p, const Z& z, const TransferSolverOptions& o,
                  PlanarTransferSolution& s) {
  Y y = initialY(p, direction(z[0], z[1]));
  const double scale = -1 / lambdaDotF(y, p.sail_accel);  // makes 1 + lambda . f = 0
  y.tail<3>() *= scale;
  s.costates0 = y.tail<3>();
  const double h = z[2] / o.steps;
  const int every = std::max(1, o.steps / (o.profile_samples - 1));
  auto sample = [&](double t) {
    s.profile.push_back({t, y[0], y[1], y[2], y[3], optimalConeAngle(y[5], y[6])});
    s.hamiltonian_spread =
        std::max(s.hamiltonian_spread, std::abs(1 + lambdaDotF(y, p.sail_accel)));
  };
  sample(0);
  for (int k = 1; k <= o.steps; ++k) {
    y = rk4Step(y, h, p.sail_accel);
    if (k % every == 0 || k == o.steps) sample(k * h);
  }
  s.time_of_flight = z[2];
  s.transfer_angle = y[3];
}

}  // namespace

double optimalConeAngle(double lu, double lv) {
  std::array<double, 4> candidates{kPi / 2, -kPi / 2, 0, 0};
  int n = 2;
  if (lv == 0) {
    candidates[n++] = 0;
  } else {
    const double disc = std::sqrt(9 * lu * lu + 8 * lv * lv);
    candidates[n++] = std::atan((-3 * lu + disc) / (4 * lv));
    candidates[n++] = std::atan((-3 * lu - disc) / (4 * lv));
  }
  double best = candidates[0], bestValue = thrustTerm(lu, lv, best);
  for (int k = 1; k < n; ++k) {
    const double value = thrustTerm(lu, lv, candidates[k]);
    if (value < bestValue) best = candidates[k], bestValue = value;
  }
  return best;
}

PlanarTransferSolution solveMinTimeTransfer(const PlanarTransferProblem& p,
                                            const TransferSolverOptions& o) {
  checkProblem(p, o);
  // Every grid candidate converged on a coarse RK4 grid (a quarter of the steps, tolerance
  // relaxed to its truncation error); the shortest converged transfer then polished.
  TransferSolverOptions coarse = o;
  coarse.steps = std::max(100, o.steps / 4);
  coarse.tolerance = std::max(o.tolerance, 1e-8);
  NewtonResult best{Z::Zero(), std::numeric_limits<double>::infinity(), 0};
  for (const Z& start : gridCandidates(p, gridHorizon(p))) {
    const NewtonResult r = newton(p, start, coarse);
    const bool converged = r.residual <= coarse.tolerance;
    const bool bestConverged = best.residual <= coarse.tolerance;
    if ((converged && (!bestConverged || r.z[2] < best.z[2])) ||
        (!converged && !bestConverged && r.residual < best.residual))
      best = r;
  }
  const int coarseIterations = best.iterations;
  best = newton(p, best.z, o);
  best.iterations += coarseIterations;
  if (!(best.residual <= o.tolerance))
    throw NumericalError("minimum-time transfer r0 = " + formatNumber(p.r0) + " AU to rf = " +
                         formatNumber(p.rf) + " AU, sail_accel = " + formatNumber(p.sail_accel) +
                         ": the shooting reached a terminal residual of " +
                         formatNumber(best.residual) + ", not " + formatNumber(o.tolerance));
  PlanarTransferSolution s;
  s.terminal_residual = best.residual;
  s.newton_iterations = best.iterations;
  fillSolution(p, best.z, o, s);
  // The RK4 truncation error seen on the answer: the same shooting with twice the steps, driven
  // to a residual far below the first one's so that its time of flight moves if it must.
  TransferSolverOptions fine = o;
  fine.steps = 2 * o.steps;
  fine.tolerance = 1e-3 * o.tolerance;
  fine.max_newton_iterations = 8;
  const NewtonResult refined = newton(p, best.z, fine);
  s.step_refinement_change = std::abs(refined.z[2] - best.z[2]) / best.z[2];
  return s;
}

std::string transferProfileCsv(const PlanarTransferSolution& s) {
  const double T = canonicalTime_s(), V = kAu / T / 1000;
  std::string out =
      "time_s,time_days,r_AU,radial_velocity_km_s,transverse_velocity_km_s,theta_deg,cone_deg\n";
  char line[256];
  for (const TransferSample& x : s.profile) {
    std::snprintf(line, sizeof line, "%.12g,%.12g,%.12g,%.9g,%.9g,%.9g,%.9g\n", x.t * T,
                  x.t * T / kDay, x.r, x.u * V, x.v * V, x.theta * 180 / kPi, x.cone * 180 / kPi);
    out += line;
  }
  return out;
}

}  // namespace sail::mission
