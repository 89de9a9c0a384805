#include "sail/simbody_sail/flexible_sail.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "sail/common/errors.h"
#include "sail/simbody_sail/colormap.h"

namespace sail {

namespace {

using SimTK::Stage;

SimTK::Vec3 toVec3(const Eigen::Vector3d& v) { return {v[0], v[1], v[2]}; }
Eigen::Vector3d toEigen(const SimTK::Vec3& v) { return {v[0], v[1], v[2]}; }

Eigen::Matrix3d toEigen(const SimTK::Rotation& R) {
  Eigen::Matrix3d M;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) M(i, j) = R[i][j];
  return M;
}

/// Loads that follow from the attitude, the time and the vane angles (not from eta): computed
/// once per State change and shared by calcForce, the Z derivatives and the outputs.
struct SailLoads {
  double pressure = 0;   ///< [Pa]
  Eigen::Vector3d s_B;   ///< Sun unit vector in B
  Eigen::Vector3d t_B;   ///< [N/m^2] membrane traction in B (zero if membraneSrp is off)
  VaneForces f_K;        ///< [N] vane forces in K_i components (zero if vaneForces is off)
  Eigen::Vector3d F_B;   ///< [N] net force on the body, in B
  Eigen::Vector3d M_B;   ///< [N m] torque about the CM, in B
  Eigen::VectorXd Qeta;  ///< modal generalized force Q_hat t + B_hat f
};

using Vec8 = SimTK::Vec<8>;
using VaneNormals = std::array<Eigen::Vector3d, kNumVanes>;

std::string fmt(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

}  // namespace

// =================================================================================================
// Implementation
// =================================================================================================

class FlexibleSail::Impl final : public SimTK::Force::Custom::Implementation {
 public:
  Impl(SimTK::GeneralForceSubsystem& forces, const SimTK::MobilizedBody& body,
       const ModalModel& model, const FlexibleSailOptions& options)
      : sub_(subsystemIndexOf(forces)),
        body_(body),
        model_(selectModes(model, options.numModes)),
        options_(options),
        hasOffset_(options.cmOffset_B.squaredNorm() > 0 || options.cpNormalOffset != 0) {
    validate(model);
    if (!options_.vaneOptics) options_.vaneOptics = std::make_shared<IdealReflector>();
    if (!options_.membraneOptics)
      options_.membraneOptics = std::make_shared<LinearNormalPressure>();
    options_.numModes = model_.numModes();

    const ModalModelData& d = model_.data();
    n_ = model_.numModes();
    omega2_ = d.omega.array().square().matrix();
    twoZetaOmega_ = d.zeta.size() == n_ ? Eigen::VectorXd(2.0 * d.zeta.array() * d.omega.array())
                                        : Eigen::VectorXd::Zero(n_);
    J_ = d.inertia;
    BUl_ = model_.lateralBU();
    BThetal_ = model_.lateralBTheta();
    // Contiguous blocks for the per-realization and per-output products (one matrix-vector
    // product each instead of several, no temporaries).
    loadColumns_.resize(n_, 3 + kNumVaneForces);
    outputRows_.resize(kOutputRows, n_);
    if (n_ > 0) {
      loadColumns_ << d.Q_hat, d.B_hat;
      outputRows_ << d.S_U, d.S_Theta, d.S_b1_tip, d.S_s1, model_.lateralBhat().transpose();
    }
    for (int i = 0; i < kNumVanes; ++i) {
      R_BK_[i] = calcR_BK(i + 1);
      p_tip_B_[i] = d.p_tip_B.row(i).transpose();
    }
    // Mesh node at each boom tip (for the deformed vane positions in the decorations).
    const double tol = 1e-6 * std::max(1.0, d.boom_length);
    for (int i = 0; i < kNumVanes; ++i) {
      tipNode_[i] = -1;
      double best = tol;
      for (int k = 0; k < model_.numNodes(); ++k) {
        const double dist = (d.nodes.row(k).transpose() - p_tip_B_[i]).norm();
        if (dist <= best) {
          best = dist;
          tipNode_[i] = k;
        }
      }
    }
  }

  // ---- Simbody hooks ---------------------------------------------------------------------------

  void realizeTopology(SimTK::State& s) const override {
    z0_ = s.allocateZ(sub_, SimTK::Vector(2 * n_, 0.0));
    alphaIx_ = s.allocateDiscreteVariable(sub_, Stage::Dynamics, new SimTK::Value<Vec8>(Vec8(0)));
    // Only outputs read the commanded forces: changing them invalidates nothing physical.
    zCmdIx_ = s.allocateDiscreteVariable(sub_, Stage::Report, new SimTK::Value<Vec8>(Vec8(0)));
    // Vane health (vane_health.h: 0 healthy ... 4 lost), one number per vane: a lost vane
    // changes the loads, so it invalidates Stage::Dynamics like the angles.
    healthIx_ = s.allocateDiscreteVariable(sub_, Stage::Dynamics,
                                           new SimTK::Value<SimTK::Vector>(SimTK::Vector(4, 0.0)));
    // The loads depend on time and attitude (Stage::Position) and on the vane angles, which
    // invalidate only Stage::Dynamics: a plain Position-stage entry would survive an angle change.
    SailLoads init;
    init.Qeta = Eigen::VectorXd::Zero(n_);
    init.f_K.setZero();
    loadsIx_ = s.allocateCacheEntryWithPrerequisites(
        sub_, Stage::Position, Stage::Infinity, false, false, false,
        {SimTK::DiscreteVarKey(sub_, alphaIx_), SimTK::DiscreteVarKey(sub_, healthIx_)}, {},
        new SimTK::Value<SailLoads>(init));
    // The vane normals depend on the angles alone: computed once per update (not at every
    // realization of the interval, nor again for the vane-rate statistics).
    normalsIx_ = s.allocateCacheEntryWithPrerequisites(
        sub_, Stage::Instance, Stage::Infinity, false, false, false,
        {SimTK::DiscreteVarKey(sub_, alphaIx_)}, {}, new SimTK::Value<VaneNormals>(VaneNormals{}));
  }

