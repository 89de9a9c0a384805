// A separate project using the installed sailsim package: builds a one-mode model in memory,
// puts it on a Simbody free body and integrates one second. Exit code 0 on success.
#include <sail/simbody_sail/flexible_sail.h>

#include <cmath>
#include <iostream>

int main() {
  sail::ModalModelData d;
  d.mass = 10.0;
  d.inertia = Eigen::Vector3d(5, 5, 9).asDiagonal();
  d.omega = Eigen::VectorXd::Constant(1, 2.0);
  d.zeta = Eigen::VectorXd::Zero(1);
  d.mode_character = {"test"};
  d.boom_length = 1.0;
  d.vane_area = 0.1;
  d.p_tip_B << 1, 0, 0, 0, 1, 0, -1, 0, 0, 0, -1, 0;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Matrix3d R_BK = sail::calcR_BK(i + 1);
    for (int k = 0; k < 3; ++k) {
      d.B_U.col(3 * i + k) = R_BK.col(k);
      d.B_Theta.col(3 * i + k) = Eigen::Vector3d(d.p_tip_B.row(i)).cross(R_BK.col(k));
    }
  }
  d.R = sail::calcR(sail::selectLateralColumns(d.B_Theta, d.lateral_columns));
  d.B_hat = Eigen::MatrixXd::Zero(1, 12);
  d.Q_hat = Eigen::MatrixXd::Zero(1, 3);
  d.area = 1.0;
  d.S_U = d.S_Theta = d.S_b1_tip = d.S_s1 = Eigen::MatrixXd::Zero(3, 1);
  d.nodes.resize(1, 3);
  d.nodes << 0, 0, 0;
  d.Phi_nodes = Eigen::MatrixXd::Zero(3, 1);
  const sail::ModalModel model = sail::ModalModel::fromData(d);

  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter(system);
  SimTK::GeneralForceSubsystem forces(system);
  auto body = sail::FlexibleSail::makeSailBody(matter.Ground(), model);
  sail::FlexibleSailOptions opt;
  opt.membraneSrp = false;
  opt.vaneForces = false;
  sail::FlexibleSail sailForce(forces, body, model, opt);
  SimTK::State s = system.realizeTopology();
  sailForce.setEta(s, Eigen::VectorXd::Constant(1, 0.5));
  SimTK::RungeKuttaMersonIntegrator integ(system);
  integ.setAccuracy(1e-9);
  SimTK::TimeStepper ts(system, integ);
  ts.initialize(s);
  ts.stepTo(1.0);
  const double eta = sailForce.getEta(integ.getState())[0];
  const double expected = 0.5 * std::cos(2.0);
  std::cout << "downstream: eta(1) = " << eta << " (expected " << expected << ")\n";
  return std::abs(eta - expected) < 1e-6 ? 0 : 1;
}
