#pragma once
/// \file flexible_sail.h
/// Public API of the Simbody plugin: a flexible square sail with four 2-DOF tip vanes, carried
/// as a reduced modal model on one free Simbody MobilizedBody (docs/theory.md section 6).
/// controllers/, render/ and scenarios/ program against these declarations: changing one
/// means updating every user in the same commit.

#include <Simbody.h>

#include <Eigen/Core>
#include <Eigen/Geometry>  // users cross vectors of the outputs
#include <array>
#include <functional>
#include <memory>

#include "sail/geometry/frames.h"
#include "sail/geometry/optics.h"
#include "sail/geometry/vane_health.h"
#include "sail/modal_model/modal_model.h"

namespace sail {

/// Vane angles (alpha1, alpha2) of vanes 1..4: [a1_v1, a2_v1, a1_v2, a2_v2, ...] [rad].
using VaneAngles = Eigen::Matrix<double, 8, 1>;
/// Lateral vane forces z (Eq. 5): [f2_v1, f3_v1, ..., f2_v4, f3_v4] in K_i components [N].
using LateralForces = Eigen::Matrix<double, 8, 1>;
/// All vane forces: [f1_v1, f2_v1, f3_v1, ..., f3_v4] in K_i components [N].
using VaneForces = Eigen::Matrix<double, 12, 1>;

/// Options of the sail force element.
struct FlexibleSailOptions {
  int numModes = -1;  ///< modes kept, -1 = all in the model
  SolarPressure sun;  ///< Sun direction in Ground and pressure (optics.h)
  std::shared_ptr<const OpticalModel> vaneOptics;      ///< default: ideal double-sided reflector
  std::shared_ptr<const OpticalModel> membraneOptics;  ///< default: paper's linear normal model
  bool membraneSrp = true;   ///< apply SRP on the membranes (rigid resultant + Q_hat)
  bool vaneForces = true;    ///< apply the vane forces
  bool paperLinear = false;  ///< cancel the gyroscopic torque w x J w (docs/theory.md section 7)
  double decorationScale = 1.0;  ///< [-] deflection exaggeration in calcDecorativeGeometry
  /// [m] the centre of mass displaced from the body origin (payload, ballast), in B: the torque
  /// about it gains -r x F_net (docs/theory.md section 6). Mass properties are not changed.
  Eigen::Vector3d cmOffset_B = Eigen::Vector3d::Zero();
  /// [m] the membranes' centre of pressure displaced along B z (billow): + d z x F_membrane.
  double cpNormalOffset = 0;
};

/// Everything a controller, a scenario or the renderer reads from one State (stage Velocity
/// at least). Frames: B body (mean axes at the CM), I Ground. Elastic parts from the modes.
struct SailOutputs {
  double time = 0;                       ///< [s]
  Eigen::Vector3d p_IB_I;                ///< [m] CM position in I
  Eigen::Vector3d v_IB_B;                ///< [m/s] CM velocity, in B
  Eigen::Vector4d q_IB;                  ///< quaternion (w, x, y, z) taking B to I
  Eigen::Vector3d w_IB_B;                ///< [rad/s] angular velocity in B
  Eigen::Vector3d euler123;              ///< [rad] body-fixed x1-x2-x3 Euler angles
  Eigen::Vector3d u_hub_B, ud_hub_B;     ///< [m], [m/s] hub elastic translation S_U eta
  Eigen::Vector3d theta_hub_B, w_hub_B;  ///< [rad], [rad/s] hub elastic rotation S_Theta eta
  Eigen::Vector3d u_b1_B, ud_b1_B;       ///< [m], [m/s] b1-tip elastic translation
  Eigen::Vector3d u_s1_B, ud_s1_B;       ///< [m], [m/s] s1 elastic translation
  Eigen::Vector3d v_b1_B, v_s1_B;        ///< [m/s] total (rigid + elastic) velocities in B
  Eigen::Vector3d s_B;                   ///< Sun unit vector in B
  double rigidKinetic = 0;               ///< [J]
  double modalKinetic = 0;               ///< [J] 0.5 eta_dot^T eta_dot
  double modalStrain = 0;                ///< [J] 0.5 eta^T omega^2 eta
  Eigen::Vector3d H_I;                   ///< [kg m^2/s] angular momentum about the CM in I
  VaneAngles alpha;                      ///< [rad] current vane angles
  VaneForces vaneForces_K;               ///< [N] achieved vane forces
  LateralForces zCommanded;              ///< [N] last commanded lateral forces (controller)
  /// [m] collocated displacement measurement (Eq. 10/17) with the rigid rotation taken as
  /// 2 eps (eps: vector part of q_IB, scalar part >= 0) and U = R_BI p_IB_I:
  /// y = B_U_l^T U + B_Theta_l^T 2 eps + B_hat_l^T eta (docs/theory.md section 7 large-rotation
  /// form).
  Eigen::Matrix<double, 8, 1> y;
  /// [m/s] collocated rate measurement (Eq. 17): y' = B_U_l^T v_IB_B + B_Theta_l^T w_IB_B
  /// + B_hat_l^T eta_dot.
  Eigen::Matrix<double, 8, 1> yDot;
  Eigen::Vector3d force_B;   ///< [N] net SRP force on the sail (vanes + membranes), in B
  Eigen::Vector3d torque_B;  ///< [N m] its torque about the CM, in B (no paperLinear term)
};

/// The flexible sail force element (Force::Custom handle). Owns 2N modal Z states (eta first,
/// then eta_dot), 8 vane-angle discrete variables, the commanded-force discrete variable and
/// the vane-health discrete variable.
/// \par Theory
/// eta'' = -omega^2 eta - 2 zeta omega eta' + Q_hat t(s_B) + B_hat f (Eq. 15, docs/theory.md
/// section 6); the rigid body receives the vane forces at the tips and the membrane SRP resultant,
/// with their torque about the CM, rotated to Ground.
class FlexibleSail : public SimTK::Force::Custom {
 public:
  /// \p body must be a free mobilized body whose mass properties are the model's m, J (use
  /// makeSailBody()). The model is shared, not copied.
  FlexibleSail(SimTK::GeneralForceSubsystem& forces, const SimTK::MobilizedBody& body,
               const ModalModel& model, const FlexibleSailOptions& options = {});

