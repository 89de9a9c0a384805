// Integration tests of the FlexibleSail on the real paper sail (fem_export's paper_150m.yaml,
// 100 modes, written into the build tree by the ctest fixture simbody_sail_paper_model):
// conservation over 10 000 s, and the static b1-tip deflection under steady vane forces
// against an inertia-relief static solve of the full finite-element model (sail::fem).
#include <gtest/gtest.h>

#include <Eigen/SparseCholesky>
#include <Eigen/SparseLU>
#include <cmath>
#include <string>

#include "sail/fem_export/fem_modal.h"
#include "sail/fem_export/sail_description.h"
#include "sail/fem_export/sail_fem.h"
#include "sail/geometry/constants.h"
#include "sail/modal_model/modal_model.h"
#include "sail/simbody_sail/flexible_sail.h"
#include "sail_test_system.h"

namespace sail {
namespace {

using test::SailSystem;

constexpr double kP = sail::kSolarPressure1AU;  // [Pa]

const ModalModel& paperModel() {
  static const ModalModel model = readModalModel(SAIL_PAPER_MODEL_FILE);
  return model;
}

Eigen::Vector3d toEigen(const SimTK::Vec3& v) { return {v[0], v[1], v[2]}; }

TEST(PaperSail, ModelCarriesTheDesignMassProperties) {
  const ModalModel& m = paperModel();
  ASSERT_EQ(m.numModes(), 100);
  SailSystem S(m);
  // docs/theory.md section 4: 390.5376 kg, J11 = J22 = 196 253.5, J33 = 390 514.9 kg m^2.
  const SimTK::MassProperties mp = S.body.getBody().getDefaultRigidBodyMassProperties();
  EXPECT_NEAR(mp.getMass(), 390.5376, 1e-3);
  const SimTK::Mat33 J = mp.calcInertia().toMat33();
  EXPECT_NEAR(J(0, 0), 196253.5, 1.0);
  EXPECT_NEAR(J(2, 2), 390514.9, 1.0);
}

TEST(PaperSail, UnforcedConservesEnergyAndMomentumOver10000s) {
  const ModalModel& model = paperModel();
  FlexibleSailOptions opt;
  opt.membraneSrp = opt.vaneForces = false;
  SailSystem S(model, opt);
  const int N = model.numModes();
  Eigen::VectorXd eta(N), etaDot(N);
  for (int k = 0; k < N; ++k) {  // about a metre of tip motion in the lowest modes
    eta[k] = 2.0 * std::sin(1.0 + 3.0 * k) / (1 + k);
    etaDot[k] = 2.0 * model->omega[k] * std::cos(2.0 + 5.0 * k) / (1 + k);
  }
  S.sail.setEta(S.state, eta);
  S.sail.setEtaDot(S.state, etaDot);
  S.body.setQToFitRotation(S.state, SimTK::Rotation(SimTK::BodyRotationSequence, 0.5, SimTK::XAxis,
                                                    -0.4, SimTK::YAxis, 0.2, SimTK::ZAxis));
  S.body.setUToFitVelocity(
      S.state, SimTK::SpatialVec(SimTK::Vec3(1e-3, 2e-3, -1.5e-3), SimTK::Vec3(0.0, 0.01, 0.0)));
  SimTK::RungeKuttaMersonIntegrator integ(S.system);
  integ.setAccuracy(1e-11);
  SimTK::TimeStepper ts(S.system, integ);
  ts.initialize(S.state);
  auto energies = [&](const SimTK::State& s) {
    S.system.realize(s, SimTK::Stage::Velocity);
    const SailOutputs o = S.sail.calcOutputs(s);
    return std::make_pair(S.system.calcEnergy(s) + o.modalKinetic, o.modalKinetic + o.modalStrain);
  };
  const auto [E0, Em0] = energies(ts.getState());
  const Eigen::Vector3d H0 = toEigen(S.matter.calcSystemCentralMomentum(ts.getState())[0]);
  double dE = 0, dEm = 0, dH = 0;
  for (int i = 1; i <= 50; ++i) {
    ts.stepTo(200.0 * i);
    const auto [E, Em] = energies(ts.getState());
    dE = std::max(dE, std::abs(E - E0) / E0);
    dEm = std::max(dEm, std::abs(Em - Em0) / Em0);
    const Eigen::Vector3d H = toEigen(S.matter.calcSystemCentralMomentum(ts.getState())[0]);
    dH = std::max(dH, (H - H0).norm() / H0.norm());
  }
  std::printf(
      "paper sail, %d modes, 10000 s: energy %.3g, modal energy %.3g, momentum %.3g, "
      "%d steps\n",
      N, dE, dEm, dH, integ.getNumStepsTaken());
  EXPECT_LT(dE, 1e-8);
  EXPECT_LT(dEm, 1e-8);
  EXPECT_LT(dH, 1e-8);
}

// The full FEM's elastic response to loads f relative to the mean axes (inertia relief):
// K u = f - M R R^T f with R^T M u = 0 (R: M-orthonormal rigid modes about the CM). Solved
// with the hub node clamped (statically determinate: f - M R R^T f is self-equilibrated),
// then projected onto the mean axes, u <- u - R R^T M u.
Eigen::VectorXd solveInertiaRelief(const SailFem& fem, const SparseMatrixd& K,
                                   const SparseMatrixd& M, const Eigen::VectorXd& f) {
  const RigidBodyProperties rigid = calcRigidBodyProperties(fem.structure, M);
  const Eigen::MatrixXd& R = rigid.rigid_modes;
  const Eigen::VectorXd fe = f - M * (R * (R.transpose() * f));
  const int n = fem.structure.numDofs();
  std::vector<int> keep;
  std::vector<bool> clamped(n, false);
  for (int c = 0; c < 6; ++c) clamped[fem.structure.dof(fem.hub_node, c)] = true;
  std::vector<int> map(n, -1);
  for (int i = 0; i < n; ++i)
    if (!clamped[i]) {
      map[i] = static_cast<int>(keep.size());
      keep.push_back(i);
    }
  std::vector<Eigen::Triplet<double>> trip;
  for (int k = 0; k < K.outerSize(); ++k)
    for (SparseMatrixd::InnerIterator it(K, k); it; ++it)
      if (map[it.row()] >= 0 && map[it.col()] >= 0)
        trip.emplace_back(map[it.row()], map[it.col()], it.value());
  SparseMatrixd Kr(static_cast<int>(keep.size()), static_cast<int>(keep.size()));
  Kr.setFromTriplets(trip.begin(), trip.end());
  Eigen::VectorXd fr(keep.size());
  for (size_t i = 0; i < keep.size(); ++i) fr[i] = fe[keep[i]];
  Eigen::SparseLU<SparseMatrixd> lu(Kr);
  EXPECT_EQ(lu.info(), Eigen::Success);
  const Eigen::VectorXd ur = lu.solve(fr);
  Eigen::VectorXd u = Eigen::VectorXd::Zero(n);
  for (size_t i = 0; i < keep.size(); ++i) u[keep[i]] = ur[i];
  return u - R * (R.transpose() * (M * u));
}

// Sun on +z; vanes 1 and 3 face it (each pushes -2 P A_v along z at its tip), vanes 2 and 4
// edge-on (alpha2 = pi/2): no net torque, so the sail translates without turning and the
// modal coordinates settle at eta = omega^-2 B_hat f (critically damped here).
Eigen::Vector3d plugInSteadyTipDeflection(const ModalModel& model, bool simulate) {
  FlexibleSailOptions opt;
  opt.membraneSrp = false;
  ModalModelData d = model.data();
  d.zeta = Eigen::VectorXd::Ones(model.numModes());
  const ModalModel damped = ModalModel::fromData(d, model.source() + " (zeta = 1)");
  SailSystem S(damped, opt);
  VaneAngles a;
  a << 0, 0, 0, sail::kPi / 2, 0, 0, 0, sail::kPi / 2;
  S.sail.setVaneAngles(S.state, a);
  if (simulate) {
    SimTK::RungeKuttaMersonIntegrator integ(S.system);
    integ.setAccuracy(1e-10);
    SimTK::TimeStepper ts(S.system, integ);
    ts.initialize(S.state);
    ts.stepTo(800.0);  // lowest mode 0.057 rad/s: e^(-0.057 * 800) ~ 1e-20
    S.state = ts.getState();
  } else {
    S.system.realize(S.state, SimTK::Stage::Position);
    S.sail.setEta(S.state, S.sail.getModalForces(S.state).cwiseQuotient(
                               damped->omega.array().square().matrix()));
  }
  S.system.realize(S.state, SimTK::Stage::Velocity);
  const VaneForces f = S.sail.getVaneForces(S.state);
  EXPECT_NEAR(f[2], -2 * kP * model->vane_area, 1e-15);
  EXPECT_NEAR(f[8], -2 * kP * model->vane_area, 1e-15);
  EXPECT_NEAR(f[5], 0.0, 1e-18);
  return S.sail.calcOutputs(S.state).u_b1_B;
}

class PaperSailVsFem : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    fem_ = new SailFem(buildSailFem(
        loadSailDescription(std::string(SAIL_SOURCE_DIR) + "/fem_export/sails/paper_150m.yaml")));
    ExportOptions o;
    o.modes = 100;
    o.static_correction = true;
    exported_ = new SailModalExport(exportSailModalModel(*fem_, o));
    Eigen::VectorXd f = Eigen::VectorXd::Zero(fem_->structure.numDofs());
    for (int i : {0, 2})
      f[fem_->structure.dof(fem_->tip_node[i], 2)] = -2 * kP * sail::kPaperVaneArea;
    const Eigen::VectorXd u = solveInertiaRelief(*fem_, exported_->K, exported_->M, f);
    for (int c = 0; c < 3; ++c) uFem_[c] = u[fem_->structure.dof(fem_->tip_node[0], c)];
  }
  static void TearDownTestSuite() {
    delete exported_;
    delete fem_;
  }
  static SailFem* fem_;
  static SailModalExport* exported_;
  static Eigen::Vector3d uFem_;
};
SailFem* PaperSailVsFem::fem_ = nullptr;
SailModalExport* PaperSailVsFem::exported_ = nullptr;
Eigen::Vector3d PaperSailVsFem::uFem_;

