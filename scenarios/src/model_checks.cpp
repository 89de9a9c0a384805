#include "sail/scenarios/model_checks.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "sail/common/errors.h"
#include "sail/geometry/constants.h"

namespace sail {
namespace {

constexpr double kTwoPi = 2 * kPi;

[[noreturn]] void implausible(const std::string& source, const std::string& dataset,
                              const std::string& what) {
  throw sail::InputError(source + ": implausible model: dataset '" + dataset + "': " + what +
                         " (see docs/reliability.md, \"Runs and outputs\")");
}

// Largest |entry| of the first \p modes columns (or rows, when \p byRow) of \p a.
void checkShape(const Eigen::MatrixXd& a, int modes, bool modesAreRows, double bound,
                const std::string& source, const std::string& dataset) {
  for (int k = 0; k < modes; ++k) {
    const double v = modesAreRows ? (a.rows() > k ? a.row(k).cwiseAbs().maxCoeff() : 0.0)
                                  : (a.cols() > k ? a.col(k).cwiseAbs().maxCoeff() : 0.0);
    if (v > bound) {
      std::ostringstream m;
      m << "mode " << k + 1 << ": largest entry " << v << " kg^-1/2 exceeds " << bound
        << " kg^-1/2 (an effective modal mass below the limit fraction of the total mass)";
      implausible(source, dataset, m.str());
    }
  }
}

}  // namespace

void checkModelPlausibility(const ModalModel& model, int modes, const std::string& source,
                            const PlausibilityLimits& lim) {
  const ModalModelData& d = model.data();
  modes = std::min(modes, model.numModes());
  // Rigid body: trace J = 2 sum m_i r_i^2 <= 2 m r_max^2 (r_max: farthest node or boom tip).
  double rMax = d.p_tip_B.rowwise().norm().maxCoeff();
  if (d.nodes.rows() > 0) rMax = std::max(rMax, d.nodes.rowwise().norm().maxCoeff());
  const double traceBound = 2.0 * d.mass * rMax * rMax * 1.01;
  if (rMax > 0 && d.inertia.trace() > traceBound) {
    std::ostringstream m;
    m << "trace of the inertia " << d.inertia.trace()
      << " kg m^2 exceeds 2 m r_max^2 = " << traceBound / 1.01 << " kg m^2 (m = " << d.mass
      << " kg, r_max = " << rMax << " m)";
    implausible(source, "inertia", m.str());
  }
  for (int k = 0; k < modes; ++k) {
    const double f = d.omega[k] / kTwoPi;
    if (f > lim.maxFrequencyHz) {
      std::ostringstream m;
      m << "mode " << k + 1 << ": omega = " << d.omega[k] << " rad/s (f = " << f
        << " Hz) exceeds the limit " << lim.maxFrequencyHz << " Hz";
      implausible(source, "omega", m.str());
    }
    const double z = d.zeta.size() > k ? d.zeta[k] : 0.0;
    if (!(z >= 0.0 && z <= lim.maxDampingRatio)) {
      std::ostringstream m;
      m << "mode " << k + 1 << ": damping ratio " << z << " is outside [0, " << lim.maxDampingRatio
        << "]";
      implausible(source, "zeta", m.str());
    }
  }
  const double shapeBound = 1.0 / std::sqrt(lim.minEffectiveMassFraction * d.mass);
  checkShape(d.B_hat, modes, true, shapeBound, source, "B_hat");
  checkShape(d.S_U, modes, false, shapeBound, source, "S_U");
  checkShape(d.S_b1_tip, modes, false, shapeBound, source, "S_b1_tip");
  checkShape(d.S_s1, modes, false, shapeBound, source, "S_s1");
  checkShape(d.Phi_nodes, modes, false, shapeBound, source, "Phi_nodes");
  // Membrane load per Pa: |Q_hat| <= area * |phi|max.
  checkShape(d.Q_hat, modes, true, shapeBound * std::max(d.area, 1e-300), source, "Q_hat");
}

}  // namespace sail