  /// Adds a free body with the model's mass and inertia to \p parent (normally Ground).
  static SimTK::MobilizedBody::Free makeSailBody(SimTK::MobilizedBody& parent,
                                                 const ModalModel& model);

  const ModalModel& getModel() const;  ///< the (possibly truncated) model in use
  int getNumModes() const;
  const SimTK::MobilizedBody& getBody() const;
  const FlexibleSailOptions& getOptions() const;

  // --- state ---------------------------------------------------------------------------
  Eigen::VectorXd getEta(const SimTK::State& s) const;     ///< (N) modal coordinates
  Eigen::VectorXd getEtaDot(const SimTK::State& s) const;  ///< (N) modal rates
  /// The same as views into the State (no copy, no allocation); valid while \p s lives and
  /// its Z are not resized.
  Eigen::Map<const Eigen::VectorXd> mapEta(const SimTK::State& s) const;
  Eigen::Map<const Eigen::VectorXd> mapEtaDot(const SimTK::State& s) const;
  void setEta(SimTK::State& s, const Eigen::VectorXd& eta) const;
  void setEtaDot(SimTK::State& s, const Eigen::VectorXd& etaDot) const;
  VaneAngles getVaneAngles(const SimTK::State& s) const;
  /// Checks |alpha| <= pi/2 (throws sail::InputError otherwise). An angle frozen by the vane's
  /// health (a stuck vane or axis, vane_health.h) keeps its stored value.
  void setVaneAngles(SimTK::State& s, const VaneAngles& alpha) const;
  /// The health of the four vanes (a discrete variable, all Healthy by default): a frozen
  /// axis ignores setVaneAngles, a Lost vane makes no force (docs/controllers.md "Faults").
  /// To stick a vane at given angles, set the angles first, then the health.
  VaneHealthSet getVaneHealth(const SimTK::State& s) const;
  void setVaneHealth(SimTK::State& s, const VaneHealthSet& health) const;
  LateralForces getCommandedForces(const SimTK::State& s) const;
  void setCommandedForces(SimTK::State& s, const LateralForces& z) const;

