// Unit tests of the FlexibleSail force element on small synthetic models (synthetic_model.h):
// construction checks, state access, SRP force and torque against closed forms, the modal
// equation's right-hand side, outputs, decorations. Quick (a few seconds in Release).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "sail/geometry/constants.h"
#include "sail/simbody_sail/colormap.h"
#include "sail/simbody_sail/flexible_sail.h"
#include "sail/simbody_sail/synthetic_model.h"
#include "sail_test_system.h"

namespace sail {
namespace {

using test::SailSystem;

constexpr double kP = sail::kSolarPressure1AU;  // [Pa]

Eigen::Vector3d toEigen(const SimTK::Vec3& v) { return {v[0], v[1], v[2]}; }

// Sun in the B x-z plane at angle th from +z.
Eigen::Vector3d sunAt(double th) { return {std::sin(th), 0.0, std::cos(th)}; }

// Net spatial force Simbody received for the sail body: (torque about the CM, force), in Ground.
std::pair<Eigen::Vector3d, Eigen::Vector3d> bodyLoads_I(SailSystem& S) {
  S.system.realize(S.state, SimTK::Stage::Dynamics);
  const SimTK::SpatialVec& F =
      S.system.getRigidBodyForces(S.state, SimTK::Stage::Dynamics)[S.body.getMobilizedBodyIndex()];
  return {toEigen(F[0]), toEigen(F[1])};
}

template <class F>
void expectThrowWith(F&& f, const std::string& fragment) {
  try {
    f();
    FAIL() << "expected std::invalid_argument containing '" << fragment << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

SyntheticSailParams smallParams(int n = 6) {
  SyntheticSailParams p;
  p.numModes = n;
  p.meshDivisions = 3;
  return p;
}

TEST(FlexibleSail, AllocatesModalStatesAndDefaults) {
  const ModalModel model = makeSyntheticSailModel(smallParams(6));
  SailSystem S(model);
  EXPECT_EQ(S.sail.getNumModes(), 6);
  EXPECT_EQ(S.state.getNZ(), 12);
  EXPECT_EQ(S.sail.getEta(S.state).size(), 6);
  EXPECT_EQ(S.sail.getEta(S.state).norm(), 0.0);
  EXPECT_EQ(S.sail.getVaneAngles(S.state).norm(), 0.0);
  EXPECT_EQ(S.sail.getCommandedForces(S.state).norm(), 0.0);
  EXPECT_NE(dynamic_cast<const IdealReflector*>(S.sail.getOptions().vaneOptics.get()), nullptr);
  EXPECT_NE(dynamic_cast<const LinearNormalPressure*>(S.sail.getOptions().membraneOptics.get()),
            nullptr);

  Eigen::VectorXd eta = Eigen::VectorXd::LinSpaced(6, 0.1, 0.6);
  Eigen::VectorXd etaDot = Eigen::VectorXd::LinSpaced(6, -1.0, 1.0);
  S.sail.setEta(S.state, eta);
  S.sail.setEtaDot(S.state, etaDot);
  EXPECT_EQ(S.sail.getEta(S.state), eta);
  EXPECT_EQ(S.sail.getEtaDot(S.state), etaDot);
  expectThrowWith([&] { S.sail.setEta(S.state, Eigen::VectorXd::Zero(5)); }, "expected 6");

  LateralForces z = LateralForces::LinSpaced(8, -1e-3, 1e-3);
  S.sail.setCommandedForces(S.state, z);
  EXPECT_EQ(S.sail.getCommandedForces(S.state), z);
}

// The GeneralForceSubsystem handle the element was made with may go out of scope (the System
// owns the subsystem); the element must not keep a reference to that handle.
TEST(FlexibleSail, SurvivesTheForceSubsystemHandle) {
  const ModalModel model = makeSyntheticSailModel(smallParams(3));
  struct Owner {
    SimTK::MultibodySystem system;
    SimTK::SimbodyMatterSubsystem matter{system};
    SimTK::MobilizedBody::Free body;
    std::unique_ptr<FlexibleSail> sail;
    explicit Owner(const ModalModel& m) {
      SimTK::GeneralForceSubsystem forces(system);  // a local handle
      body = FlexibleSail::makeSailBody(matter.updGround(), m);
      sail = std::make_unique<FlexibleSail>(forces, body, m);
    }
  } owner(model);
  SimTK::State s = owner.system.realizeTopology();
  owner.sail->setEta(s, Eigen::VectorXd::Constant(3, 0.1));
  owner.system.realize(s, SimTK::Stage::Acceleration);
  EXPECT_DOUBLE_EQ(s.getZDot()[3],
                   owner.sail->getModalForces(s)[0] - std::pow(model->omega[0], 2) * 0.1);
  SimTK::GeneralForceSubsystem detached;
  expectThrowWith([&] { FlexibleSail(detached, owner.body, model); }, "must belong to a System");
}

TEST(FlexibleSail, TruncatesToRequestedModes) {
  const ModalModel model = makeSyntheticSailModel(smallParams(8));
  FlexibleSailOptions opt;
  opt.numModes = 3;
  SailSystem S(model, opt);
  EXPECT_EQ(S.sail.getNumModes(), 3);
  EXPECT_EQ(S.sail.getModel().numModes(), 3);
  EXPECT_EQ(S.state.getNZ(), 6);
  EXPECT_EQ(S.sail.getModel()->B_hat, model->B_hat.topRows(3));

  for (int bad : {9, -2}) {  // 0 is valid: rigid body only
    SimTK::MultibodySystem system;
    SimTK::SimbodyMatterSubsystem matter(system);
    SimTK::GeneralForceSubsystem forces(system);
    auto body = FlexibleSail::makeSailBody(matter.updGround(), model);
    FlexibleSailOptions o;
    o.numModes = bad;
    expectThrowWith([&] { FlexibleSail(forces, body, model, o); }, "valid range [0, 8]");
  }
}

TEST(FlexibleSail, RejectsBodyWithOtherMassProperties) {
  const ModalModel model = makeSyntheticSailModel(smallParams(2));
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter(system);
  SimTK::GeneralForceSubsystem forces(system);
  SimTK::MobilizedBody::Free heavy(
      matter.updGround(),
      SimTK::Body::Rigid(SimTK::MassProperties(500.0, SimTK::Vec3(0), SimTK::Inertia(1.0))));
  expectThrowWith([&] { FlexibleSail(forces, heavy, model); }, "body mass 500");
  const double m = model->mass;
  SimTK::MobilizedBody::Free offset(
      matter.updGround(),
      SimTK::Body::Rigid(SimTK::MassProperties(m, SimTK::Vec3(1, 0, 0), SimTK::Inertia(1.0))));
  expectThrowWith([&] { FlexibleSail(forces, offset, model); }, "mass centre");
  SimTK::MobilizedBody::Free wrongJ(
      matter.updGround(),
      SimTK::Body::Rigid(SimTK::MassProperties(m, SimTK::Vec3(0), SimTK::Inertia(1.0))));
  expectThrowWith([&] { FlexibleSail(forces, wrongJ, model); }, "body inertia differs");
}

TEST(FlexibleSail, RejectsWrongShapedModelWithDatasetName) {
  ModalModelData d = makeSyntheticSailModel(smallParams(4)).data();
  d.B_hat = Eigen::MatrixXd::Zero(3, 12);  // N = 4 modes
  try {
    ModalModel::fromData(d, "bad_model.h5");
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("bad_model.h5"), std::string::npos) << msg;
    EXPECT_NE(msg.find("B_hat"), std::string::npos) << msg;
  }
}

TEST(FlexibleSail, VaneAngleBoundsChecked) {
  const ModalModel model = makeSyntheticSailModel(smallParams(2));
  SailSystem S(model);
  VaneAngles a = VaneAngles::Constant(sail::kPi / 2);
  a[3] = -sail::kPi / 2;
  S.sail.setVaneAngles(S.state, a);  // the closed box is valid
  EXPECT_EQ(S.sail.getVaneAngles(S.state), a);
  VaneAngles bad = VaneAngles::Zero();
  bad[5] = sail::kPi / 2 + 1e-9;
  expectThrowWith([&] { S.sail.setVaneAngles(S.state, bad); },
                  "alpha2 of vane 3 = 1.570796328 rad is outside the valid range [-pi/2, pi/2]");
  bad[5] = std::nan("");
  expectThrowWith([&] { S.sail.setVaneAngles(S.state, bad); }, "vane 3");
  EXPECT_EQ(S.sail.getVaneAngles(S.state), a) << "a rejected value must not change the state";
}

// One vane tilted by alpha2 = beta about K1 y, the other three edge-on to a Sun in the x-z
// plane: vane 1 force 2 P A cos^2(th - beta) along -+n, torque L x1 x F about the CM.
TEST(FlexibleSail, VaneForceAndTorqueMatchClosedForm) {
  const ModalModel model = makeSyntheticSailModel(smallParams(3));
  const double A = model->vane_area, L = model->boom_length;
  const double beta = 0.4;
  for (double th : {0.0, 0.3, 0.9, 1.4, 2.2, 2.9}) {  // the last two: Sun behind vane 1
    FlexibleSailOptions opt;
    opt.membraneSrp = false;
    opt.sun.s_I = sunAt(th);
    SailSystem S(model, opt);
    VaneAngles a;
    a << 0, beta, 0, sail::kPi / 2, sail::kPi / 2, 0, 0, sail::kPi / 2;
    S.sail.setVaneAngles(S.state, a);
    const auto [M_I, F_I] = bodyLoads_I(S);

    const Eigen::Vector3d n(std::sin(beta), 0, std::cos(beta));
    const double c = std::cos(th - beta);
    const Eigen::Vector3d F = (c >= 0 ? -1.0 : 1.0) * 2.0 * kP * A * c * c * n;
    const Eigen::Vector3d M(0, -L * F.z(), L * F.y());
    const double tolF = 1e-12 * 2 * kP * A, tolM = tolF * L;
    EXPECT_NEAR((F_I - F).norm(), 0.0, tolF) << "th = " << th;
    EXPECT_NEAR((M_I - M).norm(), 0.0, tolM) << "th = " << th;
    const VaneForces f = S.sail.getVaneForces(S.state);
    EXPECT_NEAR((f.segment<3>(0) - F).norm(), 0.0, tolF);  // K1 = B
    EXPECT_NEAR(f.segment<9>(3).norm(), 0.0, tolF) << "edge-on vanes carry no force";
  }
}

// Vane health (faults, vane_health.h): a lost vane makes no force (the body loads lose exactly
// that vane's force and torque), a stuck vane keeps its angles
// whatever setVaneAngles writes, a stuck axis keeps only that angle; healthy by default.
TEST(FlexibleSail, LostVaneMakesNoForceAndStuckVaneDoesNotMove) {
  const ModalModel model = makeSyntheticSailModel(smallParams(3));
  FlexibleSailOptions opt;
  opt.membraneSrp = false;
  opt.sun.s_I = sunAt(0.3);
  SailSystem S(model, opt);
  EXPECT_EQ(S.sail.getVaneHealth(S.state), sail::allVanesHealthy());
  VaneAngles a;
  a << 0.1, 0.4, -0.2, 0.3, 0.5, -0.6, 0.2, 0.1;
  S.sail.setVaneAngles(S.state, a);
  S.system.realize(S.state, SimTK::Stage::Position);
  const VaneForces before = S.sail.getVaneForces(S.state);
  ASSERT_GT(before.segment<3>(3).norm(), 0.0);
  sail::VaneHealthSet h = sail::allVanesHealthy();
  h[1] = sail::VaneHealth::Lost;  // vane 2
  S.sail.setVaneHealth(S.state, h);
  S.system.realize(S.state, SimTK::Stage::Position);
  const VaneForces after = S.sail.getVaneForces(S.state);  // the cache was invalidated
  EXPECT_EQ(after.segment<3>(3).norm(), 0.0);
  EXPECT_EQ((after.segment<3>(0) - before.segment<3>(0)).norm(), 0.0);
  EXPECT_EQ((after.segment<6>(6) - before.segment<6>(6)).norm(), 0.0);
  // Independently: the loads of the healthy sail minus vane 2's force and its torque about
  // the CM (boom tip at L_b along K2 x, the body at rest in the identity attitude: B = I).
  const auto [M_lost, F_lost] = bodyLoads_I(S);
  h[1] = sail::VaneHealth::Healthy;
  S.sail.setVaneHealth(S.state, h);
  const auto [M_all, F_all] = bodyLoads_I(S);
  const Eigen::Vector3d f2 = sail::calcR_BK(2) * before.segment<3>(3);
  const Eigen::Vector3d p2 = model->boom_length * sail::calcR_BK(2) * Eigen::Vector3d::UnitX();
  EXPECT_NEAR((F_all - F_lost - f2).norm(), 0.0, 1e-12 * f2.norm());
  EXPECT_NEAR((M_all - M_lost - p2.cross(f2)).norm(), 0.0, 1e-9 * p2.cross(f2).norm());

  h[1] = sail::VaneHealth::Healthy;
  h[2] = sail::VaneHealth::Stuck;       // vane 3: both angles frozen
  h[3] = sail::VaneHealth::Axis1Stuck;  // vane 4: alpha1 frozen
  S.sail.setVaneHealth(S.state, h);
  S.sail.setVaneAngles(S.state, VaneAngles::Constant(-0.7));
  const VaneAngles got = S.sail.getVaneAngles(S.state);
  EXPECT_EQ(got.segment<4>(0), VaneAngles::Constant(-0.7).segment<4>(0));
  EXPECT_EQ(got.segment<2>(4), a.segment<2>(4));  // the stuck vane did not move
  EXPECT_EQ(got[6], a[6]);                        // vane 4's alpha1 kept
  EXPECT_EQ(got[7], -0.7);                        // its alpha2 followed
  sail::VaneHealthSet bad = h;
  bad[0] = static_cast<sail::VaneHealth>(7);
  expectThrowWith([&] { S.sail.setVaneHealth(S.state, bad); }, "vane 1: health 7");
}

// The body turned by R_IB: the Sun fixed in I is seen at R_BI s_I; forces come back in I.
TEST(FlexibleSail, LoadsFollowAttitudeAndGeneralAngles) {
  const ModalModel model = makeSyntheticSailModel(smallParams(4));
  FlexibleSailOptions opt;
  opt.sun.s_I = Eigen::Vector3d(0.3, -0.2, 0.9).normalized();
  SailSystem S(model, opt);
  const Eigen::Matrix3d R_IB =
      (Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())).toRotationMatrix();
  SimTK::Mat33 R;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) R(i, j) = R_IB(i, j);
  S.body.setQToFitRotation(S.state, SimTK::Rotation(R, true));
  VaneAngles a;
  a << 0.3, -0.5, -1.2, 0.8, 1.5, 0.1, -0.2, -1.4;
  S.sail.setVaneAngles(S.state, a);
  const auto [M_I, F_I] = bodyLoads_I(S);

