// Vane allocation (Eq. 4) against an independent dense-grid search refined by a
// derivative-free local method, plus seam handling and continuity of the angle history.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <nlopt.hpp>
#include <random>
#include <sstream>
#include <vector>

#include "sail/controllers/control.h"
#include "sail/controllers/vane_allocation.h"
#include "sail/geometry/frames.h"

namespace {

using sail::kPi;
constexpr double kHalfPi = kPi / 2;

// Independent reference: 1-degree grid (181 x 181) over the box, then Nelder-Mead (no
// gradient) from each of the best discrete local minima of that grid.
class DenseReference {
 public:
  explicit DenseReference(const sail::VaneAllocationOptions& o) : opt_(o) {
    for (int i = 0; i < kG; ++i) angle_[i] = -kHalfPi + kPi * i / (kG - 1);
    for (int i = 0; i < kG; ++i)
      for (int j = 0; j < kG; ++j)
        normal_.push_back(Eigen::Vector3d(std::sin(angle_[j]),
                                          -std::sin(angle_[i]) * std::cos(angle_[j]),
                                          std::cos(angle_[i]) * std::cos(angle_[j])));
  }

  double cost(const Eigen::Vector3d& s, const Eigen::Vector2d& fc, double a1, double a2) const {
    const Eigen::Vector3d f = sail::calcIdealVaneForce_K(s, a1, a2, opt_.pressure, opt_.vaneArea);
    return opt_.w1 * std::pow(fc[0] - f[1], 2) + opt_.w2 * std::pow(fc[1] - f[2], 2);
  }

  double solve(const Eigen::Vector3d& s, const Eigen::Vector2d& fc) const {
    const double F = 2 * opt_.pressure * opt_.vaneArea;
    std::vector<double> J(normal_.size());
    for (std::size_t k = 0; k < normal_.size(); ++k) {
      const double c = s.dot(normal_[k]), g = c * std::abs(c);
      J[k] = opt_.w1 * std::pow(fc[0] + F * g * normal_[k][1], 2) +
             opt_.w2 * std::pow(fc[1] + F * g * normal_[k][2], 2);
    }
    std::vector<std::pair<double, int>> minima;
    for (int i = 0; i < kG; ++i)
      for (int j = 0; j < kG; ++j) {
        bool isMin = true;
        for (int di = -1; di <= 1; ++di)
          for (int dj = -1; dj <= 1; ++dj) {
            const int ii = i + di, jj = j + dj;
            if (ii >= 0 && ii < kG && jj >= 0 && jj < kG && J[ii * kG + jj] < J[i * kG + j])
              isMin = false;
          }
        if (isMin) minima.emplace_back(J[i * kG + j], i * kG + j);
      }
    std::sort(minima.begin(), minima.end());
    double best = minima.front().first;
    struct Data {
      const DenseReference* self;
      Eigen::Vector3d s;
      Eigen::Vector2d fc;
    };
    Data d{this, s, fc};
    for (std::size_t m = 0; m < std::min<std::size_t>(6, minima.size()); ++m) {
      nlopt::opt nm(nlopt::LN_NELDERMEAD, 2);
      nm.set_lower_bounds({-kHalfPi, -kHalfPi});
      nm.set_upper_bounds({kHalfPi, kHalfPi});
      nm.set_min_objective(
          [](unsigned, const double* x, double*, void* p) {
            auto* dd = static_cast<Data*>(p);
            return dd->self->cost(dd->s, dd->fc, x[0], x[1]);
          },
          &d);
      nm.set_xtol_abs(1e-13);
      nm.set_maxeval(2000);
      nm.set_initial_step(0.5 * kPi / (kG - 1));
      const int idx = minima[m].second;
      std::vector<double> x{angle_[idx / kG], angle_[idx % kG]};
      double Jx = 0;
      try {
        nm.optimize(x, Jx);
      } catch (const std::exception&) {
        Jx = cost(s, fc, x[0], x[1]);
      }
      best = std::min(best, Jx);
    }
    return best;
  }

