// Edge cords (sail description section edge_cord; docs/fem_validation.md "Edge cords"): the
// cable element against a taut string, the option's validation, the pre-stress equilibrium with
// cords, and that a sail without cords is unchanged.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>

#include "sail/fem_export/fem_calculix.h"
#include "sail/fem_export/fem_elements.h"
#include "sail/fem_export/fem_modal.h"
#include "sail/fem_export/fem_structure.h"
#include "sail/fem_export/sail_description.h"
#include "sail/fem_export/sail_fem.h"
#include "sail/geometry/constants.h"

namespace {

// A coarse paper sail (6 divisions, 6 boom elements) with or without cords.
sail::SailDescription smallSail(const std::string& cord_yaml) {
  return sail::parseSailDescription(
      "name: cord_test\nboom: {elements: 6}\nmembrane: {divisions: 6}\n" + cord_yaml,
      "cord_test.yaml");
}

std::string errorOf(const std::string& cord_yaml) {
  try {
    (void)smallSail(cord_yaml);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// Taut string of length L, tension T, mass per length mu, fixed ends, from n cable elements:
// transverse f_k = k / (2 L) sqrt(T / mu) (two polarisations each); axial
// f_k = k / (2 L) sqrt((EA + T) / mu) (the Green-Lagrange geometric stiffness adds T / L along
// the cable too).
TEST(EdgeCord, CableElementsGiveTautStringFrequencies) {
  const double L = 150.0, T = 2.0, EA = 5.1e4, mu = 1.1e-3;
  const int n = 60;
  sail::FeStructure s;
  const Eigen::Vector3d dir = Eigen::Vector3d(1, 1, 0).normalized();  // not along an axis
  for (int k = 0; k <= n; ++k) s.addNode(L * k / n * dir, false);
  for (int k = 0; k < n; ++k) {
    sail::CableElement c;
    c.n1 = k;
    c.n2 = k + 1;
    c.EA = EA;
    c.mu = mu;
    c.tension = T;
    s.addCable(c);
  }
  const Eigen::MatrixXd K = Eigen::MatrixXd(s.assembleStiffness());
  const Eigen::MatrixXd M = Eigen::MatrixXd(s.assembleMass());
  const int nf = 3 * (n - 1);  // ends fixed
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(K.block(3, 3, nf, nf),
                                                               M.block(3, 3, nf, nf));
  ASSERT_EQ(es.info(), Eigen::Success);
  const Eigen::VectorXd f = es.eigenvalues().cwiseSqrt() / (2 * sail::kPi);
  const double f_string = 1.0 / (2 * L) * std::sqrt(T / mu);
  const double f_axial = 1.0 / (2 * L) * std::sqrt((EA + T) / mu);
  // Consistent-mass linear elements converge from above with relative error
  // (k pi h / L)^2 / 24: 2.7e-4 for k = 1 .. 3.7e-3 for k = 4 at n = 60; tolerance 5e-3.
  for (int k = 1; k <= 4; ++k) {
    for (int p = 0; p < 2; ++p) {
      const double fk = f[2 * (k - 1) + p];
      EXPECT_NEAR(fk / (k * f_string), 1.0, 5e-3) << "transverse mode " << k;
      EXPECT_GE(fk, k * f_string * (1 - 1e-12)) << "converges from above";
    }
  }
  // The axial modes lie far above: the lowest one that is not transverse.
  double f_ax = 0;
  for (int i = 0; i < f.size(); ++i) {
    if (f[i] > 0.5 * f_axial) {
      f_ax = f[i];
      break;
    }
  }
  EXPECT_NEAR(f_ax / f_axial, 1.0, 5e-3);
  // Mass: mu L in each direction.
  EXPECT_NEAR(M.block(0, 0, 3 * (n + 1), 3 * (n + 1)).sum() / 3, mu * L, 1e-12 * mu * L);

  // A sliding cord (EA = 0, transverse geometric stiffness only): the same string modes, and
  // no stiffness at all against motion along the cord.
  for (sail::CableElement& c : s.updCables()) {
    c.EA = 0;
    c.sliding = true;
  }
  const Eigen::MatrixXd Ks = Eigen::MatrixXd(s.assembleStiffness());
  Eigen::VectorXd along = Eigen::VectorXd::Zero(Ks.rows());
  for (int k = 0; k <= n; ++k)
    along.segment<3>(3 * k) = std::sin(sail::kPi * k / n) * dir;  // any motion along the cord
  EXPECT_LT((Ks * along).norm(), 1e-12 * T / (L / n));
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> ess(Ks.block(3, 3, nf, nf),
                                                                M.block(3, 3, nf, nf));
  ASSERT_EQ(ess.info(), Eigen::Success);
  int zero = 0;
  for (int i = 0; i < nf; ++i) zero += std::abs(ess.eigenvalues()[i]) < 1e-9;
  EXPECT_EQ(zero, n - 1);  // the axial motions of the n - 1 free nodes
  for (int k = 1; k <= 4; ++k)
    EXPECT_NEAR(
        std::sqrt(ess.eigenvalues()[n - 1 + 2 * (k - 1)]) / (2 * sail::kPi) / (k * f_string), 1.0,
        5e-3)
        << "sliding, transverse mode " << k;
}

TEST(EdgeCord, ValidationNamesFileKeyValueAndRange) {
  std::string e = errorOf("edge_cord: {enabled: true, edges: sideways}\n");
  EXPECT_NE(e.find("cord_test.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("'edge_cord.edges' = 'sideways'"), std::string::npos) << e;
  EXPECT_NE(e.find("valid values outer, all"), std::string::npos) << e;
  e = errorOf("edge_cord: {enabled: true, edges: al}\n");
  EXPECT_NE(e.find("valid values outer, all; did you mean 'all'?"), std::string::npos) << e;
  e = errorOf("edge_cord: {enabled: true, attachment: glued}\n");
  EXPECT_NE(e.find("'edge_cord.attachment' = 'glued'"), std::string::npos) << e;
  EXPECT_NE(e.find("valid values bonded, sliding"), std::string::npos) << e;
  e = errorOf("edge_cord: {enabled: true, tension: -1}\n");
  EXPECT_NE(e.find("'edge_cord.tension' = -1 [N]"), std::string::npos) << e;
  EXPECT_NE(e.find("valid range (0, 1000000]"), std::string::npos) << e;
  e = errorOf("edge_cord: {enabled: true, area: 0}\n");
  EXPECT_NE(e.find("'edge_cord.area' = 0 [m^2]"), std::string::npos) << e;
  e = errorOf("edge_cord: {enabled: true, youngs_modulus: 1e20}\n");
  EXPECT_NE(e.find("'edge_cord.youngs_modulus' = 1e+20 [Pa]"), std::string::npos) << e;
  e = errorOf("edge_cord: {enabled: true, density: abc}\n");
  EXPECT_NE(e.find("'edge_cord.density' = 'abc' [kg/m^3]: not a number"), std::string::npos) << e;
  e = errorOf("edge_cord: {enabled: yes please}\n");
  EXPECT_NE(e.find("'edge_cord.enabled'"), std::string::npos) << e;
  EXPECT_NE(e.find("not a boolean"), std::string::npos) << e;
  e = errorOf("edge_cord: {enabled: true, diameter: 0.001}\n");
  EXPECT_NE(e.find("unknown key 'edge_cord.diameter'"), std::string::npos) << e;
  // A bad value is refused with the cords off as well.
  e = errorOf("edge_cord: {enabled: false, tension: 0}\n");
  EXPECT_NE(e.find("'edge_cord.tension' = 0 [N]"), std::string::npos) << e;
  // Values given are kept; the resolved description records them and reads back.
  const sail::SailDescription s = smallSail(
      "edge_cord: {enabled: true, edges: all, attachment: sliding, tension: 1.25, "
      "area: 2e-6}\n");
  EXPECT_TRUE(s.edge_cord.enabled);
  EXPECT_TRUE(s.edge_cord.allEdges());
  const sail::SailDescription back = sail::parseSailDescription(sail::resolvedSailYaml(s), "r");
  EXPECT_TRUE(back.edge_cord.enabled);
  EXPECT_EQ(back.edge_cord.edges, sail::CordEdges::All);
  EXPECT_EQ(back.edge_cord.attachment, sail::CordAttachment::Sliding);
  EXPECT_EQ(back.edge_cord.tension, 1.25);
  EXPECT_EQ(back.edge_cord.area, 2e-6);
  EXPECT_EQ(back.edge_cord.youngs_modulus, s.edge_cord.youngs_modulus);
  EXPECT_EQ(back.edge_cord.density, s.edge_cord.density);
  EXPECT_TRUE(back.defaults_used.empty() ||
              std::find(back.defaults_used.begin(), back.defaults_used.end(),
                        "edge_cord.tension") == back.defaults_used.end());
}

TEST(EdgeCord, OffLeavesTheModelUnchanged) {
  const sail::SailDescription plain = smallSail("");
  const sail::SailDescription off = smallSail("edge_cord: {enabled: false, tension: 3}\n");
  EXPECT_EQ(sail::resolvedSailYaml(plain), sail::resolvedSailYaml(off));
  EXPECT_EQ(sail::resolvedSailYaml(plain).find("edge_cord"), std::string::npos);
  const sail::SailFem a = sail::buildSailFem(plain), b = sail::buildSailFem(off);
  EXPECT_TRUE(b.structure.cables().empty());
  const sail::SparseMatrixd dK = a.structure.assembleStiffness() - b.structure.assembleStiffness();
  const sail::SparseMatrixd dM = a.structure.assembleMass() - b.structure.assembleMass();
  EXPECT_EQ(dK.norm(), 0.0);
  EXPECT_EQ(dM.norm(), 0.0);
  EXPECT_EQ(a.prestress.boom_axial_force, b.prestress.boom_axial_force);
}

// Force that the rest of the structure must apply at each node for the pre-stress to be in
// equilibrium: the internal forces of the membrane stresses (t A B^T sigma) and of the cord
// tensions (N along the cord), in-plane components.
Eigen::VectorXd requiredNodalForces(const sail::SailFem& f) {
  const sail::FeStructure& s = f.structure;
  Eigen::VectorXd r = Eigen::VectorXd::Zero(2 * s.numNodes());
  for (const sail::MembraneElement& e : s.membranes()) {
    const sail::CstGeometry g = sail::calcCstGeometry(
        s.position(e.n[0]).head<2>(), s.position(e.n[1]).head<2>(), s.position(e.n[2]).head<2>());
    const Eigen::Vector3d sv(e.sigma0(0, 0), e.sigma0(1, 1), e.sigma0(0, 1));
    const Eigen::Matrix<double, 6, 1> fe = e.t * g.area * sail::calcCstB(g).transpose() * sv;
    for (int a = 0; a < 3; ++a) r.segment<2>(2 * e.n[a]) += fe.segment<2>(2 * a);
  }
  for (const sail::CableElement& c : s.cables()) {
    const Eigen::Vector2d d = (s.position(c.n2) - s.position(c.n1)).head<2>().normalized();
    r.segment<2>(2 * c.n1) -= c.tension * d;
    r.segment<2>(2 * c.n2) += c.tension * d;
  }
  return r;
}

void checkEquilibrium(const std::string& edges, const std::string& attachment,
                      size_t cables_per_quadrant) {
  SCOPED_TRACE("edges " + edges + ", " + attachment);
  const double T = 0.8;
  const bool sliding = attachment == "sliding";
  const sail::SailFem f =
      sail::buildSailFem(smallSail("edge_cord: {enabled: true, edges: " + edges +
                                   ", attachment: " + attachment + ", tension: 0.8}\n"));
  const sail::FeStructure& s = f.structure;
  ASSERT_EQ(s.cables().size(), 4 * cables_per_quadrant);
  const double c = f.prestress.c;
  // Expected: at each corner, the corner forces c (v - centroid) of the quadrants meeting there
  // plus the pull T0 of every cord anchored there (along the cord, away from its other end);
  // nothing anywhere else.
  Eigen::VectorXd expected = Eigen::VectorXd::Zero(2 * s.numNodes());
  for (int j = 0; j < 4; ++j) {
    const int corner[3] = {f.hub_node, f.tip_node[j], f.tip_node[(j + 1) % 4]};
    Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
    for (int k : corner) centroid += s.position(k).head<2>() / 3;
    for (int k : corner) expected.segment<2>(2 * k) += c * (s.position(k).head<2>() - centroid);
  }
  // One entry per cord (quadrant, ends): its pre-tension, and its elements' tensions.
  std::map<std::pair<int, std::array<int, 2>>, std::vector<double>> tensions;
  std::map<std::pair<int, std::array<int, 2>>, double> pretension;
  for (size_t k = 0; k < s.cables().size(); ++k) {
    const auto key = std::make_pair(f.cord_quadrant[k], f.cord_ends[k]);
    tensions[key].push_back(s.cables()[k].tension);
    pretension[key] = f.cord_pretension[k];
  }
  ASSERT_EQ(tensions.size(), 4 * (edges == "all" ? 3u : 1u));
  for (const auto& [key, t0] : pretension) {
    const auto [a, b] = key.second;
    const Eigen::Vector2d d = (s.position(b) - s.position(a)).head<2>().normalized();
    expected.segment<2>(2 * a) -= t0 * d;
    expected.segment<2>(2 * b) += t0 * d;
  }
  const Eigen::VectorXd got = requiredNodalForces(f);
  const double scale = expected.cwiseAbs().maxCoeff();
  EXPECT_LT((got - expected).cwiseAbs().maxCoeff(), 1e-9 * scale);
  // Each cord's mean tension is the tension asked for; along the cord it varies by the share
  // of the corner loads it carries (here within 0.2 .. 1.8 T: the 1 mm cord is as stiff as a
  // strip of membrane a tenth of the edge wide).
  for (const auto& [key, t] : tensions) {
    double mean = 0;
    for (double x : t) mean += x / t.size();
    EXPECT_NEAR(mean, T, 1e-12 * T);
    // A sliding cord has the tension T everywhere (the constant-force spring holds it).
    const double band = sliding ? 1e-14 : 0.8;
    EXPECT_GT(*std::min_element(t.begin(), t.end()), (1 - band) * T);
    EXPECT_LT(*std::max_element(t.begin(), t.end()), (1 + band) * T);
  }
  // The booms take the corner loads and the cord pre-tensions: minus the load on the tip,
  // along boom i, is the axial force of each of its elements.
  const int nb = f.sail.boom.elements;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d d = f.boom_dir[i].head<2>();
    const double tip_pull = expected.segment<2>(2 * f.tip_node[i]).dot(d);
    for (int k = 0; k < nb; ++k)
      EXPECT_NEAR(s.beams()[i * nb + k].axial_force, -tip_pull, 1e-9 * std::abs(tip_pull))
          << "boom " << i + 1 << " element " << k;
  }
  // A self-equilibrated pre-stress leaves the six rigid motions without stiffness.
  const Eigen::MatrixXd R = s.calcRigidModes(Eigen::Vector3d::Zero());
  const sail::SparseMatrixd K = s.assembleStiffness();
  const Eigen::MatrixXd KR = K * R;
  const double k_scale = (K.cwiseAbs() * R.cwiseAbs()).cwiseAbs().maxCoeff();
  EXPECT_LT(KR.cwiseAbs().maxCoeff(), 1e-9 * k_scale);
}

TEST(EdgeCord, PrestressIsInEquilibriumOuterEdges) { checkEquilibrium("outer", "bonded", 6); }
TEST(EdgeCord, PrestressIsInEquilibriumAllEdges) { checkEquilibrium("all", "bonded", 18); }
TEST(EdgeCord, PrestressIsInEquilibriumSliding) { checkEquilibrium("outer", "sliding", 6); }

// A sliding cord takes none of the corner loads: the membrane stress is that of the sail
// without cords, to round-off.
TEST(EdgeCord, SlidingCordLeavesTheMembraneStress) {
  const sail::SailFem a = sail::buildSailFem(smallSail(""));
  const sail::SailFem b = sail::buildSailFem(
      smallSail("edge_cord: {enabled: true, edges: all, attachment: sliding, tension: 0.8}\n"));
  ASSERT_EQ(a.structure.membranes().size(), b.structure.membranes().size());
  double worst = 0;
  for (size_t k = 0; k < a.structure.membranes().size(); ++k)
    worst = std::max(worst, (a.structure.membranes()[k].sigma0 - b.structure.membranes()[k].sigma0)
                                .cwiseAbs()
                                .maxCoeff());
  EXPECT_LT(worst, 1e-9 * a.sail.centroid_von_mises);
}

TEST(EdgeCord, MassGrowsByTheCordsAndTheModelExports) {
  const sail::SailDescription plain = smallSail("");
  const sail::SailDescription with = smallSail("edge_cord: {enabled: true, tension: 0.8}\n");
  const sail::SailFem a = sail::buildSailFem(plain), b = sail::buildSailFem(with);
  const double m_a = sail::calcRigidBodyProperties(a.structure, a.structure.assembleMass()).mass;
  const double m_b = sail::calcRigidBodyProperties(b.structure, b.structure.assembleMass()).mass;
  // Four outer edges of length side.
  const double cords = 4 * with.side * with.edge_cord.density * with.edge_cord.area;
  EXPECT_NEAR(m_b - m_a, cords, 1e-9 * m_a);
  sail::ExportOptions opt;
  opt.modes = 10;
  const sail::SailModalExport ex = sail::exportSailModalModel(b, opt);
  EXPECT_EQ(ex.data.omega.size(), 10);
  EXPECT_NE(ex.data.sail_resolved.find("edge_cord"), std::string::npos);
  EXPECT_LT(ex.report.max_rigid_residual, 1e-6);
  // The cords stiffen the free edges: no elastic mode falls.
  const sail::SailModalExport ex0 = sail::exportSailModalModel(a, opt);
  for (int k = 0; k < 10; ++k) EXPECT_GT(ex.data.omega[k], ex0.data.omega[k] * (1 - 5e-3)) << k;
}

TEST(EdgeCord, CalculixDeckRefusesCords) {
  const sail::SailFem f = sail::buildSailFem(smallSail("edge_cord: {enabled: true}\n"));
  try {
    (void)sail::writeCalculixDeck(f, sail::CalculixDeckOptions{});
    FAIL() << "expected the deck writer to refuse cords";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'edge_cord.enabled' = true"), std::string::npos)
        << e.what();
  }
}

}  // namespace