  void calcForce(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>& bodyForces,
                 SimTK::Vector_<SimTK::Vec3>&, SimTK::Vector&) const override {
    const SailLoads& L = getLoads(s);
    const SimTK::Rotation& R_IB = body_.getBodyRotation(s);
    SimTK::Vec3 M_I = R_IB * toVec3(L.M_B);
    const SimTK::Vec3 F_I = R_IB * toVec3(L.F_B);
    if (options_.paperLinear) {
      // Simbody's rigid equations contain -w x (J w); adding +w x (J w) leaves the paper's
      // linear J w' = T (docs/theory.md section 7).
      const Eigen::Vector3d w_B = toEigen(~R_IB * body_.getBodyAngularVelocity(s));
      M_I += R_IB * toVec3(w_B.cross(J_ * w_B));
    }
    bodyForces[body_.getMobilizedBodyIndex()] += SimTK::SpatialVec(M_I, F_I);
  }

  SimTK::Real calcPotentialEnergy(const SimTK::State& s) const override {
    const auto eta = mapEta(s);
    return 0.5 * eta.dot(omega2_.cwiseProduct(eta));
  }

  // calcForce has run for this State when this is called (GeneralForceSubsystem calls the
  // realizeDynamics hooks after all calcForce calls), and ZDot is a Dynamics-stage quantity.
  void realizeDynamics(const SimTK::State& s) const override {
    const SailLoads& L = getLoads(s);
    if (n_ == 0) return;  // rigid body only: no modal states
    const SimTK::Vector& z = s.getZ(sub_);
    SimTK::Vector& zdot = s.updZDot(sub_);
    const Eigen::Map<const Eigen::VectorXd> eta(&z[z0_], n_), etaDot(&z[z0_] + n_, n_);
    Eigen::Map<Eigen::VectorXd> dEta(&zdot[z0_], n_), dEtaDot(&zdot[z0_] + n_, n_);
    dEta = etaDot;
    dEtaDot = L.Qeta - omega2_.cwiseProduct(eta) - twoZetaOmega_.cwiseProduct(etaDot);
  }

  void calcDecorativeGeometryAndAppend(
      const SimTK::State& s, Stage stage,
      SimTK::Array_<SimTK::DecorativeGeometry>& geom) const override;

  // ---- helpers used by the handle -------------------------------------------------------------

  const ModalModel& model() const { return model_; }
  const FlexibleSailOptions& options() const { return options_; }
  const SimTK::MobilizedBody& body() const { return body_; }
  int numModes() const { return n_; }

  Eigen::Map<const Eigen::VectorXd> mapEta(const SimTK::State& s) const {
    if (n_ == 0) return Eigen::Map<const Eigen::VectorXd>(nullptr, 0);
    return Eigen::Map<const Eigen::VectorXd>(&s.getZ(sub_)[z0_], n_);
  }
  Eigen::Map<const Eigen::VectorXd> mapEtaDot(const SimTK::State& s) const {
    if (n_ == 0) return Eigen::Map<const Eigen::VectorXd>(nullptr, 0);
    return Eigen::Map<const Eigen::VectorXd>(&s.getZ(sub_)[z0_] + n_, n_);
  }
  void setEta(SimTK::State& s, const Eigen::VectorXd& v, bool rates) const {
    if (v.size() != n_)
      throw sail::InputError(std::string("FlexibleSail::") + (rates ? "setEtaDot" : "setEta") +
                             ": expected " + std::to_string(n_) + " values, got " +
                             std::to_string(v.size()));
    if (!v.allFinite())
      throw sail::InputError(std::string("FlexibleSail::") + (rates ? "setEtaDot" : "setEta") +
                             ": non-finite value");
    if (n_ == 0) return;
    SimTK::Vector& z = s.updZ(sub_);
    Eigen::Map<Eigen::VectorXd> stored(&z[z0_] + (rates ? n_ : 0), n_);
    stored = v;
  }

