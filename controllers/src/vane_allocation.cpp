#include "sail/controllers/vane_allocation.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <nlopt.hpp>
#include <stdexcept>
#include <vector>

#include "sail/geometry/frames.h"
#include "sail/geometry/optics.h"
#include "sail/controllers/control.h"
#include "sail/common/errors.h"

namespace sail {

namespace {

constexpr double kHalfPi = kPi / 2;
// A local result this close to alpha1 = +-pi/2 counts as "on the seam".
constexpr double kEdgeTol = 1e-7;
// Normalised cost below which a demand counts as met: (1e-10 of the largest force)^2.
constexpr double kMetCost = 1e-20;

void requireRange(const char* name, double v, double lo, double hi, const char* unit) {
  if (!(v >= lo && v <= hi) || !std::isfinite(v)) {
    throw sail::InputError(std::string("VaneAllocationOptions: ") + name + " = " +
                           sail::formatNumber(v) + " " + unit + " is outside the valid range [" +
                           sail::formatNumber(lo) + ", " + sail::formatNumber(hi) + "]");
  }
}

nlopt::algorithm parseLocalAlgorithm(const std::string& name) {
  if (name == "slsqp") return nlopt::LD_SLSQP;
  if (name == "mma") return nlopt::LD_MMA;
  if (name == "lbfgs") return nlopt::LD_LBFGS;
  throw sail::InputError("VaneAllocationOptions: localAlgorithm = '" + name +
                         "' is not one of: slsqp, mma, lbfgs");
}

}  // namespace

void VaneAllocationOptions::validate() const {
  requireRange("pressure", pressure, 1e-300, 1.0, "Pa");
  requireRange("vaneArea", vaneArea, 1e-300, 1e12, "m^2");
  requireRange("w1", w1, 0.0, 1.0, "");
  requireRange("w2", w2, 0.0, 1.0, "");
  if (!(w1 + w2 > 0)) throw sail::InputError("VaneAllocationOptions: w1 + w2 must be > 0");
  requireRange("localMaxEvaluations", localMaxEvaluations, 1, 1e6, "");
  requireRange("gridSize", gridSize, 3, 1000, "");
  requireRange("fallbackStarts", fallbackStarts, 1, 100, "");
  requireRange("gridMargin", gridMargin, 0.0, 10.0, "");
  requireRange("switchHysteresis", switchHysteresis, 0.0, 10.0, "");
  requireRange("plateauStarts", plateauStarts, 0, 100, "");
  requireRange("directMaxEvaluations", directMaxEvaluations, 1, 1e7, "");
  requireRange("nearEqualTolerance", nearEqualTolerance, 0.0, 1.0, "");
  requireRange("slewRateLimit", slewRateLimit, 0.0, 1e6, "rad/s");
  requireRange("lagTimeConstant", lagTimeConstant, 0.0, 1e9, "s");
  parseLocalAlgorithm(localAlgorithm);
}

// ----------------------------------------------------------------------------------------
// The objective works in units of the largest vane force F = 2 P A_v, so that the cost is
// O(1) and NLopt's absolute tolerances mean the same thing for every vane size.
class VaneAllocator::Impl {
 public:
  explicit Impl(const VaneAllocationOptions& o)
      : opt(o), F(2.0 * o.pressure * o.vaneArea), local(parseLocalAlgorithm(o.localAlgorithm), 2) {
    const std::vector<double> lo{-kHalfPi, -kHalfPi}, hi{kHalfPi, kHalfPi};
    local.set_lower_bounds(lo);
    local.set_upper_bounds(hi);
    local.set_min_objective(&Impl::objective, this);
    local.set_xtol_abs(1e-11);
    local.set_ftol_abs(1e-18);
    local.set_maxeval(o.localMaxEvaluations);
    const int g = o.gridSize;
    for (int i = 0; i < g; ++i) gridAngle.push_back(-kHalfPi + 2.0 * kHalfPi * i / (g - 1));
    for (int i = 0; i < g; ++i)
      for (int j = 0; j < g; ++j)
        gridNormal.push_back(calcVaneNormal_K(gridAngle[i], gridAngle[j]));
    gridCost.resize(gridNormal.size());
  }

  struct Candidate {
    double a1, a2, J;
  };