  // --- outputs (pure functions of the State) -------------------------------------------
  // As in Simbody: get* returns what the realization already computed and cached in the State
  // (the loads of Stage::Position); calc* computes on each call.
  /// Achieved vane forces in K_i components for the current angles and Sun (cached at
  /// Stage::Position).
  VaneForces getVaneForces(const SimTK::State& s) const;
  SailOutputs calcOutputs(const SimTK::State& s) const;  ///< needs Stage::Velocity
  /// The outputs that need no modal product (time, p, v, q, omega, Euler angles, s_B, rigid
  /// kinetic energy, H, angles, vane forces, z, net force and torque), the others left zero:
  /// what a controller reads at every update, at a fraction of calcOutputs' cost.
  SailOutputs calcRigidOutputs(const SimTK::State& s) const;
  /// What a controller senses at an update: time, p, v, q, omega and s_B, the others left zero.
  /// Unlike calcRigidOutputs it does not evaluate the loads (vane forces, net force, torque),
  /// which the update's new angles invalidate at once; s_B is computed as the loads compute
  /// it, bit for bit. Needs Stage::Velocity.
  SailOutputs calcSensedOutputs(const SimTK::State& s) const;
  /// Unit normals n_K of the four vanes at the State's angles (calcVaneNormal_K), computed
  /// once per change of the angles and cached in the State.
  const std::array<Eigen::Vector3d, kNumVanes>& getVaneNormals_K(const SimTK::State& s) const;
  /// Total energy: rigid kinetic + modal kinetic + strain [J].
  double calcTotalEnergy(const SimTK::State& s) const;
  /// Deformed node positions in B, elastic part scaled by \p scale (nodes x 3) [m].
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> calcDeformedNodes_B(
      const SimTK::State& s, double scale = 1.0) const;

  /// Modal generalized force Q_hat t(s_B) + B_hat f (N) [kg^1/2 m/s^2] (Eq. 15 right side);
  /// cached at Stage::Position.
  Eigen::VectorXd getModalForces(const SimTK::State& s) const;
  /// Smallest and largest out-of-plane (B z) elastic displacement of the mesh nodes [m],
  /// unscaled; (0, 0) for a model without mesh. The decorations colour the membranes over
  /// this range with sail::calcDisplacementColor (colormap.h), so a legend can use it.
  Eigen::Vector2d calcOutOfPlaneRange(const SimTK::State& s) const;
  /// Sun unit vector in B at the State's time and attitude (cached at Stage::Position).
  Eigen::Vector3d getSunDirection_B(const SimTK::State& s) const;
  /// Solar pressure P [Pa] at the State's time (and, with sun.sunAtOrigin, the sail's distance
  /// from the Sun), cached at Stage::Position.
  double getSolarPressure(const SimTK::State& s) const;

  /// The names before get/calc followed Simbody's use; kept for one release (README).
  [[deprecated("use getVaneForces")]] VaneForces calcVaneForces(const SimTK::State& s) const {
    return getVaneForces(s);
  }
  [[deprecated("use getModalForces")]] Eigen::VectorXd calcModalForces(
      const SimTK::State& s) const {
    return getModalForces(s);
  }
  [[deprecated("use getSunDirection_B")]] Eigen::Vector3d calcSunDirection_B(
      const SimTK::State& s) const {
    return getSunDirection_B(s);
  }

  class Impl;

 private:
  const Impl& getImpl() const;
  Impl& updImpl();
};

}  // namespace sail