  const Eigen::Vector3d s_B = R_IB.transpose() * opt.sun.s_I;
  Eigen::Vector3d F_B = Eigen::Vector3d::Zero(), M_B = Eigen::Vector3d::Zero();
  Eigen::VectorXd Q = Eigen::VectorXd::Zero(4);
  const IdealReflector ideal;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Matrix3d R_BK = calcR_BK(i + 1);
    const Eigen::Vector3d f_K =
        model->vane_area *
        ideal.calcTraction(calcVaneNormal_K(a[2 * i], a[2 * i + 1]), R_BK.transpose() * s_B, kP);
    F_B += R_BK * f_K;
    M_B += model->p_tip_B.row(i).transpose().cross(R_BK * f_K);
    Q += model->B_hat.middleCols<3>(3 * i) * f_K;
  }
  const Eigen::Vector3d t = -kP * s_B.z() * Eigen::Vector3d::UnitZ();
  F_B += model->area * t;
  Q += model->Q_hat * t;
  const double tol = 1e-12 * (2 * kP * model->area);
  EXPECT_NEAR((F_I - R_IB * F_B).norm(), 0.0, tol);
  EXPECT_NEAR((M_I - R_IB * M_B).norm(), 0.0, tol * model->boom_length);
  EXPECT_NEAR((S.sail.getModalForces(S.state) - Q).norm(), 0.0, 1e-12 * Q.norm());
  EXPECT_NEAR((S.sail.getSunDirection_B(S.state) - s_B).norm(), 0.0, 1e-15);
}