  // Normalised cost and gradient. The normal n = calcVaneNormal_K(x) (frames.h) is written out
  // here with its derivatives, which share the sines and cosines (the hot objective).
  double eval(const double* x, double* grad) {
    ++evaluations;
    const double s1 = std::sin(x[0]), c1 = std::cos(x[0]), s2 = std::sin(x[1]), c2 = std::cos(x[1]);
    const double n2 = -s1 * c2, n3 = c1 * c2;
    const double c = s[0] * s2 + s[1] * n2 + s[2] * n3;
    const double g = c * std::abs(c);
    const double e2 = fc2 + g * n2;  // f2c - f2, f2 = -g n2
    const double e3 = fc3 + g * n3;
    const double J = opt.w1 * e2 * e2 + opt.w2 * e3 * e3;
    if (grad) {
      // dn/da1 = (0, -c1 c2, -s1 c2), dn/da2 = (c2, s1 s2, -c1 s2)
      const double dn2_1 = -c1 * c2, dn3_1 = -s1 * c2;
      const double dn1_2 = c2, dn2_2 = s1 * s2, dn3_2 = -c1 * s2;
      const double dc1 = s[1] * dn2_1 + s[2] * dn3_1;
      const double dc2 = s[0] * dn1_2 + s[1] * dn2_2 + s[2] * dn3_2;
      const double two_ac = 2.0 * std::abs(c);
      // de_k/da = d(g n_k)/da = 2|c| dc n_k + g dn_k
      const double de2_1 = two_ac * dc1 * n2 + g * dn2_1, de3_1 = two_ac * dc1 * n3 + g * dn3_1;
      const double de2_2 = two_ac * dc2 * n2 + g * dn2_2, de3_2 = two_ac * dc2 * n3 + g * dn3_2;
      grad[0] = 2.0 * (opt.w1 * e2 * de2_1 + opt.w2 * e3 * de3_1);
      grad[1] = 2.0 * (opt.w1 * e2 * de2_2 + opt.w2 * e3 * de3_2);
    }
    if (J < bestJ) {
      bestJ = J;
      bestX[0] = x[0];
      bestX[1] = x[1];
    }
    return J;
  }

  static double objective(unsigned, const double* x, double* grad, void* data) {
    return static_cast<Impl*>(data)->eval(x, grad);
  }

  void setProblem(const Eigen::Vector3d& s_K, const Eigen::Vector2d& f_c) {
    const double ns = s_K.norm();
    if (!(ns > 0) || !std::isfinite(ns))
      throw sail::InputError("VaneAllocator: Sun vector has zero or non-finite length");
    if (!f_c.allFinite())
      throw sail::InputError("VaneAllocator: commanded force is not finite");
    s = s_K / ns;
    fc2 = f_c[0] / F;
    fc3 = f_c[1] / F;
  }

  Candidate runLocal(double a1, double a2) {
    x.resize(2);  // a member: no allocation per run
    x[0] = std::clamp(a1, -kHalfPi, kHalfPi);
    x[1] = std::clamp(a2, -kHalfPi, kHalfPi);
    bestJ = HUGE_VAL;
    double J = 0;
    try {
      local.optimize(x, J);
    } catch (const std::exception&) {
      // roundoff_limited and friends: the best point seen is still valid.
    }
    return {bestX[0], bestX[1], bestJ};
  }

  // Local run plus, when it ends on the alpha1 seam, a run from the mirrored point.
  void runLocalWithMirror(double a1, double a2, std::vector<Candidate>& out) {
    const Candidate c = runLocal(a1, a2);
    out.push_back(c);
    if (std::abs(std::abs(c.a1) - kHalfPi) < kEdgeTol) out.push_back(runLocal(-c.a1, -c.a2));
  }

  // Coarse-grid minimum [normalised cost] and its index; fills gridCost.
  int evalGrid() {
    int best = 0;
    for (std::size_t k = 0; k < gridNormal.size(); ++k) {
      const Eigen::Vector3d& n = gridNormal[k];
      const double c = s.dot(n);
      const double g = c * std::abs(c);
      const double e2 = fc2 + g * n[1], e3 = fc3 + g * n[2];
      gridCost[k] = opt.w1 * e2 * e2 + opt.w2 * e3 * e3;
      if (gridCost[k] < gridCost[static_cast<std::size_t>(best)]) best = static_cast<int>(k);
    }
    evaluations += static_cast<int>(gridNormal.size());
    return best;
  }