TEST_F(PaperSailVsFem, StaticCorrectedModelMatchesInertiaReliefSolve) {
  const ModalModel model = ModalModel::fromData(exported_->data, "paper_150m + static correction");
  const Eigen::Vector3d uStatic = plugInSteadyTipDeflection(model, false);
  const Eigen::Vector3d uSim = plugInSteadyTipDeflection(model, true);
  std::printf(
      "b1 tip z deflection: FEM inertia relief %.6e m, modal+static correction %.6e m "
      "(steady state of the simulation %.6e m)\n",
      uFem_.z(), uStatic.z(), uSim.z());
  ASSERT_GT(std::abs(uFem_.z()), 1e-6);
  EXPECT_NEAR(uStatic.z(), uFem_.z(), 2e-5 * std::abs(uFem_.z()));
  EXPECT_NEAR(uSim.z(), uStatic.z(), 1e-6 * std::abs(uFem_.z()));
  EXPECT_NEAR(uStatic.x(), uFem_.x(), 1e-4 * std::abs(uFem_.z()));
  EXPECT_NEAR(uStatic.y(), uFem_.y(), 1e-4 * std::abs(uFem_.z()));
}

// docs/theory.md section 5 "Mode density": the lowest modes are mostly membrane modes, so the
// lowest N alone converge slowly on the tip flexibility; selection by input participation
// converges faster. (Measured: 20 lowest 79 % short, 100 lowest 40 % short.)
TEST_F(PaperSailVsFem, ModesAloneConvergeTowardsTheStaticSolve) {
  const Eigen::Vector3d u100 = plugInSteadyTipDeflection(paperModel(), false);
  const Eigen::Vector3d u20 = plugInSteadyTipDeflection(paperModel().truncated(20), false);
  ExportOptions o;
  o.modes = 100;
  o.selection = ModeSelection::Participation;
  const ModalModel participation =
      ModalModel::fromData(exportSailModalModel(*fem_, o).data, "paper_150m participation");
  const Eigen::Vector3d uPart = plugInSteadyTipDeflection(participation, false);
  auto err = [](const Eigen::Vector3d& u) {
    return std::abs(u.z() - uFem_.z()) / std::abs(uFem_.z());
  };
  std::printf(
      "b1 tip z deflection, modes only: relative error 20 lowest %.3g, 100 lowest %.3g, "
      "100 by participation %.3g\n",
      err(u20), err(u100), err(uPart));
  EXPECT_LT(err(u100), err(u20));
  EXPECT_LT(err(u100), 0.5);
  EXPECT_LT(err(uPart), err(u100));
  // Truncation only removes flexibility: every modal estimate is below the full solve.
  for (const Eigen::Vector3d& u : {u20, u100, uPart}) {
    EXPECT_GT(u.z() / uFem_.z(), 0.0);
    EXPECT_LT(u.z() / uFem_.z(), 1.0);
  }
}

}  // namespace
}  // namespace sail