 private:
  static constexpr int kG = 181;
  sail::VaneAllocationOptions opt_;
  double angle_[kG];
  std::vector<Eigen::Vector3d> normal_;
};

Eigen::Vector3d randomUnit(std::mt19937_64& rng) {
  std::normal_distribution<double> n;
  Eigen::Vector3d v(n(rng), n(rng), n(rng));
  return v.normalized();
}

// Random cases of MatchesDenseGridOverRandomCases. Under AddressSanitizer (CI's second pass,
// which looks for memory and undefined-behaviour errors, at -O1) the same code paths run on a
// fifth of them: that test alone took 75 s there, the critical path of the pass; the release
// pass checks all 10 000 against the dense grid.
#if defined(__SANITIZE_ADDRESS__)
constexpr int kRandomCases = 2000;
#else
constexpr int kRandomCases = 10000;
#endif

TEST(VaneAllocation, MatchesDenseGridOverRandomCases) {
  const sail::VaneAllocationOptions opts;
  sail::VaneAllocator alloc(opts);
  const DenseReference ref(opts);
  const double F = alloc.getMaxForce();
  EXPECT_NEAR(F, 1.026e-3, 1e-9);  // 2 P A_v for the paper's vane (docs/theory.md section 4)
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> u(-1, 1);
  int worse = 0, behind = 0, unreachable = 0;
  double worst = -HUGE_VAL;
  for (int c = 0; c < kRandomCases; ++c) {
    const Eigen::Vector3d s = randomUnit(rng);
    // A third of the demands are beyond the vane's force (unreachable).
    const double scale = (c % 3 == 0) ? 1.6 * F : 0.7 * F;
    const Eigen::Vector2d fc(scale * u(rng), scale * u(rng));
    const Eigen::Vector2d prev(kHalfPi * u(rng), kHalfPi * u(rng));
    const sail::VaneSolution sol =
        (c % 10 == 0) ? alloc.solveCold(s, fc) : alloc.solve(s, fc, prev);
    const double Jref = ref.solve(s, fc);
    ASSERT_LE(std::abs(sol.alpha[0]), kHalfPi);
    ASSERT_LE(std::abs(sol.alpha[1]), kHalfPi);
    ASSERT_NEAR(sol.cost, ref.cost(s, fc, sol.alpha[0], sol.alpha[1]), 1e-18);
    ASSERT_NEAR((fc - sol.lateral - sol.residual).norm(), 0.0, 1e-18);
    worst = std::max(worst, sol.cost - Jref);
    if (sol.cost > Jref + 1e-12) {
      ++worse;
      ADD_FAILURE() << "case " << c << ": s = " << s.transpose() << ", fc = " << fc.transpose()
                    << ", prev = " << prev.transpose() << ": cost " << sol.cost << " > reference "
                    << Jref << " N^2";
    }
    behind += s[2] < 0;
    unreachable += Jref > 1e-10 * F * F;
  }
  EXPECT_EQ(worse, 0);
  EXPECT_GT(behind, kRandomCases / 3);       // the Sun behind the vane is well represented
  EXPECT_GT(unreachable, kRandomCases / 5);  // and so are demands that cannot be met
  std::ostringstream os;
  os << std::scientific << worst;
  RecordProperty("worst_excess_N2", os.str());  // largest (cost - reference) [N^2]
}

// What the paper's defaults (w1 = w2, the Sun near the sail normal) hide, against the same
// dense reference: unequal and one-sided weights, oblique and grazing Sun directions (Sun in
// the vane's x-y plane: the saturated optimum then lies on the seam alpha1 = +-pi/2), warm
// starts on the seam, and mostly saturated demands. The closed form must be taken for the
// saturated cases (else this would only test NLopt) and must never be worse than the NLopt
// algorithm it replaces.
TEST(VaneAllocation, ClosedFormMatchesDenseGridForUnequalWeightsSeamAndSaturation) {
  std::mt19937_64 rng(2828);
  std::uniform_real_distribution<double> u(-1, 1);
  const std::vector<std::pair<double, double>> weights{
      {0.8, 0.2}, {0.1, 0.9}, {1.0, 0.0}, {0.0, 1.0}, {0.5, 0.5}};
  int saturated = 0, closedSaturated = 0, onSeam = 0, cases = 0;
  for (const auto& [w1, w2] : weights) {
    sail::VaneAllocationOptions opts;
    opts.w1 = w1;
    opts.w2 = w2;
    sail::VaneAllocator alloc(opts);
    opts.closedForm = false;
    sail::VaneAllocator nlopt(opts);
    const DenseReference ref(opts);
    const double F = alloc.getMaxForce();
    for (int c = 0; c < 120; ++c, ++cases) {
      Eigen::Vector3d s = randomUnit(rng);
      if (c % 4 == 1) s[2] = 0;  // grazing: the Sun in the vane's x-y plane
      if (c % 4 == 2) s = Eigen::Vector3d(0.3 * u(rng), 0.2 * u(rng), 1.0);  // near the normal
      s.normalize();
      const double scale = (c % 5 == 0) ? 0.4 * F : 1.8 * F;  // mostly beyond the vane's force
      Eigen::Vector2d fc(scale * u(rng), scale * u(rng));
      if (c % 8 == 1) fc[1] = 0;  // demand along K y with a grazing Sun: the seam
      Eigen::Vector2d prev(kHalfPi * u(rng), kHalfPi * u(rng));
      if (c % 3 == 0) prev[0] = (c % 2 ? 1 : -1) * kHalfPi;  // warm start on the seam
      const sail::VaneSolution sol = alloc.solve(s, fc, prev);
      const sail::VaneSolution old = nlopt.solve(s, fc, prev);
      const double Jref = ref.solve(s, fc);
      SCOPED_TRACE("w = (" + std::to_string(w1) + ", " + std::to_string(w2) + "), case " +
                   std::to_string(c));
      ASSERT_LE(std::abs(sol.alpha[0]), kHalfPi);
      ASSERT_LE(std::abs(sol.alpha[1]), kHalfPi);
      ASSERT_NEAR(sol.cost, ref.cost(s, fc, sol.alpha[0], sol.alpha[1]), 1e-18);
      EXPECT_LE(sol.cost, Jref + 1e-12) << "s = " << s.transpose() << ", fc = " << fc.transpose()
                                        << ", prev = " << prev.transpose();
      EXPECT_LE(sol.cost, old.cost + 1e-15 * F * F) << "worse than the NLopt algorithm";
      EXPECT_FALSE(old.closedForm);
      const bool sat = Jref > 1e-6 * F * F;
      saturated += sat;
      closedSaturated += sat && sol.closedForm;
      onSeam += sat && std::abs(std::abs(sol.alpha[0]) - kHalfPi) < 1e-6;
    }
  }
  EXPECT_GT(saturated, cases / 2);
  // One-sided weights (w1 or w2 = 0) leave a segment of optima, where the certificate may still
  // hold or NLopt takes over; elsewhere the closed form is the rule.
  EXPECT_GE(closedSaturated, 0.9 * saturated) << closedSaturated << " of " << saturated;
  EXPECT_GT(onSeam, 10);  // optima on the seam were exercised
}

// The closed form's ordinary case: a saturated vane along a slowly turning demand, warm-started
// from its own previous answer, as in a maneuver: always closed form, optimal, and the vane
// plane turns continuously (the angles themselves jump by about pi where the normal crosses
// the seam, (pi/2, a2) and (-pi/2, -a2) being the same plane).
TEST(VaneAllocation, SaturatedWarmStartsStayClosedFormAndOptimal) {
  sail::VaneAllocationOptions opts;
  opts.w1 = 0.7;
  opts.w2 = 0.3;
  sail::VaneAllocator alloc(opts);
  const DenseReference ref(opts);
  const double F = alloc.getMaxForce();
  const Eigen::Vector3d s = Eigen::Vector3d(0.45, -0.35, 0.82).normalized();
  Eigen::Vector2d prev = Eigen::Vector2d::Zero();
  double maxStep = 0;
  Eigen::Vector3d nPrev = sail::calcVaneNormal_K(0, 0);
  for (int k = 0; k < 360; ++k) {
    const double th = 2 * kPi * k / 360;
    const Eigen::Vector2d fc = 1.5 * F * Eigen::Vector2d(std::cos(th), std::sin(th));
    const sail::VaneSolution sol = alloc.solve(s, fc, prev);
    EXPECT_TRUE(sol.closedForm) << "step " << k;
    if (k % 10 == 0) {
      EXPECT_LE(sol.cost, ref.solve(s, fc) + 1e-12) << "step " << k;
    }
    const Eigen::Vector3d n = sail::calcVaneNormal_K(sol.alpha[0], sol.alpha[1]);
    if (k > 0) maxStep = std::max(maxStep, std::min((n - nPrev).norm(), (n + nPrev).norm()));
    EXPECT_LT(sol.evaluations, 20) << "step " << k;
    prev = sol.alpha;
    nPrev = n;
  }
  EXPECT_LT(maxStep, 0.1) << "largest turn of the vane plane between steps";
}

TEST(VaneAllocation, SeamIsEquivalentAndMirrorIsFound) {
  const sail::VaneAllocationOptions opts;
  const Eigen::Vector3d s = Eigen::Vector3d(0.2, -0.5, 0.6).normalized();
  for (double a2 : {-1.2, -0.3, 0.0, 0.7}) {
    const Eigen::Vector3d fp =
        sail::calcIdealVaneForce_K(s, kHalfPi, a2, opts.pressure, opts.vaneArea);
    const Eigen::Vector3d fm =
        sail::calcIdealVaneForce_K(s, -kHalfPi, -a2, opts.pressure, opts.vaneArea);
    EXPECT_NEAR((fp - fm).norm(), 0.0, 1e-18);
  }
  // The demand is what the vane makes at (-pi/2 + 0.2, -0.3), the mirror of the point
  // (pi/2 + 0.2, 0.3) just outside the box; warm start on the other side of the seam.
  sail::VaneAllocator alloc(opts);
  const Eigen::Vector3d f =
      sail::calcIdealVaneForce_K(s, -kHalfPi + 0.2, -0.3, opts.pressure, opts.vaneArea);
  const sail::VaneSolution sol = alloc.solve(s, f.tail<2>(), Eigen::Vector2d(kHalfPi - 0.05, 0.3));
  // The lateral force alone does not fix the angles (f1 is free), so only the cost and the
  // side of the seam are checked: the solution is across the seam, near the mirror point.
  EXPECT_LT(sol.cost, 1e-20);
  EXPECT_LT(sol.alpha[0], -kHalfPi + 0.5);
  // Found by the mirrored restart of the warm local run, not by the grid fallback (which the
  // allocator runs only when the local candidates leave the demand unmet).
  EXPECT_FALSE(sol.usedFallback);
}

// Angle history along a slowly rotating demand: no jumps between equivalent optima.
void expectContinuous(const Eigen::Vector3d& s, double cx, double cy, double radius) {
  const sail::VaneAllocationOptions opts;
  sail::VaneAllocator alloc(opts);
  const double F = alloc.getMaxForce();
  Eigen::Vector2d prev = alloc.solveCold(s, F * Eigen::Vector2d(cx + radius, cy)).alpha;
  double maxStep = 0;
  const int kSteps = 3600;
  for (int k = 1; k <= kSteps; ++k) {
    const double th = 2 * kPi * k / kSteps;
    const Eigen::Vector2d fc =
        F * Eigen::Vector2d(cx + radius * std::cos(th), cy + radius * std::sin(th));
    const sail::VaneSolution sol = alloc.solve(s, fc, prev);
    maxStep = std::max(maxStep, (sol.alpha - prev).norm());
    prev = sol.alpha;
  }
  EXPECT_LT(maxStep, 0.02) << "largest angle step [rad] along the demand circle";
}

TEST(VaneAllocation, RotatingDemandGivesContinuousAngles) {
  expectContinuous(Eigen::Vector3d::UnitZ(), 0.0, -0.5, 0.3);  // paper: Sun on the normal
  expectContinuous(Eigen::Vector3d(0.4, -0.3, 0.87).normalized(), 0.05, -0.3, 0.2);   // oblique Sun
  expectContinuous(Eigen::Vector3d(0.3, 0.5, -0.8).normalized(), -0.05, -0.3, 0.15);  // Sun behind
}

TEST(VaneAllocation, SlewLimitAndLag) {
  sail::VaneAllocationOptions opts;
  opts.slewRateLimit = 0.1;  // rad/s
  sail::Allocator alloc(opts);
  const double F = 2 * opts.pressure * opts.vaneArea;
  Eigen::Matrix<double, 8, 1> z = Eigen::Matrix<double, 8, 1>::Constant(-0.4 * F);
  z[0] = 0.3 * F;
  const Eigen::Matrix<double, 8, 1> prev = Eigen::Matrix<double, 8, 1>::Zero();
  const sail::AllocationResult r = alloc.allocate(Eigen::Vector3d::UnitZ(), z, prev, 0.1);
  EXPECT_LE(r.alpha.cwiseAbs().maxCoeff(), 0.01 + 1e-15);
  EXPECT_GT(r.alpha.cwiseAbs().maxCoeff(), 0.01 - 1e-15);
  // Achieved forces are those of the limited angles.
  const Eigen::Vector3d f1 = sail::calcIdealVaneForce_K(Eigen::Vector3d::UnitZ(), r.alpha[0],
                                                        r.alpha[1], opts.pressure, opts.vaneArea);
  EXPECT_NEAR((r.zAchieved.head<2>() - f1.tail<2>()).norm(), 0.0, 1e-18);
  EXPECT_NEAR((r.residual - (z - r.zAchieved)).norm(), 0.0, 1e-18);

  sail::VaneAllocationOptions lagOpts;
  lagOpts.lagTimeConstant = 2.0;
  sail::Allocator lagged(lagOpts), free(sail::VaneAllocationOptions{});
  const sail::AllocationResult rf = free.allocate(Eigen::Vector3d::UnitZ(), z, prev, 0.1);
  const sail::AllocationResult rl = lagged.allocate(Eigen::Vector3d::UnitZ(), z, prev, 0.1);
  EXPECT_NEAR((rl.alpha - (1 - std::exp(-0.05)) * rf.alpha).norm(), 0.0, 1e-12);
}

TEST(VaneAllocation, RejectsBadOptionsAndInputs) {
  sail::VaneAllocationOptions o;
  o.w1 = 1.5;
  EXPECT_THROW(
      {
        try {
          sail::VaneAllocator a(o);
        } catch (const std::invalid_argument& e) {
          EXPECT_NE(std::string(e.what()).find("w1"), std::string::npos);
          throw;
        }
      },
      std::invalid_argument);
  o = {};
  o.localAlgorithm = "bogus";
  EXPECT_THROW(sail::VaneAllocator a(o), std::invalid_argument);
  o = {};
  o.gridSize = 2;
  EXPECT_THROW(sail::VaneAllocator a(o), std::invalid_argument);
  sail::VaneAllocator a;
  EXPECT_THROW(a.solve(Eigen::Vector3d::Zero(), Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()),
               std::invalid_argument);
  sail::Allocator all;
  EXPECT_THROW(all.allocate(Eigen::Vector3d::UnitZ(), Eigen::Matrix<double, 8, 1>::Zero(),
                            Eigen::Matrix<double, 8, 1>::Zero(), -1.0),
               std::invalid_argument);
}

TEST(VaneAllocation, SwitchHysteresisKeepsNearerNearOptimalSolutions) {
  // Hysteresis chooses among the NLopt path's candidates (it bypasses the closed form); compare
  // with the same path without it.
  sail::VaneAllocationOptions o;
  o.closedForm = false;
  sail::VaneAllocator exact(o);
  o.switchHysteresis = 0.05;
  sail::VaneAllocator sticky(o);
  const DenseReference ref(o);
  const double F = exact.getMaxForce();
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int c = 0; c < 300; ++c) {
    const Eigen::Vector3d s = randomUnit(rng);
    const Eigen::Vector2d fc(2 * F * u(rng), 2 * F * u(rng));
    const Eigen::Vector2d prev(kHalfPi * u(rng), kHalfPi * u(rng));
    const sail::VaneSolution a = exact.solve(s, fc, prev), b = sticky.solve(s, fc, prev);
    EXPECT_LE(b.cost, 1.05 * ref.solve(s, fc) + 1e-12) << "case " << c;
    EXPECT_LE((b.alpha - prev).norm(), (a.alpha - prev).norm() + 1e-9) << "case " << c;
  }
  o.switchHysteresis = -0.1;
  EXPECT_THROW(sail::VaneAllocator bad(o), std::invalid_argument);
}