  // The best few discrete local minima of the coarse grid, best first.
  const std::vector<int>& gridMinima() {
    const int g = opt.gridSize;
    minima.clear();  // a member: no allocation per call
    for (int i = 0; i < g; ++i) {
      for (int j = 0; j < g; ++j) {
        const double Jij = gridCost[static_cast<std::size_t>(i * g + j)];
        bool isMin = true;
        for (int di = -1; di <= 1 && isMin; ++di)
          for (int dj = -1; dj <= 1; ++dj) {
            const int ii = i + di, jj = j + dj;
            if ((di || dj) && ii >= 0 && ii < g && jj >= 0 && jj < g &&
                gridCost[static_cast<std::size_t>(ii * g + jj)] < Jij) {
              isMin = false;
              break;
            }
          }
        if (isMin) minima.push_back(i * g + j);
      }
    }
    const std::size_t k =
        std::min<std::size_t>(minima.size(), static_cast<std::size_t>(opt.fallbackStarts));
    std::partial_sort(
        minima.begin(), minima.begin() + static_cast<long>(k), minima.end(), [this](int a, int b) {
          return gridCost[static_cast<std::size_t>(a)] < gridCost[static_cast<std::size_t>(b)];
        });
    minima.resize(k);
    return minima;
  }

  // Polishes the grid minima that may lead to a better basin than the candidates found so
  // far: those within gridMargin of the best candidate and not beside an existing one.
  // Returns true if any polish ran. \p all: polish them regardless (cold start).
  bool runFallback(std::vector<Candidate>& out, bool all) {
    const int g = opt.gridSize;
    const double spacing = 2.0 * kHalfPi / (g - 1);
    double Jbest = HUGE_VAL;
    for (const Candidate& c : out) Jbest = std::min(Jbest, c.J);
    bool ran = false;
    for (int idx : gridMinima()) {
      const double a1 = gridAngle[static_cast<std::size_t>(idx / g)];
      const double a2 = gridAngle[static_cast<std::size_t>(idx % g)];
      if (!all) {
        if (gridCost[static_cast<std::size_t>(idx)] >= Jbest + opt.gridMargin) continue;
        bool beside = false;
        for (const Candidate& c : out)
          beside = beside ||
                   (std::abs(c.a1 - a1) < 1.5 * spacing && std::abs(c.a2 - a2) < 1.5 * spacing &&
                    c.J <= gridCost[static_cast<std::size_t>(idx)]);
        if (beside) continue;
      }
      runLocalWithMirror(a1, a2, out);
      ran = true;
    }
    if (opt.useDirect && (all || ran)) {
      nlopt::opt direct(nlopt::GN_DIRECT_L, 2);
      direct.set_lower_bounds(std::vector<double>{-kHalfPi, -kHalfPi});
      direct.set_upper_bounds(std::vector<double>{kHalfPi, kHalfPi});
      direct.set_min_objective(&Impl::objective, this);
      direct.set_maxeval(opt.directMaxEvaluations);
      std::vector<double> x{0.0, 0.0};
      double J = 0;
      bestJ = HUGE_VAL;
      try {
        direct.optimize(x, J);
      } catch (const std::exception&) {
      }
      runLocalWithMirror(bestX[0], bestX[1], out);
    }
    return ran;
  }

