#include "sail/controllers/vane_allocation.h"

#include <Eigen/Geometry>
#include <Eigen/QR>
#include <algorithm>
#include <array>
#include <cmath>
#include <nlopt.hpp>
#include <stdexcept>
#include <vector>

#include "sail/common/errors.h"
#include "sail/controllers/control.h"
#include "sail/geometry/frames.h"
#include "sail/geometry/optics.h"

namespace sail {

namespace {

constexpr double kHalfPi = kPi / 2;
// A local result this close to alpha1 = +-pi/2 counts as "on the seam".
constexpr double kEdgeTol = 1e-7;
// Normalised cost below which a demand counts as met: (1e-10 of the largest force)^2.
constexpr double kMetCost = 1e-20;
// Closed form: iterations of its 1-D and 2-D solvers, and the largest certified excess over
// the global minimum of the cost accepted [normalised, units of (2 P A_v)^2].
constexpr int kClosedFormIterations = 40;
constexpr double kCertifiedGap = 1e-13;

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

// ---- closed form (docs/theory.md section 7, "Closed-form allocation") ---------------------
// In units of F = 2 P A_v the reachable forces of one vane are f = -(s.n)|s.n| n over unit n;
// with the sign of n free (n and -n give the same force) this is f = -cos^2(t) n with
// t = angle(n, s) in [0, pi/2]: the surface r = cos^2 t about -s, which bounds a convex solid
// (r = cos^2 t is a convex polar curve: r^2 + 2 r'^2 - r r'' = 3 cos^2 t (2 - cos^2 t) >= 0).
// Its projection R on the lateral (f2, f3) plane is therefore convex, and the Eq. 4 cost is a
// convex quadratic of the lateral force p: every local minimum over R is global, and a point
// p* of R is optimal to within 2 delta, delta = h_R(e) - e.p*, e = W (f_c - p*) (the cost's
// descent direction), h_R(v) = max_{p in R} v.p (support function): J(p) >= J(p*) - 2 delta
// for all p in R. h_R has a closed form (supportPoint), so the certificate is exact.

// Support point of R in the lateral direction (u2, u3): the n maximising v.f, v = (0, u2, u3).
// With a = v.s, b = |v - a s|, the maximiser lies in the plane of s and v, n = cos t s +
// sin t w (w the unit vector of -(v - a s)), and maximises cos^2 t (b sin t - a cos t):
// tan t = (3a + sqrt(9a^2 + 8b^2)) / (4b), written without cancellation for either sign of a.
struct SupportPoint {
  Eigen::Vector3d n;  ///< normal (s.n >= 0)
  Eigen::Vector3d f;  ///< force in units of F
};

SupportPoint supportPoint(const Eigen::Vector3d& s, double u2, double u3) {
  const Eigen::Vector3d v(0.0, u2, u3);
  const double a = v.dot(s);
  Eigen::Vector3d w = a * s - v;  // -(v - a s)
  const double b = w.norm();
  const double r = std::sqrt(9.0 * a * a + 8.0 * b * b);
  double ct, st;  // (cos t, sin t), up to a common positive factor
  if (a >= 0) {
    ct = 4.0 * b;
    st = 3.0 * a + r;
  } else {
    ct = r - 3.0 * a;
    st = 2.0 * b;
  }
  const double len = std::sqrt(ct * ct + st * st);  // O(1) values: no overflow
  ct /= len;
  st /= len;
  if (b > 0) {
    w /= b;
  } else {  // v along s: any w perpendicular to s (the force is 0 or -s either way)
    w = s.unitOrthogonal();
  }
  SupportPoint sp;
  sp.n = ct * s + st * w;
  sp.f = -(ct * ct) * sp.n;
  return sp;
}

// The Eq. 4 residual in units of F, weighted: e = W (f_c - p).
inline Eigen::Vector2d weightedError(double w1, double w2, double fc2, double fc3, double p2,
                                     double p3) {
  return {w1 * (fc2 - p2), w2 * (fc3 - p3)};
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
    if (!f_c.allFinite()) throw sail::InputError("VaneAllocator: commanded force is not finite");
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

  // ---- closed form (see the comment above supportPoint) -------------------------------------

  // Lateral force (f2, f3) [F] at the angles, and its Jacobian d(f2, f3)/d(alpha1, alpha2).
  Eigen::Vector2d lateralAt(double a1, double a2, Eigen::Matrix2d* jac) const {
    const double s1 = std::sin(a1), c1 = std::cos(a1), s2 = std::sin(a2), c2 = std::cos(a2);
    const double n2 = -s1 * c2, n3 = c1 * c2;
    const double c = s[0] * s2 + s[1] * n2 + s[2] * n3;
    const double g = c * std::abs(c);
    if (jac) {
      const double dn2_1 = -c1 * c2, dn3_1 = -s1 * c2;
      const double dn1_2 = c2, dn2_2 = s1 * s2, dn3_2 = -c1 * s2;
      const double dc1 = s[1] * dn2_1 + s[2] * dn3_1;
      const double dc2 = s[0] * dn1_2 + s[1] * dn2_2 + s[2] * dn3_2;
      const double two_ac = 2.0 * std::abs(c);
      (*jac) << -(two_ac * dc1 * n2 + g * dn2_1), -(two_ac * dc2 * n2 + g * dn2_2),
          -(two_ac * dc1 * n3 + g * dn3_1), -(two_ac * dc2 * n3 + g * dn3_2);
    }
    return {-g * n2, -g * n3};
  }

  double costOf(const Eigen::Vector2d& p) const {
    const double e2 = fc2 - p[0], e3 = fc3 - p[1];
    return opt.w1 * e2 * e2 + opt.w2 * e3 * e3;
  }

  // 2 delta of the certificate: the cost at the reachable lateral force p exceeds the global
  // minimum by at most this [normalised].
  double optimalityGap(const Eigen::Vector2d& p) const {
    const Eigen::Vector2d e = weightedError(opt.w1, opt.w2, fc2, fc3, p[0], p[1]);
    const double ne = e.norm();
    if (ne == 0) return 0;
    const SupportPoint sp = supportPoint(s, e[0] / ne, e[1] / ne);
    return 2.0 * (e.dot(sp.f.tail<2>()) - e.dot(p));
  }

  // r(psi) = u x W (f_c - p(u)) and lambda = u . W (f_c - p(u)) at the support point p(u) of
  // the direction u = (cos psi, sin psi); e = W (f_c - p(u)).
  double saturationResidual(double psi, SupportPoint& sp, double& lambda, Eigen::Vector2d& e) {
    const double u2 = std::cos(psi), u3 = std::sin(psi);
    sp = supportPoint(s, u2, u3);
    ++evaluations;
    e = weightedError(opt.w1, opt.w2, fc2, fc3, sp.f[1], sp.f[2]);
    lambda = u2 * e[0] + u3 * e[1];
    return u2 * e[1] - u3 * e[0];
  }

  // Saturated demand: the direction u (angle psi) at which W (f_c - p(u)) points along +u, a
  // root of r(psi) where r decreases. Bracketed from the direction of the error at the
  // previous force p0 (steps doubling away from it, downhill in r), then the Illinois variant
  // of regula falsi. True if it converged with lambda > 0 (the demand beyond R); \p out is
  // then the support point.
  bool solveSaturated(const Eigen::Vector2d& p0, SupportPoint& out) {
    Eigen::Vector2d e = weightedError(opt.w1, opt.w2, fc2, fc3, p0[0], p0[1]);
    double a = std::atan2(e[1], e[0]), lambda = 0;
    double ra = saturationResidual(a, out, lambda, e);
    if (ra == 0) return lambda > 0;
    // First step: the angle between u and the error there (small near the answer).
    double h = std::atan2(std::abs(ra), lambda);
    h = std::clamp(h, 1e-8, 0.5);
    const double dir = ra > 0 ? 1.0 : -1.0;
    double b = a, rb = ra, travel = 0;
    for (;;) {  // bracket: r changes sign between a and b
      b = a + dir * h;
      rb = saturationResidual(b, out, lambda, e);
      travel += h;
      if (rb == 0 || (rb > 0) != (ra > 0)) break;
      if (travel > 2.0 * kPi) return false;
      a = b;
      ra = rb;
      h *= 2.0;
    }
    for (int it = 0; it < kClosedFormIterations && rb != 0 && std::abs(b - a) > 1e-12; ++it) {
      const double c = b - rb * (b - a) / (rb - ra);
      const double rc = saturationResidual(c, out, lambda, e);
      if ((rc > 0) != (rb > 0)) {
        a = b;
        ra = rb;
      } else {
        ra *= 0.5;  // Illinois: the retained end's value halved
      }
      const double moved = std::abs(c - b);
      b = c;
      rb = rc;
      if (moved < 1e-12) break;
    }
    return lambda > 0;
  }

  // Met demand: Newton's method on (f2, f3)(alpha) = f_c from the previous angles, crossing
  // the seam through the symmetries n(a1, a2 -+ pi) = -n and n(a1 -+ pi, -a2) = -n (same
  // force). True if the cost reached round-off level.
  bool solveMet(double a1, double a2, Candidate& out) {
    double Jbest = HUGE_VAL;
    int extra = 0;
    for (int it = 0; it < kClosedFormIterations && extra < 2; ++it) {
      Eigen::Matrix2d jac;
      const Eigen::Vector2d r = lateralAt(a1, a2, &jac) - Eigen::Vector2d(fc2, fc3);
      ++evaluations;
      const double J = opt.w1 * r[0] * r[0] + opt.w2 * r[1] * r[1];
      if (J < Jbest) {
        Jbest = J;
        out = {a1, a2, J};
      }
      if (Jbest <= kMetCost) ++extra;  // two more steps to round-off, keeping the best
      const double det = jac.determinant();
      if (!(std::abs(det) > 1e-14)) break;
      Eigen::Vector2d d(-(jac(1, 1) * r[0] - jac(0, 1) * r[1]) / det,
                        -(-jac(1, 0) * r[0] + jac(0, 0) * r[1]) / det);
      if (d.norm() > 0.5) d *= 0.5 / d.norm();
      a1 += d[0];
      a2 += d[1];
      if (a2 > kHalfPi)
        a2 -= kPi;
      else if (a2 < -kHalfPi)
        a2 += kPi;
      if (a1 > kHalfPi || a1 < -kHalfPi) {
        a1 += a1 > 0 ? -kPi : kPi;
        a2 = -a2;
      }
    }
    return Jbest <= kMetCost;
  }

  // The box angles of normal n (either sign); on the seam (n3 = 0) the representation nearer
  // the previous angles.
  static Candidate anglesOf(Eigen::Vector3d n, const Eigen::Vector2d& prev) {
    if (n[2] < 0) n = -n;
    Eigen::Vector2d a = calcVaneAngles_K(n);
    a[0] = std::clamp(a[0], -kHalfPi, kHalfPi);
    if (n[2] < 1e-14) {
      const Eigen::Vector2d m(-a[0], -a[1]);
      if ((m - prev).squaredNorm() < (a - prev).squaredNorm()) a = m;
    }
    return {a[0], a[1], 0.0};
  }

  // The closed-form allocation: the held angles if they meet the demand, else the certified
  // saturated optimum, else a met demand by Newton; false if none applies (then NLopt).
  bool solveClosedForm(const Eigen::Vector2d& prev, Candidate& out) {
    const Eigen::Vector2d p0 = lateralAt(prev[0], prev[1], nullptr);
    ++evaluations;
    const double J0 = costOf(p0);
    if (J0 <= kMetCost) {
      out = {prev[0], prev[1], J0};
      return true;
    }
    SupportPoint sp;
    if (solveSaturated(p0, sp) && optimalityGap(sp.f.tail<2>()) <= kCertifiedGap) {
      out = anglesOf(sp.n, prev);
      out.J = costOf(lateralAt(out.a1, out.a2, nullptr));
      return true;
    }
    return solveMet(prev[0], prev[1], out);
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
  if (!alphaPrev.allFinite()) throw sail::InputError("VaneAllocator: previous angles not finite");
  m.setProblem(s_K, f_c);
  m.evaluations = 0;
  if (m.opt.closedForm && m.opt.switchHysteresis == 0) {
    Impl::Candidate c{};
    const Eigen::Vector2d prev(std::clamp(alphaPrev[0], -kHalfPi, kHalfPi),
                               std::clamp(alphaPrev[1], -kHalfPi, kHalfPi));
    if (m.solveClosedForm(prev, c)) {
      VaneSolution sol = m.finish(c, f_c, false);
      sol.closedForm = true;
      return sol;
    }
  }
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
  const Impl::Candidate c = Impl::choose(m.cands, alphaPrev[0], alphaPrev[1],
                                         m.opt.nearEqualTolerance, m.opt.switchHysteresis);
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

namespace {

// Eq. 4 cost [N^2] of a vane at the angles (the ideal reflector of the allocation).
double vaneCost(const VaneAllocationOptions& o, const Eigen::Vector3d& s_K,
                const Eigen::Vector2d& f_c, double a1, double a2) {
  const Eigen::Vector3d f = calcIdealVaneForce_K(s_K, a1, a2, o.pressure, o.vaneArea);
  const double e2 = f_c[0] - f[1], e3 = f_c[1] - f[2];
  return o.w1 * e2 * e2 + o.w2 * e3 * e3;
}

VaneSolution solutionAt(const VaneAllocationOptions& o, const Eigen::Vector3d& s_K,
                        const Eigen::Vector2d& f_c, const Eigen::Vector2d& a, bool lost) {
  VaneSolution sol;
  sol.alpha = a;
  sol.f_K = lost ? Eigen::Vector3d::Zero()
                 : calcIdealVaneForce_K(s_K, a[0], a[1], o.pressure, o.vaneArea);
  sol.lateral = sol.f_K.tail<2>();
  sol.residual = f_c - sol.lateral;
  sol.cost = o.w1 * sol.residual[0] * sol.residual[0] + o.w2 * sol.residual[1] * sol.residual[1];
  return sol;
}

}  // namespace

Eigen::Matrix<double, 8, 1> reallocateTorque(const Matrix3x8& B_Theta,
                                             const Eigen::Matrix<double, 8, 1>& zCommanded,
                                             const Eigen::Matrix<double, 8, 1>& zFaulty,
                                             const VaneHealthSet& health) {
  if (allHealthy(health)) return zCommanded;
  Eigen::Matrix<double, 8, 1> z = zCommanded;
  Matrix3x8 B_H = B_Theta;
  for (int i = 0; i < kNumVanes; ++i) {
    if (health[static_cast<size_t>(i)] == VaneHealth::Healthy) continue;
    z.segment<2>(2 * i) = zFaulty.segment<2>(2 * i);
    B_H.col(2 * i).setZero();
    B_H.col(2 * i + 1).setZero();
  }
  const Eigen::Vector3d deficit = B_Theta * (zCommanded - z);
  // Minimum-norm least-squares correction over the healthy columns (the zeroed ones get 0).
  const Eigen::Matrix<double, 8, 1> d = B_H.completeOrthogonalDecomposition().solve(deficit);
  return z + d;
}

VaneSolution solveOneAxis(const VaneAllocationOptions& o, const Eigen::Vector3d& s_K,
                          const Eigen::Vector2d& f_c, const Eigen::Vector2d& alphaPrev,
                          int frozenAxis) {
  const int free = 1 - frozenAxis;
  const Eigen::Vector3d s = s_K.normalized();
  Eigen::Vector2d a = alphaPrev;
  auto J = [&](double x) {
    a[free] = x;
    return vaneCost(o, s, f_c, a[0], a[1]);
  };
  constexpr int kGrid = 181;  // 1 degree
  const double step = kPi / (kGrid - 1);
  std::array<double, kGrid> g{};
  for (int k = 0; k < kGrid; ++k) g[static_cast<size_t>(k)] = J(-kPi / 2 + k * step);
  // Discrete local minima of the grid (ends included), best first.
  std::vector<int> minima;
  for (int k = 0; k < kGrid; ++k) {
    const double v = g[static_cast<size_t>(k)];
    if ((k == 0 || v <= g[static_cast<size_t>(k - 1)]) &&
        (k == kGrid - 1 || v <= g[static_cast<size_t>(k + 1)]))
      minima.push_back(k);
  }
  std::sort(minima.begin(), minima.end(),
            [&](int x, int y) { return g[static_cast<size_t>(x)] < g[static_cast<size_t>(y)]; });
  if (minima.size() > 3) minima.resize(3);
  const double scale = std::pow(2.0 * o.pressure * o.vaneArea, 2);
  double bestX = alphaPrev[free], bestJ = HUGE_VAL;
  for (int k : minima) {
    // Golden-section search over the bracket [k - 1, k + 1] (clipped to the box).
    double lo = -kPi / 2 + std::max(0, k - 1) * step,
           hi = -kPi / 2 + std::min(kGrid - 1, k + 1) * step;
    constexpr double kInvPhi = 0.6180339887498949;
    double x1 = hi - kInvPhi * (hi - lo), x2 = lo + kInvPhi * (hi - lo);
    double j1 = J(x1), j2 = J(x2);
    for (int it = 0; it < 60 && hi - lo > 1e-12; ++it) {
      if (j1 < j2) {
        hi = x2, x2 = x1, j2 = j1, x1 = hi - kInvPhi * (hi - lo), j1 = J(x1);
      } else {
        lo = x1, x1 = x2, j1 = j2, x2 = lo + kInvPhi * (hi - lo), j2 = J(x2);
      }
    }
    for (double x : {x1, x2, -kPi / 2 + k * step}) {
      const double v = J(x);
      const bool equal = std::abs(v - bestJ) <= o.nearEqualTolerance * scale;
      if ((v < bestJ && !equal) ||
          (equal && std::abs(x - alphaPrev[free]) < std::abs(bestX - alphaPrev[free]))) {
        bestJ = std::min(bestJ, v);
        bestX = x;
      }
    }
  }
  a[free] = bestX;
  VaneSolution sol = solutionAt(o, s, f_c, a, false);
  sol.evaluations = kGrid;
  return sol;
}

void Allocator::finishVane(int i, const Eigen::Vector3d& s_K, const Eigen::Vector2d& fc,
                           const Eigen::Vector2d& prev, double dt, VaneSolution sol,
                           VaneHealth health, AllocationResult& r) const {
  const double lagGain =
      options_.lagTimeConstant > 0 ? 1.0 - std::exp(-dt / options_.lagTimeConstant) : 1.0;
  Eigen::Vector2d a = sol.alpha;
  if (options_.lagTimeConstant > 0 || options_.slewRateLimit > 0) {
    a = prev + lagGain * (a - prev);
    if (options_.slewRateLimit > 0) {
      const double maxStep = options_.slewRateLimit * dt;
      for (int k = 0; k < 2; ++k) a[k] = prev[k] + std::clamp(a[k] - prev[k], -maxStep, maxStep);
    }
    for (int k = 0; k < 2; ++k)
      if (isAxisFrozen(health, k)) a[k] = prev[k];
    const int ev = sol.evaluations;
    const bool fb = sol.usedFallback, cf = sol.closedForm;
    sol = solutionAt(options_, s_K.normalized(), fc, a, health == VaneHealth::Lost);
    sol.evaluations = ev, sol.usedFallback = fb, sol.closedForm = cf;
  }
  if (health != VaneHealth::Healthy) {  // residual and cost against the allocated demand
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
  r.closedFormVanes += sol.closedForm ? 1 : 0;
}

AllocationResult Allocator::allocate(const Eigen::Vector3d& s_B,
                                     const Eigen::Matrix<double, 8, 1>& zCommanded,
                                     const Eigen::Matrix<double, 8, 1>& alphaPrev, double dt,
                                     const AllocationFaults* faults) {
  if (!(dt >= 0) || !std::isfinite(dt))
    throw sail::InputError("Allocator::allocate: dt = " + sail::formatNumber(dt) +
                           " s, must be >= 0");
  AllocationResult r;
  r.zCommanded = zCommanded;
  r.zAllocated = zCommanded;
  const VaneHealthSet health = faults ? faults->health : allVanesHealthy();
  std::array<Eigen::Vector3d, kNumVanes> s_K;
  for (int i = 0; i < kNumVanes; ++i)
    s_K[static_cast<size_t>(i)] = calcR_BK(i + 1).transpose() * s_B;
  // Faulty vanes first (for the law's own demand), then the healthy ones for the demand moved
  // onto them.
  std::array<VaneSolution, kNumVanes> faulty;
  Eigen::Matrix<double, 8, 1> zFaulty = Eigen::Matrix<double, 8, 1>::Zero();
  for (int i = 0; i < kNumVanes; ++i) {
    const VaneHealth h = health[static_cast<size_t>(i)];
    if (h == VaneHealth::Healthy) continue;
    const Eigen::Vector2d fc = zCommanded.segment<2>(2 * i), prev = alphaPrev.segment<2>(2 * i);
    const Eigen::Vector3d s = s_K[static_cast<size_t>(i)].normalized();
    VaneSolution& sol = faulty[static_cast<size_t>(i)];
    if (h == VaneHealth::Axis1Stuck || h == VaneHealth::Axis2Stuck)
      sol = solveOneAxis(options_, s, fc, prev, h == VaneHealth::Axis1Stuck ? 0 : 1);
    else
      sol = solutionAt(options_, s, fc, prev, h == VaneHealth::Lost);
    zFaulty.segment<2>(2 * i) = sol.lateral;
  }
  if (!allHealthy(health))
    r.zAllocated = reallocateTorque(faults->B_Theta, zCommanded, zFaulty, health);
  for (int i = 0; i < kNumVanes; ++i) {
    const VaneHealth h = health[static_cast<size_t>(i)];
    const Eigen::Vector2d fc = r.zAllocated.segment<2>(2 * i), prev = alphaPrev.segment<2>(2 * i);
    VaneSolution sol = h == VaneHealth::Healthy ? vane_.solve(s_K[static_cast<size_t>(i)], fc, prev)
                                                : faulty[static_cast<size_t>(i)];
    finishVane(i, s_K[static_cast<size_t>(i)], fc, prev, dt, sol, h, r);
  }
  return r;
}

}  // namespace sail