// Membrane: t = -P (s.z) z over the area, torque first_moment x t; Q_hat t drives the modes.
TEST(FlexibleSail, MembraneSrpMatchesClosedForm) {
  SyntheticSailParams p = smallParams(5);
  p.areaFirstMoment = Eigen::Vector3d(40.0, -25.0, 0.0);  // an off-centre membrane [m^3]
  const ModalModel model = makeSyntheticSailModel(p);
  for (double th : {0.0, 0.6, sail::kPi / 2, 2.4}) {
    FlexibleSailOptions opt;
    opt.vaneForces = false;
    opt.sun.s_I = sunAt(th);
    opt.sun.distanceAU_of_t = [](double) { return 2.0; };  // P / 4
    SailSystem S(model, opt);
    const auto [M_I, F_I] = bodyLoads_I(S);
    const double P = kP / 4.0;
    const Eigen::Vector3d t(0, 0, -P * std::cos(th));
    const double tol = 1e-12 * kP * model->area;
    EXPECT_NEAR((F_I - model->area * t).norm(), 0.0, tol) << "th = " << th;
    EXPECT_NEAR((M_I - p.areaFirstMoment.cross(t)).norm(), 0.0, tol * 100) << "th = " << th;
    EXPECT_NEAR((S.sail.getModalForces(S.state) - model->Q_hat.col(2) * t.z()).norm(), 0.0,
                1e-12 * kP * model->Q_hat.norm());
    EXPECT_EQ(S.sail.getVaneForces(S.state).norm(), 0.0) << "vanes are off";
  }
}