  // Where the best candidate makes (almost) no force (its normal nearly perpendicular to the
  // Sun), the cost is flat to second order in the angles, and a shallow better minimum of a
  // slightly lit vane can hide beside that plateau from both the gradient method and the
  // grid. Restart from a ring of normals lit at |s.n| = 0.1 around the Sun direction.
  bool runPlateauEscape(std::vector<Candidate>& out) {
    const Candidate* best = &out.front();
    for (const Candidate& c : out)
      if (c.J < best->J) best = &c;
    const Eigen::Vector3d n = calcVaneNormal_K(best->a1, best->a2);
    if (std::abs(s.dot(n)) > 0.1 || (fc2 == 0 && fc3 == 0)) return false;
    const Eigen::Vector3d a =
        std::abs(s[0]) < 0.6 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    const Eigen::Vector3d e1 = s.cross(a).normalized(), e2 = s.cross(e1);
    constexpr double kLit = 0.1;
    const double side = std::sqrt(1.0 - kLit * kLit);
    for (int k = 0; k < opt.plateauStarts; ++k) {
      const double phi = 2.0 * kHalfPi * 2.0 * k / opt.plateauStarts;
      Eigen::Vector3d m = kLit * s + side * (std::cos(phi) * e1 + std::sin(phi) * e2);
      if (m[2] < 0) m = -m;
      const Eigen::Vector2d a = calcVaneAngles_K(m);
      runLocalWithMirror(a[0], a[1], out);
    }
    return true;
  }

  // Among near-equal optima, the one nearest the reference angles.
  static Candidate choose(const std::vector<Candidate>& cands, double a1Ref, double a2Ref,
                          double tol, double relTol = 0.0) {
    double Jmin = HUGE_VAL;
    for (const Candidate& c : cands) Jmin = std::min(Jmin, c.J);
    const Candidate* pick = nullptr;
    double dBest = HUGE_VAL;
    for (const Candidate& c : cands) {
      if (c.J > Jmin * (1.0 + relTol) + tol) continue;
      const double d = (c.a1 - a1Ref) * (c.a1 - a1Ref) + (c.a2 - a2Ref) * (c.a2 - a2Ref);
      if (d < dBest) {
        dBest = d;
        pick = &c;
      }
    }
    return *pick;
  }

  VaneSolution finish(const Candidate& c, const Eigen::Vector2d& f_c, bool usedFallback) const {
    VaneSolution sol;
    sol.alpha = {c.a1, c.a2};
    sol.f_K = calcIdealVaneForce_K(s, c.a1, c.a2, opt.pressure, opt.vaneArea);
    sol.lateral = sol.f_K.tail<2>();
    sol.residual = f_c - sol.lateral;
    sol.cost =
        opt.w1 * sol.residual[0] * sol.residual[0] + opt.w2 * sol.residual[1] * sol.residual[1];
    sol.evaluations = evaluations;
    sol.usedFallback = usedFallback;
    return sol;
  }

