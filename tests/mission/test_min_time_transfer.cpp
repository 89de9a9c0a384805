// The minimum-time Earth-Mars transfer of an ideal sail (mission/min_time_transfer.h) against
// the answer Bryson publishes for Kelley's problem, Pontryagin's invariants, and an independent
// direct method: piecewise-constant cone angles and the time of flight optimised by NLopt's
// SLSQP on a plain integration of the state (no costates).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <nlopt.hpp>
#include <sstream>
#include <vector>

#include "sail/common/errors.h"
#include "sail/mission/min_time_transfer.h"
#include "sail/mission/orbit.h"

namespace sm = sail::mission;

namespace {

const sm::PlanarTransferSolution& benchmark() {
  static const sm::PlanarTransferSolution s = sm::solveMinTimeTransfer({0.17, 1.0, 1.5237});
  return s;
}

/// The direct method's terminal state: r, u, v after N equal arcs of constant cone angle.
std::vector<double> directShot(const std::vector<double>& x, double A) {
  const int n = static_cast<int>(x.size()) - 1, sub = 40;
  const double h = x[n] / (n * sub);
  double y[3] = {1, 0, 1};
  auto f = [&](const double* s, double a, double* d) {
    const double c = std::cos(a), sn = std::sin(a), r = s[0];
    d[0] = s[1];
    d[1] = s[2] * s[2] / r - 1 / (r * r) + A * c * c * c / (r * r);
    d[2] = -s[1] * s[2] / r + A * c * c * sn / (r * r);
  };
  for (int seg = 0; seg < n; ++seg) {
    for (int k = 0; k < sub; ++k) {
      double k1[3], k2[3], k3[3], k4[3], t[3];
      f(y, x[seg], k1);
      for (int i = 0; i < 3; ++i) t[i] = y[i] + h / 2 * k1[i];
      f(t, x[seg], k2);
      for (int i = 0; i < 3; ++i) t[i] = y[i] + h / 2 * k2[i];
      f(t, x[seg], k3);
      for (int i = 0; i < 3; ++i) t[i] = y[i] + h * k3[i];
      f(t, x[seg], k4);
      for (int i = 0; i < 3; ++i) y[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    }
  }
  return {y[0], y[1], y[2]};
}

struct DirectProblem {
  double A = 0.17, rf = 1.5237, vf = 1 / std::sqrt(1.5237);
  std::vector<double> terminal(const std::vector<double>& x) const {
    const std::vector<double> y = directShot(x, A);
    return {y[0] - rf, y[1], y[2] - vf};
  }
  /// Central-difference Jacobian of terminal() (3 x n, row-major), step 1e-7.
  void jacobian(const std::vector<double>& x, double* grad) const {
    const unsigned n = static_cast<unsigned>(x.size());
    for (unsigned j = 0; j < n; ++j) {
      std::vector<double> xp = x, xm = x;
      xp[j] += 1e-7;
      xm[j] -= 1e-7;
      const std::vector<double> rp = terminal(xp), rm = terminal(xm);
      for (unsigned i = 0; i < 3; ++i) grad[i * n + j] = (rp[i] - rm[i]) / 2e-7;
    }
  }
};

/// Stage 1: reach the Mars orbit in a fixed time longer than the optimum (least squares of the
/// terminal conditions over the angles, LD_LBFGS). Stage 2: shorten the time (SLSQP, terminal
/// conditions as equality constraints) from there.
double directMinimumTime(int segments) {
  const DirectProblem dp;
  const unsigned n = segments + 1;
  // A start that knows nothing of the answer: the angle of largest transverse thrust.
  std::vector<double> x(n, 0.6155);
  x[segments] = 7.6;
  {
    nlopt::opt reach(nlopt::LD_LBFGS, segments);
    reach.set_lower_bounds(-1.5);
    reach.set_upper_bounds(1.5);
    struct Ctx {
      const DirectProblem* dp;
      double tf;
    } ctx{&dp, x[segments]};
    reach.set_min_objective(
        [](unsigned m, const double* a, double* grad, void* data) {
          const Ctx& c = *static_cast<Ctx*>(data);
          std::vector<double> full(a, a + m);
          full.push_back(c.tf);
          const std::vector<double> r = c.dp->terminal(full);
          if (grad) {
            std::vector<double> J(3 * (m + 1));
            c.dp->jacobian(full, J.data());
            for (unsigned j = 0; j < m; ++j)
              grad[j] = 2 * (r[0] * J[j] + r[1] * J[(m + 1) + j] + r[2] * J[2 * (m + 1) + j]);
          }
          return r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
        },
        &ctx);
    reach.set_ftol_abs(1e-20);
    reach.set_maxeval(2000);
    std::vector<double> angles(x.begin(), x.begin() + segments);
    double f = 0;
    reach.optimize(angles, f);
    std::copy(angles.begin(), angles.end(), x.begin());
  }
  nlopt::opt opt(nlopt::LD_SLSQP, n);
  std::vector<double> lo(n, -1.5), hi(n, 1.5);
  lo[segments] = 3;
  hi[segments] = 15;
  opt.set_lower_bounds(lo);
  opt.set_upper_bounds(hi);
  opt.set_min_objective(
      [](unsigned m, const double* a, double* grad, void*) {
        if (grad) {
          for (unsigned i = 0; i + 1 < m; ++i) grad[i] = 0;
          grad[m - 1] = 1;
        }
        return a[m - 1];
      },
      nullptr);
  opt.add_equality_mconstraint(
      [](unsigned m, double* res, unsigned k, const double* a, double* grad, void* data) {
        const DirectProblem& p = *static_cast<const DirectProblem*>(data);
        const std::vector<double> xs(a, a + k);
        const std::vector<double> r = p.terminal(xs);
        for (unsigned i = 0; i < m; ++i) res[i] = r[i];
        if (grad) p.jacobian(xs, grad);
      },
      const_cast<DirectProblem*>(&dp), std::vector<double>(3, 1e-10));
  opt.set_xtol_rel(1e-12);
  opt.set_maxeval(1000);
  double tf = 0;
  try {
    opt.optimize(x, tf);
  } catch (const nlopt::roundoff_limited&) {
    // Converged to the precision of its finite differences; the checks below judge.
  }
  const std::vector<double> end = dp.terminal(x);
  EXPECT_LT(std::abs(end[0]) + std::abs(end[1]) + std::abs(end[2]), 1e-7)
      << "the direct method ended off the Mars orbit";
  return x[segments];
}

}  // namespace

TEST(MinTimeTransfer, ReproducesKelleysEarthMarsAnswerWithinATenthOfAPercent) {
  // Bryson, Dynamic Optimization (1999): t_f = 6.9925 sqrt(AU^3/mu), transfer angle 4.3223.
  const sm::PlanarTransferSolution& s = benchmark();
  EXPECT_LT(std::abs(s.time_of_flight / 6.9925 - 1), 1e-3) << s.time_of_flight;
  EXPECT_LT(std::abs(s.transfer_angle / 4.3223 - 1), 1e-3) << s.transfer_angle;
  EXPECT_NEAR(s.time_of_flight * sm::canonicalTime_s() / sm::kDay, 406.5, 0.5);
}

TEST(MinTimeTransfer, SatisfiesPontryaginsConditions) {
  // Terminal conditions met; the Hamiltonian 1 + lambda . f is zero all along (autonomous
  // problem, free final time); RK4 converged (twice the steps moves t_f by < 1e-9).
  const sm::PlanarTransferSolution& s = benchmark();
  EXPECT_LT(s.terminal_residual, 1e-10);
  EXPECT_LT(s.hamiltonian_spread, 1e-8);
  EXPECT_LT(s.step_refinement_change, 1e-9);
  const sm::TransferSample& end = s.profile.back();
  EXPECT_NEAR(end.r, 1.5237, 1e-10);
  EXPECT_NEAR(end.v, 1 / std::sqrt(1.5237), 1e-10);
  EXPECT_NEAR(s.profile.front().r, 1.0, 0.0);
  for (const sm::TransferSample& x : s.profile) {
    EXPECT_GE(x.cone, -1.5707963268);
    EXPECT_LE(x.cone, 1.5707963268);
  }
}

TEST(MinTimeTransfer, NoDirectSolutionIsFasterAndAFineOneIsAsFast) {
  // Piecewise-constant controls can only do worse than the continuous optimum (up to the
  // direct method's own integration error, 1e-9 here) and approach it as O(1/N^2).
  const double tf = benchmark().time_of_flight;
  const double direct = directMinimumTime(24);
  std::printf("direct (24 arcs) t_f = %.6f, indirect t_f = %.6f\n", direct, tf);
  EXPECT_GT(direct, tf * (1 - 1e-7));
  EXPECT_LT(direct, tf * (1 + 2e-3)) << "direct " << direct << " indirect " << tf;
}

TEST(MinTimeTransfer, InwardTransferToVenusMeetsItsConditions) {
  const sm::PlanarTransferSolution s = sm::solveMinTimeTransfer({0.17, 1.0, 0.7233});
  EXPECT_LT(s.terminal_residual, 1e-10);
  EXPECT_LT(s.hamiltonian_spread, 1e-8);
  // The sail brakes: cone angles against the motion.
  EXPECT_LT(s.profile[s.profile.size() / 2].cone, 0);
  EXPECT_GT(s.transfer_angle, 0);
}

TEST(MinTimeTransfer, ProfileTableReadsAsPlainCsv) {
  const std::string csv = sm::transferProfileCsv(benchmark());
  std::istringstream in(csv);
  std::string header, line;
  std::getline(in, header);
  EXPECT_EQ(header,
            "time_s,time_days,r_AU,radial_velocity_km_s,transverse_velocity_km_s,theta_deg,"
            "cone_deg");
  int rows = 0;
  double lastTime = -1;
  while (std::getline(in, line)) {
    const double t = std::stod(line.substr(0, line.find(',')));
    EXPECT_GT(t, lastTime);
    lastTime = t;
    ++rows;
  }
  EXPECT_EQ(rows, static_cast<int>(benchmark().profile.size()));
  EXPECT_NEAR(lastTime, benchmark().time_of_flight * sm::canonicalTime_s(), 1e-3);
}

TEST(MinTimeTransfer, RefusesProblemsOutsideTheirRanges) {
  const auto message = [](const sm::PlanarTransferProblem& p) {
    try {
      sm::solveMinTimeTransfer(p);
    } catch (const sail::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message({0.0, 1.0, 1.5}).find("sail_accel"), std::string::npos);
  EXPECT_NE(message({0.17, -1.0, 1.5}).find("r0"), std::string::npos);
  EXPECT_NE(message({0.17, 1.0, 1.0}).find("nothing to transfer"), std::string::npos);
}