  VaneAngles getAngles(const SimTK::State& s) const {
    const Vec8& a =
        static_cast<const SimTK::Value<Vec8>&>(s.getDiscreteVariable(sub_, alphaIx_)).get();
    return Eigen::Map<const VaneAngles>(&a[0]);
  }
  void setAngles(SimTK::State& s, const VaneAngles& alpha) const {
    const double kLimit = kPi / 2;
    for (int k = 0; k < 8; ++k) {
      if (!(std::abs(alpha[k]) <= kLimit)) {
        std::ostringstream msg;
        msg << "FlexibleSail::setVaneAngles: alpha" << (k % 2 + 1) << " of vane " << (k / 2 + 1)
            << " = " << fmt(alpha[k]) << " rad is outside the valid range [-pi/2, pi/2] rad";
        throw sail::InputError(msg.str());
      }
    }
    const VaneHealthSet health = getHealth(s);
    Vec8& a = static_cast<SimTK::Value<Vec8>&>(s.updDiscreteVariable(sub_, alphaIx_)).upd();
    // A frozen axis of a stuck vane keeps its angle whatever is commanded (vane_health.h).
    for (int k = 0; k < 8; ++k)
      if (!isAxisFrozen(health[static_cast<size_t>(k / 2)], k % 2)) a[k] = alpha[k];
  }
  VaneHealthSet getHealth(const SimTK::State& s) const {
    const SimTK::Vector& h =
        static_cast<const SimTK::Value<SimTK::Vector>&>(s.getDiscreteVariable(sub_, healthIx_))
            .get();
    VaneHealthSet out = allVanesHealthy();
    for (int i = 0; i < kNumVanes; ++i) out[static_cast<size_t>(i)] = static_cast<VaneHealth>(h[i]);
    return out;
  }
  void setHealth(SimTK::State& s, const VaneHealthSet& health) const {
    SimTK::Vector& h =
        static_cast<SimTK::Value<SimTK::Vector>&>(s.updDiscreteVariable(sub_, healthIx_)).upd();
    for (int i = 0; i < kNumVanes; ++i) {
      const int v = static_cast<int>(health[static_cast<size_t>(i)]);
      if (v < 0 || v > static_cast<int>(VaneHealth::Lost))
        throw sail::InputError("FlexibleSail::setVaneHealth: vane " + std::to_string(i + 1) +
                               ": health " + std::to_string(v) + " is outside [0, 4]");
      h[i] = v;
    }
  }
  LateralForces getCommanded(const SimTK::State& s) const {
    const Vec8& z =
        static_cast<const SimTK::Value<Vec8>&>(s.getDiscreteVariable(sub_, zCmdIx_)).get();
    return Eigen::Map<const LateralForces>(&z[0]);
  }
  void setCommanded(SimTK::State& s, const LateralForces& zc) const {
    if (!zc.allFinite())
      throw sail::InputError("FlexibleSail::setCommandedForces: non-finite force");
    Vec8& z = static_cast<SimTK::Value<Vec8>&>(s.updDiscreteVariable(sub_, zCmdIx_)).upd();
    Eigen::Map<LateralForces> stored(&z[0]);
    stored = zc;
  }

  /// Loads of the current State (lazy cache entry, computed at most once per change of time,
  /// attitude or vane angles). Needs Stage::Position.
  const SailLoads& getLoads(const SimTK::State& s) const {
    if (!s.isCacheValueRealized(sub_, loadsIx_)) {
      SailLoads& L = static_cast<SimTK::Value<SailLoads>&>(s.updCacheEntry(sub_, loadsIx_)).upd();
      computeLoads(s, L);
      s.markCacheValueRealized(sub_, loadsIx_);
    }
    return static_cast<const SimTK::Value<SailLoads>&>(s.getCacheEntry(sub_, loadsIx_)).get();
  }

  /// Vane normals at the State's angles (lazy cache entry, computed once per angle change).
  const VaneNormals& getNormals(const SimTK::State& s) const {
    if (!s.isCacheValueRealized(sub_, normalsIx_)) {
      VaneNormals& n =
          static_cast<SimTK::Value<VaneNormals>&>(s.updCacheEntry(sub_, normalsIx_)).upd();
      const VaneAngles alpha = getAngles(s);
      for (int i = 0; i < kNumVanes; ++i) n[i] = calcVaneNormal_K(alpha[2 * i], alpha[2 * i + 1]);
      s.markCacheValueRealized(sub_, normalsIx_);
    }
    return static_cast<const SimTK::Value<VaneNormals>&>(s.getCacheEntry(sub_, normalsIx_)).get();
  }

  /// Sun unit vector in B, as computeLoads computes it.
  Eigen::Vector3d calcSun_B(const SimTK::State& s) const {
    const SimTK::Rotation& R_IB = body_.getBodyRotation(s);
    if (options_.sun.sunAtOrigin)  // heliocentric: the Sun at I's origin
      return toEigen(~R_IB * toVec3(options_.sun.calcSunDirection_I(
                                 s.getTime(), toEigen(body_.getBodyOriginLocation(s)))));
    return toEigen(~R_IB * toVec3(options_.sun.calcSunDirection_I(s.getTime())));
  }

  /// Elastic nodal displacements Phi_nodes eta (3 * nodes) [m].
  Eigen::VectorXd calcNodalDisplacements(const SimTK::State& s) const {
    if (model_.numNodes() == 0) return Eigen::VectorXd();
    return model_->Phi_nodes * mapEta(s);
  }

  Eigen::Vector2d outOfPlaneRange(const Eigen::VectorXd& disp) const {
    if (disp.size() == 0) return Eigen::Vector2d::Zero();
    const auto w = Eigen::Map<const Eigen::VectorXd, 0, Eigen::InnerStride<3>>(disp.data() + 2,
                                                                               disp.size() / 3);
    return {w.minCoeff(), w.maxCoeff()};
  }

 private:
  // Decorations: the deformed node k, drawn with options_.decorationScale.
  SimTK::Vec3 decoratedNode(const Eigen::VectorXd& disp, int k) const;
  void appendMembranes(const Eigen::VectorXd& disp, int bodyId,
                       SimTK::Array_<SimTK::DecorativeGeometry>& geom) const;
  void appendBooms(const Eigen::VectorXd& disp, int bodyId,
                   SimTK::Array_<SimTK::DecorativeGeometry>& geom) const;
  void appendVanes(const SimTK::State& s, const Eigen::VectorXd& disp, int bodyId,
                   SimTK::Array_<SimTK::DecorativeGeometry>& geom) const;

  static SimTK::SubsystemIndex subsystemIndexOf(const SimTK::GeneralForceSubsystem& forces) {
    if (!forces.isInSystem())
      throw sail::InputError(
          "FlexibleSail: the GeneralForceSubsystem must belong to a System (construct it with "
          "GeneralForceSubsystem forces(system)) before the force element is added");
    return forces.getMySubsystemIndex();
  }