TEST(VaneAllocation, LocalAlgorithmsAllMatchReference) {
  for (const char* alg : {"mma", "lbfgs"}) {
    sail::VaneAllocationOptions o;
    o.localAlgorithm = alg;
    sail::VaneAllocator alloc(o);
    const DenseReference ref(o);
    const double F = alloc.getMaxForce();
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int c = 0; c < 300; ++c) {
      const Eigen::Vector3d s = randomUnit(rng);
      const Eigen::Vector2d fc(F * u(rng), F * u(rng));
      const sail::VaneSolution sol = alloc.solve(s, fc, Eigen::Vector2d(u(rng), u(rng)));
      EXPECT_LE(sol.cost, ref.solve(s, fc) + 1e-12) << alg << " case " << c;
    }
  }
}

}  // namespace

// --- the four-vane allocation with the Sun off the sail normal ------------------------------

// K_i frames written out by hand from docs/theory.md section 3 (K x = d_i outward along boom i,
// K z = B z, K y = K z x K x): columns are K x, K y, K z in B components. Independent of
// sail::calcR_BK on purpose.
Eigen::Matrix3d handR_BK(int vane) {
  Eigen::Matrix3d R;
  switch (vane) {
    case 1:  // d1 = +x1: K y = +x2
      R << 1, 0, 0, 0, 1, 0, 0, 0, 1;
      break;
    case 2:  // d2 = +x2: K y = z x x2 = -x1
      R << 0, -1, 0, 1, 0, 0, 0, 0, 1;
      break;
    case 3:  // d3 = -x1: K y = -x2
      R << -1, 0, 0, 0, -1, 0, 0, 0, 1;
      break;
    default:  // d4 = -x2: K y = +x1
      R << 0, 1, 0, -1, 0, 0, 0, 0, 1;
      break;
  }
  return R;
}

