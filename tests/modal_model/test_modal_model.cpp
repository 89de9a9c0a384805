// Tests of modal_model.cpp: Eq. 19 and the identities of docs/theory.md section 3, the lateral
// views, truncation and every validation rule (one test per rule, message checked).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "model_factory.h"
#include "sail/modal_model/modal_model.h"

namespace sail {
namespace {

using test::kBoomLength;
using test::makeModelData;
using ::testing::AllOf;
using ::testing::HasSubstr;

const double kNaN = std::numeric_limits<double>::quiet_NaN();

/// The matrix pattern of docs/theory.md section 3: B_Theta_l = L_b * P.
Matrix3x8 designPattern() {
  Matrix3x8 P;
  P << 0, 0, 0, 1, 0, 0, 0, -1,  //
      0, -1, 0, 0, 0, 1, 0, 0,   //
      1, 0, 1, 0, 1, 0, 1, 0;
  return P;
}

TEST(ModalModel, KFrameBThetaMatchesDesignSection3) {
  // The factory builds B_Theta from tips and K-frames; docs/theory.md section 3 states the result.
  const ModalModel m = ModalModel::fromData(makeModelData());
  const Matrix3x8 expected = kBoomLength * designPattern();
  EXPECT_LE((m.lateralBTheta() - expected).cwiseAbs().maxCoeff(), 1e-12 * kBoomLength);
}

TEST(ModalModel, CalcRReproducesEq19) {
  // Eq. 19 with L_b = 150/sqrt(2): R = 1/(4 L_b) [[0,0,0,2,0,0,0,-2],[0,-2,0,0,0,2,0,0],
  // [1,0,1,0,1,0,1,0]]. Built from the exact pattern, so only round-off separates the two:
  // tolerance 4 ulp of the largest entry 1/(2 L_b).
  Matrix3x8 Eq19;
  Eq19 << 0, 0, 0, 2, 0, 0, 0, -2,  //
      0, -2, 0, 0, 0, 2, 0, 0,      //
      1, 0, 1, 0, 1, 0, 1, 0;
  Eq19 /= 4 * kBoomLength;
  const Matrix3x8 R = calcR(kBoomLength * designPattern());
  const double tol = 4 * std::numeric_limits<double>::epsilon() / (2 * kBoomLength);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 8; ++c)
      EXPECT_NEAR(R(r, c), Eq19(r, c), tol) << "R(" << r << "," << c << ")";
}

TEST(ModalModel, RIdentitiesOfDesignSection3) {
  // R B_Theta_l^T = I (R is a left inverse), F = R^T gives forces whose torque B_Theta_l F T
  // is T (Eq. 21), and R B_U_l^T = 0 (lateral forces chosen by R produce no net force).
  const ModalModel m = ModalModel::fromData(makeModelData());
  const Matrix3x8 R = m->R;
  EXPECT_LE((R * m.lateralBTheta().transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(),
            1e-14);
  const Eigen::Vector3d T(0.3, -0.7, 0.11);  // [N m]
  const Eigen::Matrix<double, 8, 1> z = R.transpose() * T;
  EXPECT_LE((m.lateralBTheta() * z - T).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LE((R * m.lateralBU().transpose()).cwiseAbs().maxCoeff(), 1e-16);
}

TEST(ModalModel, CalcRRejectsSingularInput) {
  Matrix3x8 B = kBoomLength * designPattern();
  B.row(2).setZero();  // no torque about x3 possible
  EXPECT_THAT([&] { calcR(B); },
              testing::ThrowsMessage<std::invalid_argument>(HasSubstr("singular")));
}

TEST(ModalModel, LateralViewsSelectColumns) {
  const ModalModelData d = makeModelData();
  const ModalModel m = ModalModel::fromData(d);
  const Eigen::MatrixXd Bl = m.lateralBhat();
  ASSERT_EQ(Bl.rows(), 5);
  ASSERT_EQ(Bl.cols(), 8);
  const int lateral[8] = {1, 2, 4,  5,
                          7, 8, 10, 11};  // (f2, f3) of each vane, docs/theory.md section 5
  for (int j = 0; j < 8; ++j) {
    EXPECT_EQ(Bl.col(j), d.B_hat.col(lateral[j])) << j;
    EXPECT_EQ(m.lateralBU().col(j), d.B_U.col(lateral[j])) << j;
    EXPECT_EQ(m.lateralBTheta().col(j), d.B_Theta.col(lateral[j])) << j;
  }
}

TEST(ModalModel, FromDataNormalisesOptionalFields) {
  ModalModelData d = makeModelData();
  d.zeta.resize(0);
  d.mode_character.clear();
  const ModalModel m = ModalModel::fromData(d, "mem");
  EXPECT_EQ(m->zeta, Eigen::VectorXd::Zero(5));
  EXPECT_EQ(m->mode_character, std::vector<std::string>(5, "unknown"));
  EXPECT_EQ(m.source(), "mem");
  EXPECT_EQ(m.numModes(), 5);
  EXPECT_EQ(m.numNodes(), 9);
}

TEST(ModalModel, CopiesShareImmutableData) {
  const ModalModel a = ModalModel::fromData(makeModelData());
  const ModalModel b = a;
  EXPECT_EQ(&a.data(), &b.data());
}

TEST(ModalModel, TruncatedKeepsLeadingModes) {
  const ModalModelData d = makeModelData(5);
  const ModalModel full = ModalModel::fromData(d, "src");
  const ModalModel t = full.truncated(3);
  EXPECT_EQ(t.numModes(), 3);
  EXPECT_EQ(t.source(), "src");
  EXPECT_EQ(t->omega, d.omega.head(3));
  EXPECT_EQ(t->zeta, d.zeta.head(3));
  EXPECT_EQ(t->mode_character,
            std::vector<std::string>(d.mode_character.begin(), d.mode_character.begin() + 3));
  EXPECT_EQ(t->B_hat, d.B_hat.topRows(3));
  EXPECT_EQ(t->Q_hat, d.Q_hat.topRows(3));
  EXPECT_EQ(t->S_U, d.S_U.leftCols(3));
  EXPECT_EQ(t->S_Theta, d.S_Theta.leftCols(3));
  EXPECT_EQ(t->S_b1_tip, d.S_b1_tip.leftCols(3));
  EXPECT_EQ(t->S_s1, d.S_s1.leftCols(3));
  EXPECT_EQ(t->Phi_nodes, d.Phi_nodes.leftCols(3));
  // Mode-independent data is untouched.
  EXPECT_EQ(t->mass, d.mass);
  EXPECT_EQ(t->inertia, d.inertia);
  EXPECT_EQ(t->B_U, d.B_U);
  EXPECT_EQ(t->B_Theta, d.B_Theta);
  EXPECT_EQ(t->R, d.R);
  EXPECT_EQ(t->nodes, d.nodes);
  EXPECT_EQ(t->triangles, d.triangles);
  EXPECT_EQ(t->boom_segments, d.boom_segments);
  EXPECT_EQ(t->sail_parameters, d.sail_parameters);
  // The original is unchanged (immutable value).
  EXPECT_EQ(full.numModes(), 5);
  EXPECT_EQ(full.truncated(5)->B_hat, d.B_hat);
}

TEST(ModalModel, TruncatedKeepsTheLeadingModesOfTheConvergenceVerdict) {
  ModalModelData d = makeModelData(5);
  d.convergence = test::makeConvergence(5);
  const ModalModel t = ModalModel::fromData(d).truncated(3);
  ASSERT_TRUE(t->convergence.has_value());
  const ModeConvergence &c = *t->convergence, &full = *d.convergence;
  EXPECT_EQ(c.converged, full.converged.head(3));
  EXPECT_EQ(c.relative_change, full.relative_change.head(3));
  EXPECT_EQ(c.extrapolated_error, full.extrapolated_error.head(3));
  EXPECT_EQ(c.observed_order, full.observed_order.head(3));
  EXPECT_EQ(c.subspace_mac, full.subspace_mac.head(3));
  EXPECT_EQ(c.frequency, full.frequency.topRows(3));
  EXPECT_EQ(c.mesh_parameter, full.mesh_parameter);  // the levels stay
  EXPECT_EQ(c.family, full.family);
  EXPECT_EQ(ModalModel::fromData(d).truncated(0)->convergence->converged.size(), 0);
}

TEST(ModalModel, TruncatedRejectsBadCount) {
  const ModalModel m = ModalModel::fromData(makeModelData(5), "src");
  EXPECT_THAT([&] { m.truncated(-1); },
              testing::ThrowsMessage<std::invalid_argument>(
                  AllOf(HasSubstr("src"), HasSubstr("got -1"), HasSubstr("expected 0..5"))));
  EXPECT_EQ(m.truncated(0).numModes(), 0);  // rigid body only (issue 10 item 12)
  EXPECT_THAT([&] { m.truncated(6); },
              testing::ThrowsMessage<std::invalid_argument>(HasSubstr("got 6")));
}

TEST(ModalModel, ValidationToleratesRoundOff) {
  // Just inside the two relative tolerances (1e-9): accepted.
  ModalModelData d = makeModelData();
  d.inertia(0, 1) += 1e-11 * d.inertia.maxCoeff();
  d.R(0, 3) *= 1 + 1e-11;
  EXPECT_NO_THROW(ModalModel::fromData(d));
}

TEST(ModalModel, ValidationAcceptsZeroModesAndNoMesh) {
  // A rigid-body-only model (N = 0) without a mesh is valid; the plugin may use it.
  ModalModelData d = makeModelData(0);
  d.nodes.resize(0, 3);
  d.Phi_nodes.resize(0, 0);
  d.triangles.resize(0, 3);
  d.triangle_quadrant.resize(0);
  d.boom_segments.resize(0, 2);
  const ModalModel m = ModalModel::fromData(d);
  EXPECT_EQ(m.numModes(), 0);
  EXPECT_EQ(m.lateralBhat().rows(), 0);
}

// ----- one test per validation rule --------------------------------------------------------

struct Rule {
  std::string name;                             // test name
  std::function<void(ModalModelData&)> break_;  // makes the model violate one rule
  std::vector<std::string> message;             // substrings the message must contain
};

void PrintTo(const Rule& r, std::ostream* os) { *os << r.name; }

class ValidationRule : public ::testing::TestWithParam<Rule> {};

TEST_P(ValidationRule, ThrowsNamingSourceDatasetAndValue) {
  ModalModelData d = makeModelData();
  ASSERT_NO_THROW(validateModalModel(d, "model.h5"));
  GetParam().break_(d);
  try {
    validateModalModel(d, "model.h5");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_THAT(msg, HasSubstr("model.h5: dataset '"));
    for (const std::string& s : GetParam().message) EXPECT_THAT(msg, HasSubstr(s));
  }
}

const std::vector<Rule> kRules = {
    {"MassZero", [](auto& d) { d.mass = 0; }, {"'mass'", "not positive", "= 0", "> 0"}},
    {"MassNaN", [](auto& d) { d.mass = kNaN; }, {"'mass'", "= nan"}},
    {"InertiaNaN", [](auto& d) { d.inertia(2, 1) = kNaN; }, {"'inertia'", "[2,1]", "= nan"}},
    {"InertiaAsymmetric",
     [](auto& d) { d.inertia(0, 2) += 1.0; },
     {"'inertia'", "not symmetric", "= max |J - J^T| = 1"}},
    {"InertiaIndefinite",
     [](auto& d) { d.inertia = Eigen::Vector3d(2.0, 1.0, -3.0).asDiagonal(); },
     {"'inertia'", "not positive definite", "= smallest eigenvalue -3", "> 0"}},
    {"OmegaZero", [](auto& d) { d.omega[0] = 0; }, {"'omega'", "element 0 not positive", "= 0"}},
    {"OmegaNaN", [](auto& d) { d.omega[4] = kNaN; }, {"'omega'", "[4,0]", "= nan"}},
    {"OmegaDescending",
     [](auto& d) { d.omega[3] = 0.5 * d.omega[2]; },
     {"'omega'", "not ascending at element 3"}},
    {"ZetaNegative", [](auto& d) { d.zeta[1] = -0.5; }, {"'zeta'", "element 1 negative", "= -0.5"}},
    {"ZetaSize",
     [](auto& d) { d.zeta.conservativeResize(4); },
     {"'zeta'", "wrong size", "= (4)", "expected (5)"}},
    {"ZetaNaN", [](auto& d) { d.zeta[0] = kNaN; }, {"'zeta'", "= nan"}},
    {"ModeCharacterSize",
     [](auto& d) { d.mode_character.pop_back(); },
     {"'mode_character'", "= (4)", "expected (5)"}},
    {"BUInfinite",
     [](auto& d) { d.B_U(1, 7) = std::numeric_limits<double>::infinity(); },
     {"'B_U'", "[1,7]", "= inf"}},
    {"BThetaNaN", [](auto& d) { d.B_Theta(0, 0) = kNaN; }, {"'B_Theta'", "= nan"}},
    {"BThetaSingular",
     [](auto& d) { d.B_Theta.setZero(); },
     {"'B_Theta'", "R (Eq. 19)", "singular", "= rank 0", "expected rank 3"}},
    {"BhatShape",
     [](auto& d) { d.B_hat.conservativeResize(5, 11); },
     {"'B_hat'", "wrong shape", "= (5 x 11)", "expected (5 x 12)"}},
    {"BhatNaN", [](auto& d) { d.B_hat(3, 9) = kNaN; }, {"'B_hat'", "[3,9]", "= nan"}},
    {"LateralColumnOutOfRange",
     [](auto& d) { d.lateral_columns[3] = 12; },
     {"'lateral_columns'", "out of range at [3]", "= 12", "expected 0..11"}},
    {"LateralColumnNegative",
     [](auto& d) { d.lateral_columns[0] = -1; },
     {"'lateral_columns'", "= -1"}},
    {"LateralColumnRepeated",
     [](auto& d) { d.lateral_columns[1] = d.lateral_columns[0]; },
     {"'lateral_columns'", "repeated", "= 1"}},
    {"RInconsistent",
     [](auto& d) { d.R(2, 0) += 1e-6; },
     {"'R'", "inconsistent", "Eq. 19", "= max deviation "}},
    {"RNaN", [](auto& d) { d.R(0, 0) = kNaN; }, {"'R'", "= nan"}},
    {"QhatShape",
     [](auto& d) { d.Q_hat.conservativeResize(5, 2); },
     {"'Q_hat'", "= (5 x 2)", "expected (5 x 3)"}},
    {"QhatNaN", [](auto& d) { d.Q_hat(0, 2) = kNaN; }, {"'Q_hat'", "= nan"}},
    {"AreaZero", [](auto& d) { d.area = 0; }, {"'area'", "not positive", "= 0"}},
    {"AreaFirstMomentNaN",
     [](auto& d) { d.area_first_moment[1] = kNaN; },
     {"'area_first_moment'", "= nan"}},
    {"SUShape",
     [](auto& d) { d.S_U.conservativeResize(3, 6); },
     {"'S_U'", "= (3 x 6)", "expected (3 x 5)"}},
    {"SThetaShape",
     [](auto& d) { d.S_Theta.conservativeResize(2, 5); },
     {"'S_Theta'", "= (2 x 5)", "expected (3 x 5)"}},
    {"Sb1TipShape",
     [](auto& d) { d.S_b1_tip.resize(0, 0); },
     {"'S_b1_tip'", "= (0 x 0)", "expected (3 x 5)"}},
    {"Ss1NaN", [](auto& d) { d.S_s1(2, 4) = kNaN; }, {"'S_s1'", "= nan"}},
    {"TipNaN", [](auto& d) { d.p_tip_B(3, 0) = kNaN; }, {"'p_tip_B'", "= nan"}},
    {"S1NaN", [](auto& d) { d.p_s1_B[2] = kNaN; }, {"'p_s1_B'", "= nan"}},
    {"BoomLengthNegative", [](auto& d) { d.boom_length = -1; }, {"'boom_length'", "= -1", "> 0"}},
    {"VaneAreaZero", [](auto& d) { d.vane_area = 0; }, {"'vane_area'", "= 0", "> 0"}},
    {"NodesNaN", [](auto& d) { d.nodes(8, 2) = kNaN; }, {"'nodes'", "[8,2]", "= nan"}},
    {"PhiNodesShape",
     [](auto& d) { d.Phi_nodes.conservativeResize(26, 5); },
     {"'Phi_nodes'", "= (26 x 5)", "expected (27 x 5)"}},
    {"PhiNodesNaN", [](auto& d) { d.Phi_nodes(26, 4) = kNaN; }, {"'Phi_nodes'", "= nan"}},
    {"TriangleIndexTooLarge",
     [](auto& d) { d.triangles(2, 1) = 9; },
     {"'triangles'", "[2,1]", "= 9", "expected 0..8 (9 nodes)"}},
    {"TriangleIndexNegative", [](auto& d) { d.triangles(0, 0) = -1; }, {"'triangles'", "= -1"}},
    {"BoomSegmentIndex",
     [](auto& d) { d.boom_segments(7, 1) = 100; },
     {"'boom_segments'", "[7,1]", "= 100", "expected 0..8"}},
    {"TriangleQuadrantRange",
     [](auto& d) { d.triangle_quadrant[2] = 5; },
     {"'triangle_quadrant'", "= 5", "expected 1..4"}},
    {"TriangleQuadrantZero",
     [](auto& d) { d.triangle_quadrant[0] = 0; },
     {"'triangle_quadrant'", "= 0", "expected 1..4"}},
    {"TriangleQuadrantSize",
     [](auto& d) { d.triangle_quadrant.conservativeResize(3); },
     {"'triangle_quadrant'", "= (3)", "expected (4)"}},
};

// The optional mesh-convergence verdict (group /convergence), present in these cases.
ModalModelData& withVerdict(ModalModelData& d) {
  d.convergence = test::makeConvergence(static_cast<int>(d.omega.size()));
  return d;
}

const std::vector<Rule> kConvergenceRules = {
    {"ConvergedSize",
     [](auto& d) { withVerdict(d).convergence->converged.conservativeResize(4); },
     {"'convergence/converged'", "= (4 x 1)", "expected (5 x 1)"}},
    {"ConvergedNotAFlag",
     [](auto& d) { withVerdict(d).convergence->converged[1] = 2; },
     {"'convergence/converged'", "= 2", "expected 0 or 1"}},
    {"ConvergedWithoutMeasurement",
     [](auto& d) {
       withVerdict(d).convergence->converged[4] = 1;  // its values are NaN
     },
     {"'convergence/converged'", "element 4", "NaN", "measured values"}},
    {"SubspaceMacAboveOne",
     [](auto& d) { withVerdict(d).convergence->subspace_mac[0] = 1.5; },
     {"'convergence/subspace_mac'", "= 1.5", "[0, 1]"}},
    {"ExtrapolatedErrorNegative",
     [](auto& d) { withVerdict(d).convergence->extrapolated_error[2] = -0.1; },
     {"'convergence/extrapolated_error'", "= -0.1"}},
    {"FrequencyShape",
     [](auto& d) { withVerdict(d).convergence->frequency.conservativeResize(5, 2); },
     {"'convergence/frequency'", "= (5 x 2)", "expected (5 x 3)"}},
    {"OneLevel",
     [](auto& d) { withVerdict(d).convergence->mesh_parameter.conservativeResize(1); },
     {"'convergence/mesh_parameter'", "= (1)", "expected (2) or (3)"}},
    {"LevelNotPositive",
     [](auto& d) { withVerdict(d).convergence->mesh_parameter[1] = 0; },
     {"'convergence/mesh_parameter'", "not positive"}},
    {"UnknownFamily",
     [](auto& d) { withVerdict(d).convergence->family = "curved"; },
     {"'convergence/family'", "= 'curved'", "'straight' or 'scalloped'"}},
};

INSTANTIATE_TEST_SUITE_P(ConvergenceRules, ValidationRule, ::testing::ValuesIn(kConvergenceRules),
                         [](const auto& info) { return info.param.name; });

INSTANTIATE_TEST_SUITE_P(AllRules, ValidationRule, ::testing::ValuesIn(kRules),
                         [](const auto& info) { return info.param.name; });

TEST(ModalModel, FromDataValidates) {
  ModalModelData d = makeModelData();
  d.mass = -2;
  EXPECT_THAT([&] { ModalModel::fromData(d, "sail_model.h5"); },
              testing::ThrowsMessage<std::invalid_argument>(
                  HasSubstr("sail_model.h5: dataset 'mass' = -2: not positive, expected > 0")));
}

}  // namespace
}  // namespace sail