// The steady offset torque (issue 25 item 4): a centre of mass displaced by r in the sail plane
// and a membrane centre of pressure displaced by d along the normal add -r x F_net + d z x F_m
// to the torque and nothing to the force. With the paper's normal-pressure membrane alone and
// the Sun on the normal, |dM| = |r| P A (F_srp x offset).
TEST(FlexibleSail, CentreOfMassOffsetTorqueMatchesClosedForm) {
  const ModalModel model = makeSyntheticSailModel(smallParams(3));
  const Eigen::Vector3d r(0.3, -0.2, 0.0);
  const double d = 0.5, th = 0.6;
  auto loads = [&](bool offset, bool absorbing, bool vanes, double sunAngle) {
    FlexibleSailOptions opt;
    opt.sun.s_I = sunAt(sunAngle);
    opt.vaneForces = vanes;
    if (absorbing) opt.membraneOptics = std::make_shared<FlatPlate>(0.0, 0.0, 1.0);
    if (offset) opt.cmOffset_B = r, opt.cpNormalOffset = d;
    SailSystem S(model, opt);
    return bodyLoads_I(S);
  };
  {
    const auto [M0, F0] = loads(false, false, false, 0.0);
    const auto [M1, F1] = loads(true, false, false, 0.0);
    EXPECT_EQ(F1, F0);
    EXPECT_NEAR((M1 - M0).norm(), r.norm() * kP * model->area, 1e-12 * kP * model->area);
    EXPECT_NEAR((M1 - M0 - (-r).cross(F0)).norm(), 0.0, 1e-12 * kP * model->area);
  }
  // An absorbing membrane (force along the light, so with an in-plane part) and the vanes.
  const auto [M0, F0] = loads(false, true, true, th);
  const auto [M1, F1] = loads(true, true, true, th);
  EXPECT_EQ(F1, F0);
  const Eigen::Vector3d Fm = -kP * model->area * std::cos(th) * sunAt(th);
  const Eigen::Vector3d billow(0, -d * kP * model->area * std::cos(th) * std::sin(th), 0);
  EXPECT_NEAR(((d * Eigen::Vector3d::UnitZ()).cross(Fm) - billow).norm(), 0.0, 1e-18);
  EXPECT_NEAR((M1 - M0 - (-r.cross(F0) + billow)).norm(), 0.0, 1e-12 * kP * model->area);
  // No offset: the loads are those of a sail built without the option, bit for bit.
  const auto [M2, F2] = loads(false, true, true, th);
  EXPECT_EQ(M2, M0);
}

// A Sun turning in Ground with time: the loads follow the State's time (the loads cache is
// invalidated with Stage::Time).
TEST(FlexibleSail, TimeDependentSunIsFollowed) {
  const ModalModel model = makeSyntheticSailModel(smallParams(2));
  FlexibleSailOptions opt;
  opt.vaneForces = false;
  opt.sun.s_I_of_t = [](double t) { return sunAt(0.01 * t); };
  SailSystem S(model, opt);
  for (double t : {0.0, 50.0, 120.0}) {
    S.state.setTime(t);
    const Eigen::Vector3d F = bodyLoads_I(S).second;
    EXPECT_NEAR(F.z(), -kP * model->area * std::cos(0.01 * t), 1e-12 * kP * model->area);
    EXPECT_NEAR((S.sail.getSunDirection_B(S.state) - sunAt(0.01 * t)).norm(), 0.0, 1e-15);
  }
}