  static ModalModel selectModes(const ModalModel& model, int numModes) {
    const int nAll = model.numModes();
    if (numModes == -1 || numModes == nAll) return model;
    if (numModes < 0 || numModes > nAll) {  // 0: rigid body only
      std::ostringstream msg;
      msg << "FlexibleSailOptions::numModes = " << numModes << " is outside the valid range [0, "
          << nAll << "] (or -1 for all modes) of model '" << model.source() << "'";
      throw sail::InputError(msg.str());
    }
    return model.truncated(numModes);
  }

  void validate(const ModalModel& full) const {
    const ModalModelData& d = model_.data();
    const std::string src = "FlexibleSail: model '" + full.source() + "': ";
    if (!options_.cmOffset_B.allFinite() || !std::isfinite(options_.cpNormalOffset))
      throw sail::InputError(
          "FlexibleSailOptions: cmOffset_B and cpNormalOffset must be finite [m]");
    const int n = model_.numModes();
    auto shape = [&](const char* name, Eigen::Index rows, Eigen::Index cols, Eigen::Index er,
                     Eigen::Index ec) {
      if (rows != er || cols != ec) {
        std::ostringstream msg;
        msg << src << "dataset '" << name << "' has shape " << rows << "x" << cols << ", expected "
            << er << "x" << ec;
        throw sail::InputError(msg.str());
      }
    };
    shape("B_hat", d.B_hat.rows(), d.B_hat.cols(), n, kNumVaneForces);
    shape("Q_hat", d.Q_hat.rows(), d.Q_hat.cols(), n, 3);
    shape("S_U", d.S_U.rows(), d.S_U.cols(), 3, n);
    shape("S_Theta", d.S_Theta.rows(), d.S_Theta.cols(), 3, n);
    shape("S_b1_tip", d.S_b1_tip.rows(), d.S_b1_tip.cols(), 3, n);
    shape("S_s1", d.S_s1.rows(), d.S_s1.cols(), 3, n);
    if (model_.numNodes() > 0)
      shape("Phi_nodes", d.Phi_nodes.rows(), d.Phi_nodes.cols(), 3 * model_.numNodes(), n);
    if (d.zeta.size() != 0 && d.zeta.size() != n) shape("zeta", d.zeta.size(), 1, n, 1);
    if (!(d.vane_area >= 0.0) || !std::isfinite(d.vane_area))
      throw sail::InputError(src + "dataset 'vane_area' = " + fmt(d.vane_area) +
                             " m^2 must be finite and >= 0");
    if (!(d.area >= 0.0) || !std::isfinite(d.area))
      throw sail::InputError(src + "dataset 'area' = " + fmt(d.area) +
                             " m^2 must be finite and >= 0");

    // The body must carry the model's rigid mass properties, about its origin (the CM).
    const SimTK::MassProperties mp = body_.getBody().getDefaultRigidBodyMassProperties();
    const double m = mp.getMass();
    if (!(std::abs(m - d.mass) <= 1e-9 * d.mass))
      throw sail::InputError("FlexibleSail: body mass " + fmt(m) +
                             " kg differs from the model's mass " + fmt(d.mass) + " kg ('" +
                             full.source() + "'); make the body with makeSailBody()");
    const SimTK::Vec3 com = mp.getMassCenter();
    if (com.norm() > 1e-9 * std::max(1.0, d.boom_length))
      throw sail::InputError("FlexibleSail: body mass centre (" + fmt(com[0]) + ", " + fmt(com[1]) +
                             ", " + fmt(com[2]) + ") m must be at the body origin (the sail CM)");
    const SimTK::Inertia Jb = mp.calcInertia();  // about the body origin = the CM (checked)
    const SimTK::Vec3 moments = Jb.getMoments(), products = Jb.getProducts();
    const std::array<double, 6> diffs = {
        moments[0] - d.inertia(0, 0),  moments[1] - d.inertia(1, 1),
        moments[2] - d.inertia(2, 2),  products[0] - d.inertia(0, 1),
        products[1] - d.inertia(0, 2), products[2] - d.inertia(1, 2)};
    double maxDiff = 0;
    for (double x : diffs) maxDiff = std::max(maxDiff, std::abs(x));
    if (!(maxDiff <= 1e-9 * d.inertia.trace()))
      throw sail::InputError("FlexibleSail: body inertia differs from the model's inertia by " +
                             fmt(maxDiff) + " kg m^2 ('" + full.source() +
                             "'); make the body with makeSailBody()");

    // Options.
    if (!(options_.decorationScale >= 0.0) || !std::isfinite(options_.decorationScale))
      throw sail::InputError("FlexibleSailOptions::decorationScale = " +
                             fmt(options_.decorationScale) + " must be finite and >= 0");
    if (!(options_.sun.pressure >= 0.0) || !std::isfinite(options_.sun.pressure))
      throw sail::InputError("FlexibleSailOptions::sun.pressure = " + fmt(options_.sun.pressure) +
                             " Pa must be finite and >= 0");
    if (!options_.sun.sunAtOrigin && !options_.sun.s_I_of_t && !(options_.sun.s_I.norm() > 0.0))
      throw sail::InputError("FlexibleSailOptions::sun.s_I must be a nonzero vector");
  }