  VaneAllocationOptions opt;
  double F;
  nlopt::opt local;
  std::vector<double> gridAngle;
  std::vector<Eigen::Vector3d> gridNormal;
  std::vector<double> gridCost;
  Eigen::Vector3d s = Eigen::Vector3d::UnitZ();
  double fc2 = 0, fc3 = 0;
  int evaluations = 0;
  double bestJ = HUGE_VAL;
  double bestX[2] = {0, 0};
  std::vector<Candidate> cands;
  std::vector<int> minima;
  std::vector<double> x;
};

VaneAllocator::VaneAllocator(const VaneAllocationOptions& options) {
  options.validate();
  impl_ = std::make_unique<Impl>(options);
}
VaneAllocator::~VaneAllocator() = default;
VaneAllocator::VaneAllocator(VaneAllocator&&) noexcept = default;
VaneAllocator& VaneAllocator::operator=(VaneAllocator&&) noexcept = default;

const VaneAllocationOptions& VaneAllocator::getOptions() const { return impl_->opt; }
double VaneAllocator::getMaxForce() const { return impl_->F; }

double VaneAllocator::calcCost(const Eigen::Vector3d& s_K, const Eigen::Vector2d& f_c,
                               const Eigen::Vector2d& alpha) const {
  const Eigen::Vector3d f = calcIdealVaneForce_K(s_K.normalized(), alpha[0], alpha[1],
                                                 impl_->opt.pressure, impl_->opt.vaneArea);
  const double e2 = f_c[0] - f[1], e3 = f_c[1] - f[2];
  return impl_->opt.w1 * e2 * e2 + impl_->opt.w2 * e3 * e3;
}

VaneSolution VaneAllocator::solve(const Eigen::Vector3d& s_K, const Eigen::Vector2d& f_c,
                                  const Eigen::Vector2d& alphaPrev) {
  Impl& m = *impl_;
  if (!alphaPrev.allFinite())
    throw sail::InputError("VaneAllocator: previous angles not finite");
  m.setProblem(s_K, f_c);
  m.evaluations = 0;
  m.cands.clear();
  m.runLocalWithMirror(alphaPrev[0], alphaPrev[1], m.cands);
  if (std::abs(std::abs(alphaPrev[0]) - kHalfPi) < kEdgeTol)
    m.runLocalWithMirror(-alphaPrev[0], -alphaPrev[1], m.cands);
  bool fallback = false;
  double Jlocal = HUGE_VAL;
  for (const auto& c : m.cands) Jlocal = std::min(Jlocal, c.J);
  // A met demand (cost at round-off level) cannot be improved on; other basins then hold
  // only equivalent solutions, and the warm one is the nearest.
  if (Jlocal > kMetCost) {
    m.evalGrid();
    fallback = m.runFallback(m.cands, false);
    fallback = m.runPlateauEscape(m.cands) || fallback;
  }
  const Impl::Candidate c =
      Impl::choose(m.cands, alphaPrev[0], alphaPrev[1], m.opt.nearEqualTolerance, m.opt.switchHysteresis);
  return m.finish(c, f_c, fallback);
}

VaneSolution VaneAllocator::solveCold(const Eigen::Vector3d& s_K, const Eigen::Vector2d& f_c) {
  Impl& m = *impl_;
  m.setProblem(s_K, f_c);
  m.evaluations = 0;
  m.cands.clear();
  m.evalGrid();
  m.runFallback(m.cands, true);
  m.runPlateauEscape(m.cands);
  const Impl::Candidate c = Impl::choose(m.cands, 0.0, 0.0, m.opt.nearEqualTolerance);
  return m.finish(c, f_c, true);
}

// ----------------------------------------------------------------------------------------

Allocator::Allocator(const VaneAllocationOptions& options) : options_(options), vane_(options) {}

AllocationResult Allocator::allocate(const Eigen::Vector3d& s_B,
                                     const Eigen::Matrix<double, 8, 1>& zCommanded,
                                     const Eigen::Matrix<double, 8, 1>& alphaPrev, double dt) {
  if (!(dt >= 0) || !std::isfinite(dt))
    throw sail::InputError("Allocator::allocate: dt = " + sail::formatNumber(dt) +
                           " s, must be >= 0");
  AllocationResult r;
  r.zCommanded = zCommanded;
  const double lagGain =
      options_.lagTimeConstant > 0 ? 1.0 - std::exp(-dt / options_.lagTimeConstant) : 1.0;
  for (int i = 0; i < kNumVanes; ++i) {
    const Eigen::Vector3d s_K = calcR_BK(i + 1).transpose() * s_B;
    const Eigen::Vector2d fc = zCommanded.segment<2>(2 * i);
    const Eigen::Vector2d prev = alphaPrev.segment<2>(2 * i);
    VaneSolution sol = vane_.solve(s_K, fc, prev);
    Eigen::Vector2d a = sol.alpha;
    if (options_.lagTimeConstant > 0 || options_.slewRateLimit > 0) {
      a = prev + lagGain * (a - prev);
      if (options_.slewRateLimit > 0) {
        const double maxStep = options_.slewRateLimit * dt;
        for (int k = 0; k < 2; ++k) a[k] = prev[k] + std::clamp(a[k] - prev[k], -maxStep, maxStep);
      }
      sol.f_K =
          calcIdealVaneForce_K(s_K.normalized(), a[0], a[1], options_.pressure, options_.vaneArea);
      sol.lateral = sol.f_K.tail<2>();
      sol.residual = fc - sol.lateral;
      sol.cost = options_.w1 * sol.residual[0] * sol.residual[0] +
                 options_.w2 * sol.residual[1] * sol.residual[1];
    }
    r.alpha.segment<2>(2 * i) = a;
    r.zAchieved.segment<2>(2 * i) = sol.lateral;
    r.residual.segment<2>(2 * i) = sol.residual;
    r.f_K.segment<3>(3 * i) = sol.f_K;
    r.cost += sol.cost;
    r.evaluations += sol.evaluations;
    r.fallbacks += sol.usedFallback ? 1 : 0;
  }
  return r;
}

}  // namespace sail