TEST(FlexibleSail, FlatPlateOpticsOptionIsUsed) {
  const ModalModel model = makeSyntheticSailModel(smallParams(2));
  FlexibleSailOptions opt;
  opt.membraneSrp = false;
  opt.vaneOptics = std::make_shared<FlatPlate>(0.0, 0.0, 1.0);  // black vanes
  opt.sun.s_I = sunAt(0.5);
  SailSystem S(model, opt);
  const auto [M_I, F_I] = bodyLoads_I(S);
  // Four absorbing vanes facing +z: each takes P A cos(th) along the light (-s).
  const Eigen::Vector3d F = -4.0 * kP * model->vane_area * std::cos(0.5) * sunAt(0.5);
  EXPECT_NEAR((F_I - F).norm(), 0.0, 1e-12 * F.norm());
}

TEST(FlexibleSail, AngleChangeInvalidatesLoads) {
  const ModalModel model = makeSyntheticSailModel(smallParams(3));
  SailSystem S(model);
  const Eigen::Vector3d F0 = bodyLoads_I(S).second;
  VaneAngles a = VaneAngles::Zero();
  a[0] = 1.0;
  S.sail.setVaneAngles(S.state, a);
  EXPECT_LT(S.state.getSystemStage(), SimTK::Stage::Dynamics);
  EXPECT_GE(S.state.getSystemStage(), SimTK::Stage::Position) << "angles invalidate Dynamics only";
  const Eigen::Vector3d F1 = bodyLoads_I(S).second;
  EXPECT_GT((F1 - F0).norm(), 1e-6) << "stale cached vane forces";
  // Same as a fresh state with these angles.
  SailSystem fresh(model);
  fresh.sail.setVaneAngles(fresh.state, a);
  EXPECT_NEAR((bodyLoads_I(fresh).second - F1).norm(), 0.0, 1e-18);
  // A copied state carries the dependency too.
  SimTK::State copy = S.state;
  a[0] = -0.5;
  S.sail.setVaneAngles(copy, a);
  S.system.realize(copy, SimTK::Stage::Dynamics);
  EXPECT_NEAR(S.sail.getVaneForces(copy)[1],
              model->vane_area * IdealReflector().calcTraction(calcVaneNormal_K(-0.5, 0),
                                                               Eigen::Vector3d::UnitZ(), kP)[1],
              1e-18);
}

TEST(FlexibleSail, ModalDerivativesAndStrainEnergy) {
  SyntheticSailParams p = smallParams(5);
  p.zeta = 0.02;
  const ModalModel model = makeSyntheticSailModel(p);
  FlexibleSailOptions opt;
  opt.sun.s_I = sunAt(0.3);
  SailSystem S(model, opt);
  Eigen::VectorXd eta(5), etaDot(5);
  eta << 0.5, -0.2, 0.1, 0.05, -0.3;
  etaDot << -0.01, 0.02, 0.0, 0.03, 0.01;
  S.sail.setEta(S.state, eta);
  S.sail.setEtaDot(S.state, etaDot);
  S.system.realize(S.state, SimTK::Stage::Acceleration);
  const SimTK::Vector& zdot = S.state.getZDot();
  const Eigen::ArrayXd w = model->omega.array();
  const Eigen::VectorXd Q = S.sail.getModalForces(S.state);
  const Eigen::VectorXd acc =
      (Q.array() - w.square() * eta.array() - 2 * 0.02 * w * etaDot.array()).matrix();
  for (int k = 0; k < 5; ++k) {
    EXPECT_DOUBLE_EQ(zdot[k], etaDot[k]);
    EXPECT_NEAR(zdot[5 + k], acc[k], 1e-15 * (1 + std::abs(acc[k])));
  }
  const double strain = 0.5 * (w.square() * eta.array().square()).sum();
  EXPECT_NEAR(S.system.calcPotentialEnergy(S.state), strain, 1e-14 * strain);
  EXPECT_NEAR(S.sail.calcTotalEnergy(S.state),
              S.system.calcEnergy(S.state) + 0.5 * etaDot.squaredNorm(), 1e-12);
}

// Constant tip forces on a single mode: eta(t) = Q (1 - cos w t) / w^2 with Q = b F (paper's
// step response, docs/theory.md section 9). Sun along +z and all vanes face it: each vane pushes
// -2 P A_v along z and the membrane -P; no torque, so the attitude and the loads stay fixed.
TEST(FlexibleSail, SingleModeStepResponse) {
  SyntheticSailParams p = smallParams(1);
  p.omegaMin = p.omegaMax = 0.5;
  const ModalModel model = makeSyntheticSailModel(p);
  SailSystem S(model);
  double Q = -kP * model->Q_hat(0, 2);
  for (int i = 0; i < 4; ++i) Q += model->B_hat(0, 3 * i + 2) * (-2.0 * kP * model->vane_area);
  SimTK::RungeKuttaMersonIntegrator integ(S.system);
  integ.setAccuracy(1e-12);            // absolute on |eta| < 1 (Simbody's z weights are 1)
  integ.setAllowInterpolation(false);  // report states are integrated, not interpolated
  SimTK::TimeStepper ts(S.system, integ);
  ts.initialize(S.state);
  const double w = 0.5;
  double maxErr = 0;
  for (double t = 5; t <= 30; t += 5) {
    ts.stepTo(t);
    const double eta = S.sail.getEta(ts.getState())[0];
    maxErr = std::max(maxErr, std::abs(eta - Q * (1 - std::cos(w * t)) / (w * w)));
  }
  EXPECT_LT(maxErr, 1e-7 * std::abs(2 * Q / (w * w)));
  EXPECT_GT(std::abs(Q), 1e-9) << "the test needs a nonzero modal force";
}