// Allocator::allocate must hand each vane the Sun direction in that vane's own frame,
// s_K = R_BK^T s_B. With s_B = +z (every other test) all four frames see the same s_K, so a
// frame error is invisible there; with an oblique Sun vanes 2 and 4 (rotated +-90 degrees
// about z, R_BK^T != R_BK) see different directions than vanes 1 and 3.
TEST(VaneAllocation, AllocateUsesEachVaneFrameForObliqueSun) {
  const sail::VaneAllocationOptions opts;
  const double F = 2 * opts.pressure * opts.vaneArea;
  // Oblique directions, the Sun behind the sail, and grazing ones close to the sail plane
  // (there the vanes' best normals lie near the K x-y plane, i.e. near the seam |alpha1| = pi/2).
  const std::vector<Eigen::Vector3d> suns{
      Eigen::Vector3d(0.5, 0.0, 0.866),    Eigen::Vector3d(0.0, 0.6, 0.8),
      Eigen::Vector3d(0.4, -0.3, 0.866),   Eigen::Vector3d(-0.7, 0.2, 0.5),
      Eigen::Vector3d(0.3, 0.5, -0.8),     Eigen::Vector3d(0.1, 0.995, 0.02),
      Eigen::Vector3d(-0.995, 0.05, 0.05), Eigen::Vector3d(0.69, -0.69, 0.2)};
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(-1, 1);
  int nearSeam = 0, differ = 0;
  for (std::size_t c = 0; c < suns.size(); ++c) {
    const Eigen::Vector3d s_B = suns[c].normalized();
    Eigen::Matrix<double, 8, 1> z, prev;
    for (int j = 0; j < 8; ++j) z[j] = 0.4 * F * u(rng), prev[j] = 0.3 * u(rng);
    sail::Allocator all(opts);
    const sail::AllocationResult r = all.allocate(s_B, z, prev);
    double cost = 0;
    for (int i = 1; i <= 4; ++i) {
      SCOPED_TRACE("case " + std::to_string(c) + ", vane " + std::to_string(i));
      const Eigen::Matrix3d R = handR_BK(i);
      ASSERT_NEAR((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-15);
      ASSERT_NEAR(R.determinant(), 1.0, 1e-15);
      const Eigen::Vector3d s_K = R.transpose() * s_B;
      sail::VaneAllocator single(opts);  // fresh: same algorithm, same inputs, same answer
      const sail::VaneSolution ref =
          single.solve(s_K, z.segment<2>(2 * (i - 1)), prev.segment<2>(2 * (i - 1)));
      const Eigen::Vector2d a = r.alpha.segment<2>(2 * (i - 1));
      EXPECT_NEAR((a - ref.alpha).norm(), 0.0, 1e-12);
      EXPECT_NEAR((r.zAchieved.segment<2>(2 * (i - 1)) - ref.lateral).norm(), 0.0, 1e-15);
      // The achieved force is the ideal reflector's at the returned angles, with the Sun in
      // this vane's frame (formula of docs/theory.md section 6 written out here).
      const Eigen::Vector3d n(std::sin(a[1]), -std::sin(a[0]) * std::cos(a[1]),
                              std::cos(a[0]) * std::cos(a[1]));
      const double sn = s_K.dot(n);
      const Eigen::Vector3d f_K = -F * sn * std::abs(sn) * n;
      EXPECT_NEAR((r.f_K.segment<3>(3 * (i - 1)) - f_K).norm(), 0.0, 1e-15);
      cost += ref.cost;
      nearSeam += std::abs(std::abs(a[0]) - kHalfPi) < 0.2;
      // The frame matters: the same demand with the Sun seen in vane 1's frame (= s_B) would
      // give other angles for vanes 2 and 4.
      if (i % 2 == 0) {
        sail::VaneAllocator other(opts);
        const sail::VaneSolution wrong =
            other.solve(s_B, z.segment<2>(2 * (i - 1)), prev.segment<2>(2 * (i - 1)));
        differ += (wrong.alpha - ref.alpha).norm() > 1e-6;
      }
    }
    EXPECT_NEAR(r.cost, cost, 1e-18);
  }
  EXPECT_GT(nearSeam, 0);  // some vanes did end near the seam
  EXPECT_GE(differ, 12);   // the oblique cases do tell the frames apart
}

// ---- faults (issue 25 item 2): reallocation over the healthy vanes ---------------------------

namespace {

// Eq. 4 cost of a vane with one angle frozen, minimised over a 0.01-degree grid of the free one
// (an independent 1-D reference: its minimum is an upper bound of the true one to ~1e-9 F^2).
double oneAxisReference(const DenseReference& ref, const Eigen::Vector3d& s,
                        const Eigen::Vector2d& fc, const Eigen::Vector2d& prev, int frozen) {
  double best = HUGE_VAL;
  Eigen::Vector2d a = prev;
  for (int k = 0; k <= 18000; ++k) {
    a[1 - frozen] = -kHalfPi + kPi * k / 18000.0;
    best = std::min(best, ref.cost(s, fc, a[0], a[1]));
  }
  return best;
}

}  // namespace

// For every faulty vane and kind, over random Sun directions, demands and previous angles: the
// faulty vane does what its fault allows (lost: no force; stuck: the previous angles exactly; one
// axis stuck: that angle kept, the free one optimal against a 0.01-degree grid, to the
// 1e-12 N^2 of the other tests, above the near-equal tolerance 1e-8 F^2 within which the
// angle nearest the previous one is taken), the demand moved
// onto the healthy vanes keeps the law's torque B_Theta z (three healthy
// vanes reach any torque) and changes the healthy entries least (the change lies in the row
// space of the healthy columns), and each healthy vane is optimal for its new demand against
// the dense 2-D reference.
TEST(VaneAllocation, FaultyVaneReallocationIsOptimalOverTheHealthySet) {
  const sail::VaneAllocationOptions opts;
  sail::Allocator alloc(opts);
  const DenseReference ref(opts);
  const double F = 2 * opts.pressure * opts.vaneArea;
  const Eigen::Matrix3d J = Eigen::Vector3d(1.7e6, 1.7e6, 3.4e6).asDiagonal();
  const sail::ControlModel cm = sail::ControlModel::fromConventions(106.07, 450.0, J);
  std::mt19937_64 rng(2525);
  std::uniform_real_distribution<double> u(-1, 1);
  const sail::VaneHealth kinds[] = {sail::VaneHealth::Lost, sail::VaneHealth::Stuck,
                                    sail::VaneHealth::Axis1Stuck, sail::VaneHealth::Axis2Stuck};
  int cases = 0;
  for (int c = 0; c < 48; ++c) {
    const int bad = c % 4;
    const sail::VaneHealth kind = kinds[(c / 4) % 4];
    // The Sun within 60 degrees of the sail normal (B z), as in a maneuver, so vanes have force.
    Eigen::Vector3d s_B(0.6 * u(rng), 0.6 * u(rng), 1.0);
    s_B.normalize();
    sail::Vector8d z, prev;
    for (int k = 0; k < 8; ++k) z[k] = 0.3 * F * u(rng), prev[k] = 1.2 * u(rng);
    sail::AllocationFaults faults;
    faults.health[bad] = kind;
    faults.B_Theta = cm.B_Theta;
    const sail::AllocationResult r = alloc.allocate(s_B, z, prev, 0.1, &faults);
    SCOPED_TRACE("case " + std::to_string(c) + ", vane " + std::to_string(bad + 1));
    const Eigen::Vector3d s_K = (sail::calcR_BK(bad + 1).transpose() * s_B).normalized();
    if (kind == sail::VaneHealth::Lost) {
      EXPECT_EQ(r.zAchieved.segment<2>(2 * bad).norm(), 0.0);
      EXPECT_EQ(r.f_K.segment<3>(3 * bad).norm(), 0.0);
    } else if (kind == sail::VaneHealth::Stuck) {
      EXPECT_EQ(r.alpha.segment<2>(2 * bad), prev.segment<2>(2 * bad));
    } else {
      const int frozen = kind == sail::VaneHealth::Axis1Stuck ? 0 : 1;
      EXPECT_EQ(r.alpha[2 * bad + frozen], prev[2 * bad + frozen]);
      const Eigen::Vector2d fc = z.segment<2>(2 * bad), a = r.alpha.segment<2>(2 * bad);
      EXPECT_LE(ref.cost(s_K, fc, a[0], a[1]),
                oneAxisReference(ref, s_K, fc, prev.segment<2>(2 * bad), frozen) + 1e-12);
    }
    // The torque of the law, met by the allocated demand (faulty entries = what they make).
    EXPECT_EQ(r.zAllocated.segment<2>(2 * bad), r.zAchieved.segment<2>(2 * bad));
    const Eigen::Vector3d T = cm.B_Theta * z;
    EXPECT_LT((cm.B_Theta * r.zAllocated - T).norm(), 1e-12 * (T.norm() + F * 100));
    // Least change: the healthy change is orthogonal to the null space of the healthy columns.
    Eigen::MatrixXd B_H(3, 6);
    Eigen::VectorXd d(6);
    for (int i = 0, j = 0; i < 4; ++i) {
      if (i == bad) continue;
      B_H.middleCols<2>(2 * j) = cm.B_Theta.middleCols<2>(2 * i);
      d.segment<2>(2 * j) = (r.zAllocated - z).segment<2>(2 * i);
      ++j;
    }
    const Eigen::MatrixXd N = B_H.fullPivLu().kernel();
    ASSERT_EQ(N.cols(), 3);  // six inputs, three torques
    EXPECT_LT((N.transpose() * d).norm(), 1e-12 * (d.norm() + F));
    // Each healthy vane optimal for its allocated demand (dense 2-D reference).
    for (int i = 0; i < 4; ++i) {
      if (i == bad) continue;
      const Eigen::Vector3d si = (sail::calcR_BK(i + 1).transpose() * s_B).normalized();
      const Eigen::Vector2d fc = r.zAllocated.segment<2>(2 * i), a = r.alpha.segment<2>(2 * i);
      EXPECT_LE(ref.cost(si, fc, a[0], a[1]), ref.solve(si, fc) + 1e-12) << "vane " << i + 1;
    }
    ++cases;
  }
  EXPECT_EQ(cases, 48);
  // All healthy: the allocation is the one without faults, bit for bit.
  sail::Vector8d z = sail::Vector8d::Constant(0.1 * F), prev = sail::Vector8d::Constant(0.2);
  sail::AllocationFaults none;
  none.B_Theta = cm.B_Theta;
  EXPECT_EQ(alloc.allocate(Eigen::Vector3d::UnitZ(), z, prev, 0.1, &none).alpha,
            alloc.allocate(Eigen::Vector3d::UnitZ(), z, prev, 0.1).alpha);
}