  void computeLoads(const SimTK::State& s, SailLoads& L) const {
    const ModalModelData& d = model_.data();
    if (options_.sun.sunAtOrigin) {  // heliocentric: the Sun at I's origin, P ~ 1/r^2
      L.pressure = options_.sun.calcPressure(s.getTime(), toEigen(body_.getBodyOriginLocation(s)));
    } else {
      L.pressure = options_.sun.calcPressure(s.getTime());
    }
    L.s_B = calcSun_B(s);
    L.F_B.setZero();
    L.M_B.setZero();
    if (L.Qeta.size() != n_) L.Qeta.resize(n_);

    if (options_.membraneSrp) {
      // Linearisation: the membrane normal is the undeformed B z (docs/theory.md section 6).
      L.t_B = options_.membraneOptics->calcTraction(Eigen::Vector3d::UnitZ(), L.s_B, L.pressure);
      L.F_B += d.area * L.t_B;
      L.M_B += d.area_first_moment.cross(L.t_B);
    } else {
      L.t_B.setZero();
    }

    if (options_.vaneForces) {
      const VaneNormals& normals = getNormals(s);
      const VaneHealthSet health = getHealth(s);
      for (int i = 0; i < kNumVanes; ++i) {
        if (health[static_cast<size_t>(i)] == VaneHealth::Lost) {  // no force, no torque
          L.f_K.segment<3>(3 * i).setZero();
          continue;
        }
        const Eigen::Vector3d& n_K = normals[i];
        const Eigen::Vector3d s_K = R_BK_[i].transpose() * L.s_B;
        const Eigen::Vector3d f_K =
            d.vane_area * options_.vaneOptics->calcTraction(n_K, s_K, L.pressure);
        L.f_K.segment<3>(3 * i) = f_K;
        const Eigen::Vector3d f_B = R_BK_[i] * f_K;
        L.F_B += f_B;
        L.M_B += p_tip_B_[i].cross(f_B);
      }
    } else {
      L.f_K.setZero();
    }
    if (hasOffset_) {
      // The steady offset torque (docs/theory.md section 6): the moment of the net force about
      // the displaced centre of mass, and of the membrane force at its billowed centre of
      // pressure. The mass properties and the modal loads are those of the nominal sail.
      const Eigen::Vector3d F_membrane = d.area * L.t_B;
      L.M_B += (options_.cpNormalOffset * Eigen::Vector3d::UnitZ()).cross(F_membrane) -
               options_.cmOffset_B.cross(L.F_B);
    }
    // Q_hat t + B_hat f as one product over the contiguous [Q_hat, B_hat].
    Eigen::Matrix<double, 3 + kNumVaneForces, 1> loads;
    loads << L.t_B, L.f_K;
    L.Qeta.noalias() = loadColumns_ * loads;
  }

  // The force subsystem by index (the State API takes it), not by reference: the caller's
  // GeneralForceSubsystem handle may go out of scope while its System lives on.
  const SimTK::SubsystemIndex sub_;
  SimTK::MobilizedBody body_;
  ModalModel model_;
  FlexibleSailOptions options_;
  bool hasOffset_ = false;  // a centre-of-mass or billow offset is given
  int n_ = 0;
  Eigen::VectorXd omega2_;        ///< [rad^2/s^2] omega^2
  Eigen::VectorXd twoZetaOmega_;  ///< [rad/s] 2 zeta omega
  Eigen::Matrix3d J_;             ///< [kg m^2] inertia about the CM in B
  Matrix3x8 BUl_, BThetal_;       ///< lateral columns of B_U [-], B_Theta [m]
  /// (N x 15) [Q_hat, B_hat]: the modal force is loadColumns_ (t_B; f_K).
  Eigen::MatrixXd loadColumns_;
  /// (20 x N) [S_U; S_Theta; S_b1_tip; S_s1; lateral B_hat^T]: the outputs' modal rows.
  static constexpr int kOutputRows = 20;
  Eigen::Matrix<double, kOutputRows, Eigen::Dynamic> outputRows_;
  std::array<Eigen::Matrix3d, kNumVanes> R_BK_;
  std::array<Eigen::Vector3d, kNumVanes> p_tip_B_;
  std::array<int, kNumVanes> tipNode_{};

  // Indices into the State, set in realizeTopology (Simbody's pattern for custom elements).
  // The entries are read with static_cast, not Value<T>::downcast (a dynamic_cast on every
  // access, several per realization): this element allocated them with exactly these types.
  mutable SimTK::ZIndex z0_;
  mutable SimTK::DiscreteVariableIndex alphaIx_, zCmdIx_, healthIx_;
  mutable SimTK::CacheEntryIndex loadsIx_, normalsIx_;