TEST(FlexibleSail, PaperLinearCancelsGyroscopicTorque) {
  SyntheticSailParams p = smallParams(1);
  p.inertiaDiag = Eigen::Vector3d(100.0, 200.0, 300.0);
  const ModalModel model = makeSyntheticSailModel(p);
  for (bool paperLinear : {false, true}) {
    FlexibleSailOptions opt;
    opt.paperLinear = paperLinear;
    opt.vaneForces = opt.membraneSrp = false;
    SailSystem S(model, opt);
    const SimTK::Vec3 w0_B(0.01, 0.02, 0.03);
    S.body.setUToFitAngularVelocity(S.state, w0_B);  // identity attitude: B = G
    SimTK::RungeKuttaMersonIntegrator integ(S.system);
    integ.setAccuracy(1e-10);
    SimTK::TimeStepper ts(S.system, integ);
    ts.initialize(S.state);
    ts.stepTo(50.0);
    const SimTK::State& s = ts.getState();
    const SimTK::Vec3 w_B = ~S.body.getBodyRotation(s) * S.body.getBodyAngularVelocity(s);
    if (paperLinear)
      EXPECT_LT((w_B - w0_B).norm(), 1e-9) << "J w' = 0: body rates constant";
    else
      EXPECT_GT((w_B - w0_B).norm(), 1e-3) << "Euler's equations change the body rates";
  }
}

TEST(FlexibleSail, OutputsAgreeWithSimbodyAndDefinitions) {
  const ModalModel model = makeSyntheticSailModel(smallParams(4));
  SailSystem S(model);
  const SimTK::Rotation rot_IB(SimTK::BodyRotationSequence, 0.3, SimTK::XAxis, -0.4, SimTK::YAxis,
                               0.5, SimTK::ZAxis);
  S.body.setQToFitTransform(S.state, SimTK::Transform(rot_IB, SimTK::Vec3(1, 2, 3)));
  S.body.setUToFitVelocity(
      S.state, SimTK::SpatialVec(SimTK::Vec3(1e-3, -2e-3, 5e-4), SimTK::Vec3(0.1, 0.2, -0.3)));
  Eigen::VectorXd eta(4), etaDot(4);
  eta << 0.2, -0.1, 0.3, 0.05;
  etaDot << 0.01, 0.0, -0.02, 0.03;
  S.sail.setEta(S.state, eta);
  S.sail.setEtaDot(S.state, etaDot);
  EXPECT_THROW(S.sail.calcOutputs(S.state), std::logic_error);  // not realized: a caller's bug
  S.system.realize(S.state, SimTK::Stage::Velocity);
  const SailOutputs o = S.sail.calcOutputs(S.state);

  EXPECT_NEAR((o.euler123 - Eigen::Vector3d(0.3, -0.4, 0.5)).norm(), 0.0, 1e-14);
  const Eigen::Quaterniond q(o.q_IB[0], o.q_IB[1], o.q_IB[2], o.q_IB[3]);
  const Eigen::Matrix3d R_IB = q.toRotationMatrix();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(R_IB(i, j), rot_IB[i][j], 1e-14);
  EXPECT_NEAR((o.p_IB_I - Eigen::Vector3d(1, 2, 3)).norm(), 0.0, 1e-14);
  EXPECT_NEAR((R_IB * o.v_IB_B - Eigen::Vector3d(0.1, 0.2, -0.3)).norm(), 0.0, 1e-14);
  EXPECT_NEAR((R_IB * o.w_IB_B - Eigen::Vector3d(1e-3, -2e-3, 5e-4)).norm(), 0.0, 1e-16);
  EXPECT_NEAR(o.rigidKinetic, S.matter.calcKineticEnergy(S.state), 1e-14 * o.rigidKinetic);
  const SimTK::SpatialVec H = S.matter.calcSystemCentralMomentum(S.state);
  EXPECT_NEAR((o.H_I - toEigen(H[0])).norm(), 0.0, 1e-10);
  EXPECT_NEAR(o.modalKinetic, 0.5 * etaDot.squaredNorm(), 1e-16);
  EXPECT_NEAR(o.modalStrain, 0.5 * (model->omega.array().square() * eta.array().square()).sum(),
              1e-16);
  EXPECT_NEAR((o.u_b1_B - model->S_b1_tip * eta).norm(), 0.0, 1e-16);
  EXPECT_NEAR((o.ud_s1_B - model->S_s1 * etaDot).norm(), 0.0, 1e-16);
  EXPECT_NEAR((o.theta_hub_B - model->S_Theta * eta).norm(), 0.0, 1e-16);
  // All eight modal output rows (computed as one stacked product inside the plugin).
  EXPECT_NEAR((o.u_hub_B - model->S_U * eta).norm(), 0.0, 1e-16);
  EXPECT_NEAR((o.ud_hub_B - model->S_U * etaDot).norm(), 0.0, 1e-16);
  EXPECT_NEAR((o.w_hub_B - model->S_Theta * etaDot).norm(), 0.0, 1e-16);
  EXPECT_NEAR((o.ud_b1_B - model->S_b1_tip * etaDot).norm(), 0.0, 1e-16);
  EXPECT_NEAR((o.u_s1_B - model->S_s1 * eta).norm(), 0.0, 1e-16);
  // Collocated displacement (Eq. 10) written out: B_U^T R_IB^T p + B_Theta^T 2 eps + B_l^T eta.
  {
    const Eigen::MatrixXd Bl = model.lateralBhat();
    Eigen::Vector3d eps = o.q_IB.tail<3>();
    if (o.q_IB[0] < 0) eps = -eps;
    const Eigen::Matrix<double, 8, 1> y =
        model.lateralBU().transpose() * (R_IB.transpose() * o.p_IB_I) +
        model.lateralBTheta().transpose() * (2.0 * eps) + Bl.transpose() * eta;
    EXPECT_NEAR((o.y - y).norm(), 0.0, 1e-13);
    const Eigen::Matrix<double, 8, 1> yDot = model.lateralBU().transpose() * o.v_IB_B +
                                             model.lateralBTheta().transpose() * o.w_IB_B +
                                             Bl.transpose() * etaDot;
    EXPECT_NEAR((o.yDot - yDot).norm(), 0.0, 1e-14);
  }
  // The rigid part alone (what the controllers read) is the same numbers.
  {
    const SailOutputs r = S.sail.calcRigidOutputs(S.state);
    EXPECT_EQ(r.time, o.time);
    EXPECT_EQ(r.q_IB, o.q_IB);
    EXPECT_EQ(r.w_IB_B, o.w_IB_B);
    EXPECT_EQ(r.v_IB_B, o.v_IB_B);
    EXPECT_EQ(r.p_IB_I, o.p_IB_I);
    EXPECT_EQ(r.euler123, o.euler123);
    EXPECT_EQ(r.s_B, o.s_B);
    EXPECT_EQ(r.H_I, o.H_I);
    EXPECT_EQ(r.rigidKinetic, o.rigidKinetic);
    EXPECT_EQ(r.vaneForces_K, o.vaneForces_K);
    EXPECT_EQ(r.force_B, o.force_B);
    EXPECT_EQ(r.torque_B, o.torque_B);
    EXPECT_EQ(r.alpha, o.alpha);
    EXPECT_EQ(r.zCommanded, o.zCommanded);
  }
  // Total b1-tip velocity: rigid v + w x p plus the elastic rate.
  const Eigen::Vector3d p_b1 = model->p_tip_B.row(0).transpose() + o.u_b1_B;
  EXPECT_NEAR((o.v_b1_B - (o.v_IB_B + o.w_IB_B.cross(p_b1) + model->S_b1_tip * etaDot)).norm(), 0.0,
              1e-14);
  // Collocated rate (Eq. 17); for boom 1 the f2, f3 columns read the tip's y, z velocity.
  const Eigen::Vector3d v_tip1 =
      o.v_IB_B + o.w_IB_B.cross(model->p_tip_B.row(0).transpose()) + model->S_b1_tip * etaDot;
  EXPECT_NEAR(o.yDot[0], v_tip1.y(), 1e-12);
  EXPECT_NEAR(o.yDot[1], v_tip1.z(), 1e-12);
  EXPECT_NEAR((o.s_B - R_IB.transpose() * Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-15);
}

TEST(FlexibleSail, DeformedNodesAndDecorations) {
  const ModalModel model = makeSyntheticSailModel(smallParams(4));
  FlexibleSailOptions opt;
  opt.decorationScale = 20.0;
  SailSystem S(model, opt);
  Eigen::VectorXd eta(4);
  eta << 1.0, -0.5, 0.3, 0.2;
  S.sail.setEta(S.state, eta);
  VaneAngles a;
  a << 0.2, 0.4, -0.3, 0.1, 0.0, -1.0, 1.2, 0.0;
  S.sail.setVaneAngles(S.state, a);
  S.system.realize(S.state, SimTK::Stage::Position);

  const Eigen::VectorXd disp = model->Phi_nodes * eta;
  const auto nodes = S.sail.calcDeformedNodes_B(S.state, 20.0);
  for (int k = 0; k < model.numNodes(); ++k)
    EXPECT_NEAR(
        (nodes.row(k) - model->nodes.row(k) - 20.0 * disp.segment<3>(3 * k).transpose()).norm(),
        0.0, 1e-12);
  const Eigen::Vector2d range = S.sail.calcOutOfPlaneRange(S.state);
  double zmin = 1e300, zmax = -1e300;
  for (int k = 0; k < model.numNodes(); ++k) {
    zmin = std::min(zmin, disp[3 * k + 2]);
    zmax = std::max(zmax, disp[3 * k + 2]);
  }
  EXPECT_DOUBLE_EQ(range[0], zmin);
  EXPECT_DOUBLE_EQ(range[1], zmax);
  EXPECT_LT(range[0], range[1]);

  SimTK::Array_<SimTK::DecorativeGeometry> geom;
  S.system.calcDecorativeGeometryAndAppend(S.state, SimTK::Stage::Position, geom);
  // Simbody 3.7 does not export DecorativeMesh::isInstanceOf/downcast: visit, as a renderer does.
  struct Collect : SimTK::DecorativeGeometryImplementation {
    std::vector<const SimTK::DecorativeMesh*> meshes;
    std::vector<const SimTK::DecorativeLine*> lines;
    std::vector<const SimTK::DecorativeArrow*> arrows;
    int other = 0;
    void implementPointGeometry(const SimTK::DecorativePoint&) override { ++other; }
    void implementLineGeometry(const SimTK::DecorativeLine& g) override { lines.push_back(&g); }
    void implementBrickGeometry(const SimTK::DecorativeBrick&) override { ++other; }
    void implementCylinderGeometry(const SimTK::DecorativeCylinder&) override { ++other; }
    void implementCircleGeometry(const SimTK::DecorativeCircle&) override { ++other; }
    void implementSphereGeometry(const SimTK::DecorativeSphere&) override { ++other; }
    void implementEllipsoidGeometry(const SimTK::DecorativeEllipsoid&) override { ++other; }
    void implementFrameGeometry(const SimTK::DecorativeFrame&) override { ++other; }
    void implementTextGeometry(const SimTK::DecorativeText&) override { ++other; }
    void implementMeshGeometry(const SimTK::DecorativeMesh& g) override { meshes.push_back(&g); }
    void implementMeshFileGeometry(const SimTK::DecorativeMeshFile&) override { ++other; }
    void implementTorusGeometry(const SimTK::DecorativeTorus&) override { ++other; }
    void implementArrowGeometry(const SimTK::DecorativeArrow& g) override { arrows.push_back(&g); }
    void implementConeGeometry(const SimTK::DecorativeCone&) override { ++other; }
  } seen;
  for (const auto& g : geom) g.implementGeometry(seen);
  const int bodyId = S.body.getMobilizedBodyIndex();
  int membraneFaces = 0, vanes = 0;
  for (const SimTK::DecorativeMesh* g : seen.meshes) {
    const auto& mesh = g->getMesh();
    EXPECT_EQ(g->getBodyId(), bodyId);
    if (g->getIndexOnBody() < kDisplacementColorBands) {
      membraneFaces += mesh.getNumFaces();
      const Eigen::Vector3d c(g->getColor()[0], g->getColor()[1], g->getColor()[2]);
      EXPECT_EQ(c, calcBandColor(g->getIndexOnBody()));
    } else {
      ++vanes;
      const int i = g->getIndexOnBody() - kDisplacementColorBands;
      ASSERT_EQ(mesh.getNumVertices(), 3);
      const Eigen::Vector3d v0 = toEigen(mesh.getVertexPosition(0));
      const Eigen::Vector3d v1 = toEigen(mesh.getVertexPosition(1));
      const Eigen::Vector3d v2 = toEigen(mesh.getVertexPosition(2));
      const Eigen::Vector3d cr = (v1 - v0).cross(v2 - v0);
      EXPECT_NEAR(0.5 * cr.norm(), model->vane_area, 1e-9 * model->vane_area);
      const Eigen::Vector3d n_B = calcR_BK(i + 1) * calcVaneNormal_K(a[2 * i], a[2 * i + 1]);
      EXPECT_NEAR(std::abs(cr.normalized().dot(n_B)), 1.0, 1e-12) << "vane " << i + 1;
      // Right angle at the deformed boom tip (a mesh node), scaled like the membranes.
      double best = 1e300;
      for (int k = 0; k < model.numNodes(); ++k)
        best = std::min(best, (nodes.row(k).transpose() - v0).norm());
      EXPECT_LT(best, 1e-9) << "vane " << i + 1;
      EXPECT_NEAR((v1 - v0).dot(v2 - v0), 0.0, 1e-9 * model->vane_area);
    }
  }
  for (const SimTK::DecorativeLine* g : seen.lines) {
    EXPECT_EQ(g->getLineThickness(), 3);
    EXPECT_EQ(g->getBodyId(), bodyId);
  }
  ASSERT_EQ(seen.arrows.size(), 1u);
  const Eigen::Vector3d dir =
      toEigen(seen.arrows[0]->getEndPoint() - seen.arrows[0]->getStartPoint()).normalized();
  EXPECT_NEAR((dir - S.sail.getSunDirection_B(S.state)).norm(), 0.0, 1e-12);
  EXPECT_EQ(seen.other, 0);
  const int meshes = static_cast<int>(seen.meshes.size());
  const int lines = static_cast<int>(seen.lines.size());
  const int arrows = static_cast<int>(seen.arrows.size());
  EXPECT_EQ(membraneFaces, model->triangles.rows());
  EXPECT_GE(meshes - vanes, 2) << "a deformed membrane spans several colour bands";
  EXPECT_EQ(vanes, 4);
  EXPECT_EQ(lines, model->boom_segments.rows());
  EXPECT_EQ(arrows, 1);
  // Nothing at other stages.
  SimTK::Array_<SimTK::DecorativeGeometry> none;
  S.system.realize(S.state, SimTK::Stage::Dynamics);
  S.system.calcDecorativeGeometryAndAppend(S.state, SimTK::Stage::Dynamics, none);
  EXPECT_TRUE(none.empty());
}

}  // namespace
}  // namespace sail