  friend class FlexibleSail;
};

// -------------------------------------------------------------------------------------------------
// Decorations (Stage::Position): deformed membranes banded by out-of-plane displacement, booms,
// vanes at their angles and the Sun direction, all in B attached to the sail body.
// -------------------------------------------------------------------------------------------------
SimTK::Vec3 FlexibleSail::Impl::decoratedNode(const Eigen::VectorXd& disp, int k) const {
  const ModalModelData& d = model_.data();
  const double scale = options_.decorationScale;
  return SimTK::Vec3(d.nodes(k, 0) + scale * disp[3 * k], d.nodes(k, 1) + scale * disp[3 * k + 1],
                     d.nodes(k, 2) + scale * disp[3 * k + 2]);
}

// One mesh per displacement colour band, of the triangles whose mean w falls in it.
void FlexibleSail::Impl::appendMembranes(const Eigen::VectorXd& disp, int bodyId,
                                         SimTK::Array_<SimTK::DecorativeGeometry>& geom) const {
  const ModalModelData& d = model_.data();
  const Eigen::Vector2d range = outOfPlaneRange(disp);
  std::vector<std::vector<int>> byBand(kDisplacementColorBands);
  for (int e = 0; e < d.triangles.rows(); ++e) {
    const double w = (disp[3 * d.triangles(e, 0) + 2] + disp[3 * d.triangles(e, 1) + 2] +
                      disp[3 * d.triangles(e, 2) + 2]) /
                     3.0;
    byBand[calcDisplacementBand(w, range[0], range[1])].push_back(e);
  }
  std::vector<int> vertexOf(model_.numNodes(), -1);
  for (int b = 0; b < kDisplacementColorBands; ++b) {
    if (byBand[b].empty()) continue;
    SimTK::PolygonalMesh mesh;
    std::fill(vertexOf.begin(), vertexOf.end(), -1);
    SimTK::Array_<int> face(3);
    for (int e : byBand[b]) {
      for (int c = 0; c < 3; ++c) {
        const int k = d.triangles(e, c);
        if (vertexOf[k] < 0) vertexOf[k] = mesh.addVertex(decoratedNode(disp, k));
        face[c] = vertexOf[k];
      }
      mesh.addFace(face);
    }
    geom.push_back(SimTK::DecorativeMesh(mesh)
                       .setColor(toVec3(calcBandColor(b)))
                       .setBodyId(bodyId)
                       .setIndexOnBody(b));
  }
}

// Booms: the deformed boom elements, or straight hub-to-tip lines for a model without them.
void FlexibleSail::Impl::appendBooms(const Eigen::VectorXd& disp, int bodyId,
                                     SimTK::Array_<SimTK::DecorativeGeometry>& geom) const {
  const ModalModelData& d = model_.data();
  const SimTK::Vec3 boomColor(0.55, 0.55, 0.6);
  if (model_.numNodes() > 0 && d.boom_segments.rows() > 0) {
    for (int e = 0; e < d.boom_segments.rows(); ++e)
      geom.push_back(SimTK::DecorativeLine(decoratedNode(disp, d.boom_segments(e, 0)),
                                           decoratedNode(disp, d.boom_segments(e, 1)))
                         .setLineThickness(3)
                         .setColor(boomColor)
                         .setBodyId(bodyId));
  } else {
    for (int i = 0; i < kNumVanes; ++i)
      geom.push_back(SimTK::DecorativeLine(SimTK::Vec3(0), toVec3(p_tip_B_[i]))
                         .setLineThickness(3)
                         .setColor(boomColor)
                         .setBodyId(bodyId));
  }
}

// Vanes: right isosceles triangles of area A_v, right angle at the (deformed) boom tip, legs
// at +-45 deg from the vane x axis in the vane plane, V = K R1(alpha1) R2(alpha2).
void FlexibleSail::Impl::appendVanes(const SimTK::State& s, const Eigen::VectorXd& disp, int bodyId,
                                     SimTK::Array_<SimTK::DecorativeGeometry>& geom) const {
  const ModalModelData& d = model_.data();
  const double scale = options_.decorationScale;
  const VaneAngles alpha = getAngles(s);
  const double leg = std::sqrt(2.0 * d.vane_area);
  for (int i = 0; i < kNumVanes; ++i) {
    Eigen::Vector3d tip = p_tip_B_[i];
    if (tipNode_[i] >= 0)
      tip += scale * disp.segment<3>(3 * tipNode_[i]);
    else if (i == 0)
      tip += scale * (d.S_b1_tip * mapEta(s));
    const Eigen::Matrix3d R_KV = (Eigen::AngleAxisd(alpha[2 * i], Eigen::Vector3d::UnitX()) *
                                  Eigen::AngleAxisd(alpha[2 * i + 1], Eigen::Vector3d::UnitY()))
                                     .toRotationMatrix();
    const Eigen::Matrix3d R_BV = R_BK_[i] * R_KV;
    const Eigen::Vector3d a = R_BV * Eigen::Vector3d(1, 1, 0).normalized() * leg;
    const Eigen::Vector3d b = R_BV * Eigen::Vector3d(1, -1, 0).normalized() * leg;
    SimTK::PolygonalMesh mesh;
    SimTK::Array_<int> face(3);
    face[0] = mesh.addVertex(toVec3(tip));
    face[1] = mesh.addVertex(toVec3(tip + a));
    face[2] = mesh.addVertex(toVec3(tip + b));
    mesh.addFace(face);
    geom.push_back(SimTK::DecorativeMesh(mesh)
                       .setColor(SimTK::Vec3(0.85, 0.85, 0.9))
                       .setBodyId(bodyId)
                       .setIndexOnBody(kDisplacementColorBands + i));
  }
}

void FlexibleSail::Impl::calcDecorativeGeometryAndAppend(
    const SimTK::State& s, Stage stage, SimTK::Array_<SimTK::DecorativeGeometry>& geom) const {
  if (stage != Stage::Position) return;
  const ModalModelData& d = model_.data();
  const int bodyId = body_.getMobilizedBodyIndex();
  const Eigen::VectorXd disp = calcNodalDisplacements(s);
  if (model_.numNodes() > 0 && d.triangles.rows() > 0) appendMembranes(disp, bodyId, geom);
  appendBooms(disp, bodyId, geom);
  appendVanes(s, disp, bodyId, geom);

  // Sun: an arrow from the CM towards the Sun, half a boom long.
  const double L = d.boom_length > 0 ? d.boom_length : 1.0;
  const Eigen::Vector3d s_B = getLoads(s).s_B;
  geom.push_back(SimTK::DecorativeArrow(SimTK::Vec3(0), toVec3(0.5 * L * s_B), 0.05 * L)
                     .setColor(SimTK::Vec3(1.0, 0.8, 0.0))
                     .setLineThickness(3)
                     .setBodyId(bodyId));
}

// =================================================================================================
// Handle
// =================================================================================================

FlexibleSail::FlexibleSail(SimTK::GeneralForceSubsystem& forces, const SimTK::MobilizedBody& body,
                           const ModalModel& model, const FlexibleSailOptions& options)
    : SimTK::Force::Custom(forces, new Impl(forces, body, model, options)) {}

SimTK::MobilizedBody::Free FlexibleSail::makeSailBody(SimTK::MobilizedBody& parent,
                                                      const ModalModel& model) {
  const Eigen::Matrix3d& J = model->inertia;
  const SimTK::Inertia inertia(J(0, 0), J(1, 1), J(2, 2), J(0, 1), J(0, 2), J(1, 2));
  const SimTK::Body::Rigid body(SimTK::MassProperties(model->mass, SimTK::Vec3(0), inertia));
  return SimTK::MobilizedBody::Free(parent, SimTK::Transform(), body, SimTK::Transform());
}

const FlexibleSail::Impl& FlexibleSail::getImpl() const {
  return static_cast<const Impl&>(getImplementation());
}
FlexibleSail::Impl& FlexibleSail::updImpl() { return static_cast<Impl&>(updImplementation()); }

const ModalModel& FlexibleSail::getModel() const { return getImpl().model(); }
int FlexibleSail::getNumModes() const { return getImpl().numModes(); }
const SimTK::MobilizedBody& FlexibleSail::getBody() const { return getImpl().body(); }
const FlexibleSailOptions& FlexibleSail::getOptions() const { return getImpl().options(); }

Eigen::VectorXd FlexibleSail::getEta(const SimTK::State& s) const { return getImpl().mapEta(s); }
Eigen::Map<const Eigen::VectorXd> FlexibleSail::mapEta(const SimTK::State& s) const {
  return getImpl().mapEta(s);
}
Eigen::Map<const Eigen::VectorXd> FlexibleSail::mapEtaDot(const SimTK::State& s) const {
  return getImpl().mapEtaDot(s);
}
Eigen::VectorXd FlexibleSail::getEtaDot(const SimTK::State& s) const {
  return getImpl().mapEtaDot(s);
}
void FlexibleSail::setEta(SimTK::State& s, const Eigen::VectorXd& eta) const {
  getImpl().setEta(s, eta, false);
}
void FlexibleSail::setEtaDot(SimTK::State& s, const Eigen::VectorXd& etaDot) const {
  getImpl().setEta(s, etaDot, true);
}
VaneHealthSet FlexibleSail::getVaneHealth(const SimTK::State& s) const {
  return getImpl().getHealth(s);
}
void FlexibleSail::setVaneHealth(SimTK::State& s, const VaneHealthSet& health) const {
  getImpl().setHealth(s, health);
}
VaneAngles FlexibleSail::getVaneAngles(const SimTK::State& s) const {
  return getImpl().getAngles(s);
}
void FlexibleSail::setVaneAngles(SimTK::State& s, const VaneAngles& alpha) const {
  getImpl().setAngles(s, alpha);
}
LateralForces FlexibleSail::getCommandedForces(const SimTK::State& s) const {
  return getImpl().getCommanded(s);
}
void FlexibleSail::setCommandedForces(SimTK::State& s, const LateralForces& z) const {
  getImpl().setCommanded(s, z);
}

VaneForces FlexibleSail::getVaneForces(const SimTK::State& s) const {
  return getImpl().getLoads(s).f_K;
}
Eigen::VectorXd FlexibleSail::getModalForces(const SimTK::State& s) const {
  return getImpl().getLoads(s).Qeta;
}
Eigen::Vector3d FlexibleSail::getSunDirection_B(const SimTK::State& s) const {
  return getImpl().getLoads(s).s_B;
}
double FlexibleSail::getSolarPressure(const SimTK::State& s) const {
  return getImpl().getLoads(s).pressure;
}
Eigen::Vector2d FlexibleSail::calcOutOfPlaneRange(const SimTK::State& s) const {
  const Impl& impl = getImpl();
  return impl.outOfPlaneRange(impl.calcNodalDisplacements(s));
}

double FlexibleSail::calcTotalEnergy(const SimTK::State& s) const {
  const Impl& impl = getImpl();
  const ModalModelData& d = impl.model().data();
  const SimTK::MobilizedBody& b = impl.body();
  const Eigen::Vector3d v = toEigen(b.getBodyOriginVelocity(s));
  const Eigen::Vector3d w_B = toEigen(~b.getBodyRotation(s) * b.getBodyAngularVelocity(s));
  const auto etaDot = impl.mapEtaDot(s);
  return 0.5 * d.mass * v.squaredNorm() + 0.5 * w_B.dot(d.inertia * w_B) +
         0.5 * etaDot.squaredNorm() + impl.calcPotentialEnergy(s);
}

Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> FlexibleSail::calcDeformedNodes_B(
    const SimTK::State& s, double scale) const {
  const Impl& impl = getImpl();
  const ModalModelData& d = impl.model().data();
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> p = d.nodes;
  if (p.rows() == 0) return p;
  const Eigen::VectorXd disp = impl.calcNodalDisplacements(s);
  p += scale * Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(
                   disp.data(), p.rows(), 3);
  return p;
}

SailOutputs FlexibleSail::calcRigidOutputs(const SimTK::State& s) const {
  if (s.getSystemStage() < Stage::Velocity)
    throw std::logic_error(
        "FlexibleSail::calcOutputs: the State must be realized to "
        "Stage::Velocity (it is at " +
        s.getSystemStage().getName() + ")");
  const Impl& impl = getImpl();
  const ModalModelData& d = impl.model().data();
  const SimTK::MobilizedBody& b = impl.body();
  const SailLoads& L = impl.getLoads(s);

  SailOutputs o;
  o.time = s.getTime();
  const SimTK::Rotation& rot_IB = b.getBodyRotation(s);
  const Eigen::Matrix3d R_IB = toEigen(rot_IB);
  o.p_IB_I = toEigen(b.getBodyOriginLocation(s));
  o.v_IB_B = R_IB.transpose() * toEigen(b.getBodyOriginVelocity(s));
  const SimTK::Quaternion q = rot_IB.convertRotationToQuaternion();
  o.q_IB = Eigen::Vector4d(q[0], q[1], q[2], q[3]);
  o.w_IB_B = R_IB.transpose() * toEigen(b.getBodyAngularVelocity(s));
  o.euler123 = toEigen(rot_IB.convertRotationToBodyFixedXYZ());
  o.s_B = L.s_B;
  o.rigidKinetic = 0.5 * d.mass * o.v_IB_B.squaredNorm() + 0.5 * o.w_IB_B.dot(d.inertia * o.w_IB_B);
  o.H_I = R_IB * (d.inertia * o.w_IB_B);
  o.alpha = impl.getAngles(s);
  o.vaneForces_K = L.f_K;
  o.zCommanded = impl.getCommanded(s);
  o.force_B = L.F_B;
  o.torque_B = L.M_B;
  return o;
}

SailOutputs FlexibleSail::calcSensedOutputs(const SimTK::State& s) const {
  if (s.getSystemStage() < Stage::Velocity)
    throw std::logic_error(
        "FlexibleSail::calcSensedOutputs: the State must be realized to Stage::Velocity (it is "
        "at " +
        s.getSystemStage().getName() + ")");
  const Impl& impl = getImpl();
  const SimTK::MobilizedBody& b = impl.body();
  SailOutputs o;
  o.time = s.getTime();
  const SimTK::Rotation& rot_IB = b.getBodyRotation(s);
  const Eigen::Matrix3d R_IB = toEigen(rot_IB);
  o.p_IB_I = toEigen(b.getBodyOriginLocation(s));
  o.v_IB_B = R_IB.transpose() * toEigen(b.getBodyOriginVelocity(s));
  const SimTK::Quaternion q = rot_IB.convertRotationToQuaternion();
  o.q_IB = Eigen::Vector4d(q[0], q[1], q[2], q[3]);
  o.w_IB_B = R_IB.transpose() * toEigen(b.getBodyAngularVelocity(s));
  o.s_B = impl.calcSun_B(s);
  return o;
}

const std::array<Eigen::Vector3d, kNumVanes>& FlexibleSail::getVaneNormals_K(
    const SimTK::State& s) const {
  return getImpl().getNormals(s);
}

SailOutputs FlexibleSail::calcOutputs(const SimTK::State& s) const {
  SailOutputs o = calcRigidOutputs(s);
  const Impl& impl = getImpl();
  const ModalModelData& d = impl.model().data();
  const auto eta = impl.mapEta(s);
  const auto etaDot = impl.mapEtaDot(s);
  const Eigen::Matrix3d R_IB = toEigen(impl.body().getBodyRotation(s));

  // All modal rows at once: column 0 from eta, column 1 from etaDot.
  Eigen::Matrix<double, Impl::kOutputRows, 2> rows;
  if (impl.numModes() > 0) {
    rows.col(0).noalias() = impl.outputRows_ * eta;
    rows.col(1).noalias() = impl.outputRows_ * etaDot;
  } else {
    rows.setZero();
  }
  o.u_hub_B = rows.block<3, 1>(0, 0);
  o.ud_hub_B = rows.block<3, 1>(0, 1);
  o.theta_hub_B = rows.block<3, 1>(3, 0);
  o.w_hub_B = rows.block<3, 1>(3, 1);
  o.u_b1_B = rows.block<3, 1>(6, 0);
  o.ud_b1_B = rows.block<3, 1>(6, 1);
  o.u_s1_B = rows.block<3, 1>(9, 0);
  o.ud_s1_B = rows.block<3, 1>(9, 1);
  const Eigen::Vector3d p_b1 = d.p_tip_B.row(0).transpose() + o.u_b1_B;
  const Eigen::Vector3d p_s1 = d.p_s1_B + o.u_s1_B;
  o.v_b1_B = o.v_IB_B + o.w_IB_B.cross(p_b1) + o.ud_b1_B;
  o.v_s1_B = o.v_IB_B + o.w_IB_B.cross(p_s1) + o.ud_s1_B;
  o.modalKinetic = 0.5 * etaDot.squaredNorm();
  o.modalStrain = impl.calcPotentialEnergy(s);

  // Collocated measurements (Eq. 10/17), lateral columns only.
  const Matrix3x8& BU = impl.BUl_;
  const Matrix3x8& BT = impl.BThetal_;
  Eigen::Vector3d eps = o.q_IB.tail<3>();
  if (o.q_IB[0] < 0) eps = -eps;
  o.y = BU.transpose() * (R_IB.transpose() * o.p_IB_I) + BT.transpose() * (2.0 * eps) +
        rows.block<kNumLateral, 1>(12, 0);
  o.yDot =
      BU.transpose() * o.v_IB_B + BT.transpose() * o.w_IB_B + rows.block<kNumLateral, 1>(12, 1);
  return o;
}

}  // namespace sail
