// The scalloped sail family (docs/fem_model.md, "Two sail families"): arc geometry against
// closed forms, the description's checks, the gmsh mesh, and the imposed pre-stress against the
// exact solution (uniform sigma, cord tension sigma t R, self-equilibrated structure).
#include <gtest/gtest.h>

#include <Eigen/SparseCholesky>
#include <cmath>
#include <iostream>
#include <map>
#include <string>

#include "sail/common/errors.h"
#include "sail/fem_export/fem_elements.h"
#include "sail/fem_export/fem_modal.h"
#include "sail/fem_export/sail_fem.h"
#include "sail/fem_export/scallop.h"
#include "sail/geometry/constants.h"

namespace sail {
namespace {

constexpr double kPiT = 3.14159265358979323846;

/// The shipped 150 m scalloped sail at a coarser mesh (the physics is the same at any h).
std::string scallopedYaml(
    const std::string& extra_scallop = "", double h = 8.0,
    const std::string& sags = "  boom_sag_ratio: 0.03\n  outer_sag_ratio: 0.05\n") {
  return "name: t\nmembrane:\n  edges: scalloped\n  element_size: " + std::to_string(h) +
         "\nscallop:\n" + sags + extra_scallop;
}

SailDescription scalloped(const std::string& extra = "  stress: 1000\n", double h = 8.0) {
  return parseSailDescription(scallopedYaml(extra, h), "t.yaml");
}

std::string errorOf(const std::string& yaml) {
  try {
    parseSailDescription(yaml, "bad.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ScallopGeometry, ArcMatchesClosedForms) {
  const Eigen::Vector2d a(0, 0), b(100, 0);
  const EdgeArc e = makeEdgeArc(a, b, 0.05, false);
  // R = (c^2/4 + s^2) / (2 s) with s = 5 m: 252.5 m; centre below the chord (right of a -> b).
  EXPECT_NEAR(e.radius, (2500.0 + 25.0) / 10.0, 1e-12);
  EXPECT_NEAR((a - e.center).norm(), e.radius, 1e-9);
  EXPECT_NEAR((b - e.center).norm(), e.radius, 1e-9);
  EXPECT_LT(e.center.y(), 0);
  // The arc's middle sags 5 m to the left of a -> b (+y), into the quadrant.
  EXPECT_NEAR(e.point(0.5).x(), 50.0, 1e-9);
  EXPECT_NEAR(e.point(0.5).y(), 5.0, 1e-9);
  EXPECT_NEAR(std::sin(e.half_angle), 50.0 / e.radius, 1e-14);
  // Tangents are perpendicular to the radius and point along the arc, away from the chord.
  EXPECT_NEAR(e.tangentAtStart().dot(a - e.center), 0, 1e-9);
  EXPECT_NEAR(std::atan2(e.tangentAtStart().y(), e.tangentAtStart().x()), e.half_angle, 1e-12);
  EXPECT_NEAR(std::atan2(e.tangentAtEnd().y(), e.tangentAtEnd().x()), kPiT - e.half_angle, 1e-12);
  EXPECT_NEAR(e.length(), 2 * e.radius * std::asin(50.0 / e.radius), 1e-9);
}

TEST(ScallopGeometry, LoadsMatchAnIndependentFormula) {
  const SailDescription s = scalloped();
  const ScallopLoads l = calcScallopLoads(s);
  const double t = s.membrane.thickness, sigma = 1000, Lb = s.boomLength();
  auto radius = [](double c, double r) { return c * (0.25 + r * r) / (2 * r); };
  const double Rb = radius(Lb, 0.03), Ro = radius(s.side, 0.05);
  EXPECT_NEAR(l.outer_cord_tension, sigma * t * Ro, 1e-12);
  EXPECT_NEAR(l.boom_cord_tension, sigma * t * Rb, 1e-12);
  // Each boom: two quadrants, each pulling its tip along both arcs' tangents, which leave the
  // tip at half_angle from the chords (the boom itself, and the outer edge at 45 deg).
  const double ab = std::asin(Lb / (2 * Rb)), ao = std::asin(s.side / (2 * Ro));
  const double P = 2 * (sigma * t * Rb * std::cos(ab) + sigma * t * Ro * std::cos(kPiT / 4 - ao));
  EXPECT_NEAR(l.boom_compression, P, 1e-12 * P);
  EXPECT_NEAR(l.tip_corner_angle, kPiT / 4 - ab - ao, 1e-14);
  // Area: the quadrant polygon through many points of its arcs (shoelace), times four.
  const std::array<EdgeArc, 3> arcs = calcQuadrantArcs(s);
  double area2 = 0;
  const int n = 20000;
  for (const EdgeArc& e : arcs)
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector2d p = e.point(double(k) / n), q = e.point(double(k + 1) / n);
      area2 += p.x() * q.y() - p.y() * q.x();
    }
  EXPECT_NEAR(l.membrane_area, 4 * 0.5 * area2, 1e-6 * l.membrane_area);
}

TEST(ScallopDescription, StressFromCordTensionAndRoundTrip) {
  const SailDescription by_stress = scalloped();
  const double T = calcScallopLoads(by_stress).outer_cord_tension;
  const SailDescription by_cord = scalloped("  cord_tension: " + std::to_string(T) + "\n");
  EXPECT_NEAR(calcScallopStress(by_cord), 1000.0, 1e-6);
  // The resolved description reads back to the same description.
  for (const SailDescription& s : {by_stress, by_cord}) {
    const SailDescription r = parseSailDescription(resolvedSailYaml(s), "resolved");
    EXPECT_EQ(resolvedSailYaml(r), resolvedSailYaml(s));
    EXPECT_TRUE(r.scalloped());
  }
  // A straight sail's resolved description names none of the new keys.
  const std::string straight = resolvedSailYaml(parseSailDescription("name: p\n", "p.yaml"));
  EXPECT_EQ(straight.find("scallop"), std::string::npos);
  EXPECT_EQ(straight.find("edges"), std::string::npos);
  EXPECT_EQ(straight.find("element_size"), std::string::npos);
}

TEST(ScallopDescription, BadValuesNameFileKeyValueAndRange) {
  // Arcs that cross at the tips: 45 deg corner, both arcs leave it at ~20 deg.
  std::string e = errorOf(
      scallopedYaml("  stress: 100\n", 8.0, "  boom_sag_ratio: 0.03\n  outer_sag_ratio: 0.2\n"));
  EXPECT_NE(e.find("bad.yaml: key 'scallop.outer_sag_ratio' = 0.2 [-]"), std::string::npos) << e;
  EXPECT_NE(e.find("the arcs cross"), std::string::npos) << e;
  EXPECT_NE(e.find("valid range (0, 0.1"), std::string::npos) << e;
  // A stress that buckles the booms names the Euler load.
  e = errorOf(scallopedYaml("  stress: 3000\n"));
  EXPECT_NE(e.find("key 'scallop.stress' = 3000 [Pa]"), std::string::npos) << e;
  EXPECT_NE(e.find("free-tip Euler load pi^2 E I / (4 L_b^2) = 7.69"), std::string::npos) << e;
  EXPECT_NE(e.find("the booms buckle; valid range (0, 20"), std::string::npos) << e;
  e = errorOf(scallopedYaml("  cord_tension: 50\n"));
  EXPECT_NE(e.find("key 'scallop.cord_tension' = 50 [N]"), std::string::npos) << e;
  e = errorOf(scallopedYaml("  stress: 1000\n  cord_tension: 1\n"));
  EXPECT_NE(e.find("either scallop.stress"), std::string::npos) << e;
  e = errorOf(scallopedYaml("", 8.0, "  boom_sag_ratio: -1\n"));
  EXPECT_NE(e.find("out of the valid range (0, 0.25]"), std::string::npos) << e;
  // Keys of the other family.
  e = errorOf("membrane:\n  edges: scalloped\n  divisions: 20\n");
  EXPECT_NE(e.find("key 'membrane.divisions'"), std::string::npos) << e;
  e = errorOf("membrane:\n  element_size: 2\n");
  EXPECT_NE(e.find("key 'membrane.element_size'"), std::string::npos) << e;
  e = errorOf("scallop:\n  stress: 100\n");
  EXPECT_NE(e.find("section 'scallop' is given but membrane.edges is straight"), std::string::npos)
      << e;
  e = errorOf("membrane:\n  edges: scalloped\npretension:\n  centroid_von_mises: 100\n");
  EXPECT_NE(e.find("section 'pretension'"), std::string::npos) << e;
  e = errorOf("membrane:\n  edges: scalloped\nedge_cord:\n  enabled: true\n");
  EXPECT_NE(e.find("key 'edge_cord.enabled'"), std::string::npos) << e;
  e = errorOf("membrane:\n  edges: curved\n");
  EXPECT_NE(e.find("key 'membrane.edges' = 'curved' [-]: valid values straight, scalloped"),
            std::string::npos)
      << e;
  e = errorOf("membrane:\n  edges: scalloped\n  element_size: 0\n");
  EXPECT_NE(e.find("key 'membrane.element_size' = 0 [m]"), std::string::npos) << e;
}

TEST(ScallopMesh, ArcsEqualChordsC4AndDeterministic) {
  const SailDescription s = scalloped();
  const QuadrantMesh q = meshScallopedQuadrant(s);
  const std::array<EdgeArc, 3> arcs = calcQuadrantArcs(s);
  double area = 0;
  for (const auto& t : q.triangles) {
    const Eigen::Vector2d u = q.nodes[t[1]] - q.nodes[t[0]], v = q.nodes[t[2]] - q.nodes[t[0]];
    const double a = 0.5 * (u.x() * v.y() - u.y() * v.x());
    EXPECT_GT(a, 0);
    area += a;
  }
  // The polygon inscribed in the arcs is a little larger than the curved quadrant.
  const double exact = calcScallopLoads(s).membrane_area / 4;
  EXPECT_GT(area, exact);
  EXPECT_LT(area, exact * 1.002);
  for (int k = 0; k < 3; ++k) {
    const std::vector<int>& an = q.arc_nodes[k];
    EXPECT_EQ(static_cast<int>(an.size()) - 1, calcArcSegments(arcs[k], 8.0));
    const double chord = (q.nodes[an[1]] - q.nodes[an[0]]).norm();
    for (size_t i = 0; i + 1 < an.size(); ++i) {
      EXPECT_NEAR((q.nodes[an[i]] - arcs[k].center).norm(), arcs[k].radius, 1e-9);
      EXPECT_NEAR((q.nodes[an[i + 1]] - q.nodes[an[i]]).norm(), chord, 1e-9);
    }
  }
  const QuadrantMesh again = meshScallopedQuadrant(s);
  ASSERT_EQ(again.nodes.size(), q.nodes.size());
  for (size_t i = 0; i < q.nodes.size(); ++i) EXPECT_EQ(again.nodes[i], q.nodes[i]);
  ASSERT_EQ(again.triangles, q.triangles);
  // The four quadrants of the sail are exact quarter turns of each other.
  const SailFem m = buildSailFem(s);
  const int per = static_cast<int>(m.triangles.size()) / 4;
  for (int t = 0; t < per; ++t)
    for (int a = 0; a < 3; ++a) {
      const Eigen::Vector3d p = m.structure.position(m.triangles[t][a]);
      const Eigen::Vector3d r = m.structure.position(m.triangles[t + per][a]);
      EXPECT_EQ(r.x(), -p.y());
      EXPECT_EQ(r.y(), p.x());
    }
}

/// The form-finding check: the membrane cut smaller by its pre-strain sigma (1 - nu) / E and the
/// cords cut shorter by T / (E A), pinned at the corners, solved as a linear in-plane problem,
/// relax to the imposed state (stresses and tensions returned).
void relaxCutPattern(const SailFem& m, std::vector<Eigen::Matrix2d>& stress,
                     std::vector<double>& tension) {
  const FeStructure& st = m.structure;
  const int n = st.numNodes();
  std::vector<Eigen::Triplet<double>> trip;
  Eigen::VectorXd f = Eigen::VectorXd::Zero(2 * n);
  std::vector<CstGeometry> geom;
  for (const MembraneElement& e : st.membranes()) {
    const CstGeometry g =
        calcCstGeometry(st.position(e.n[0]).head<2>(), st.position(e.n[1]).head<2>(),
                        st.position(e.n[2]).head<2>());
    geom.push_back(g);
    const Matrix6d k = calcCstStiffness(g, e.E, e.nu, e.t);
    const Eigen::Vector3d eps0 =
        -m.prestress.membrane_stress * (1 - e.nu) / e.E * Eigen::Vector3d(1, 1, 0);
    const Eigen::Matrix<double, 6, 1> fe =
        e.t * g.area * calcCstB(g).transpose() * calcPlaneStressD(e.E, e.nu) * eps0;
    for (int a = 0; a < 3; ++a)
      for (int i = 0; i < 2; ++i) {
        f[2 * e.n[a] + i] += fe[2 * a + i];
        for (int b = 0; b < 3; ++b)
          for (int j = 0; j < 2; ++j)
            trip.emplace_back(2 * e.n[a] + i, 2 * e.n[b] + j, k(2 * a + i, 2 * b + j));
      }
  }
  for (const CableElement& c : st.cables()) {
    const Eigen::Vector2d d = st.position(c.n2).head<2>() - st.position(c.n1).head<2>();
    const double L = d.norm();
    const Eigen::Vector2d u = d / L;
    const Eigen::Matrix2d k = c.EA / L * u * u.transpose();
    const Eigen::Vector2d fc = -c.tension * u;  // initial strain -T / EA
    for (int i = 0; i < 2; ++i) {
      f[2 * c.n1 + i] -= fc[i];
      f[2 * c.n2 + i] += fc[i];
      for (int j = 0; j < 2; ++j) {
        trip.emplace_back(2 * c.n1 + i, 2 * c.n1 + j, k(i, j));
        trip.emplace_back(2 * c.n2 + i, 2 * c.n2 + j, k(i, j));
        trip.emplace_back(2 * c.n1 + i, 2 * c.n2 + j, -k(i, j));
        trip.emplace_back(2 * c.n2 + i, 2 * c.n1 + j, -k(i, j));
      }
    }
  }
  // Pinned: the corners, and every boom node (no membrane there).
  std::vector<int> red(2 * n, -1);
  int nr = 0;
  std::vector<bool> pinned(n, false);
  for (int b = 0; b <= 4 * m.sail.boom.elements; ++b) pinned[b] = true;
  for (int i = 0; i < 2 * n; ++i)
    if (!pinned[i / 2]) red[i] = nr++;
  std::vector<Eigen::Triplet<double>> rt;
  for (const auto& t : trip)
    if (red[t.row()] >= 0 && red[t.col()] >= 0)
      rt.emplace_back(red[t.row()], red[t.col()], t.value());
  SparseMatrixd K(nr, nr);
  K.setFromTriplets(rt.begin(), rt.end());
  Eigen::VectorXd fr(nr);
  for (int i = 0; i < 2 * n; ++i)
    if (red[i] >= 0) fr[red[i]] = f[i];
  Eigen::SimplicialLDLT<SparseMatrixd> ldlt(K);
  ASSERT_EQ(ldlt.info(), Eigen::Success);
  const Eigen::VectorXd ur = ldlt.solve(fr);
  Eigen::VectorXd u = Eigen::VectorXd::Zero(2 * n);
  for (int i = 0; i < 2 * n; ++i)
    if (red[i] >= 0) u[i] = ur[red[i]];
  for (size_t k = 0; k < st.membranes().size(); ++k) {
    const MembraneElement& e = st.membranes()[k];
    Eigen::Matrix<double, 6, 1> ue;
    for (int a = 0; a < 3; ++a) ue.segment<2>(2 * a) = u.segment<2>(2 * e.n[a]);
    const Eigen::Vector3d eps0 =
        -m.prestress.membrane_stress * (1 - e.nu) / e.E * Eigen::Vector3d(1, 1, 0);
    const Eigen::Vector3d sv = calcPlaneStressD(e.E, e.nu) * (calcCstB(geom[k]) * ue - eps0);
    Eigen::Matrix2d sm;
    sm << sv[0], sv[2], sv[2], sv[1];
    stress.push_back(sm);
  }
  for (const CableElement& c : st.cables()) {
    const Eigen::Vector2d d = st.position(c.n2).head<2>() - st.position(c.n1).head<2>();
    const Eigen::Vector2d du = u.segment<2>(2 * c.n2) - u.segment<2>(2 * c.n1);
    tension.push_back(c.tension + c.EA / d.norm() * du.dot(d / d.norm()));
  }
}

TEST(ScallopPrestress, CutPatternRelaxesToTheExactUniformState) {
  const SailDescription s = scalloped();
  const SailFem m = buildSailFem(s);
  const ScallopLoads exact = calcScallopLoads(s);
  EXPECT_LT(m.prestress.equilibrium_residual, 1e-9);
  std::vector<Eigen::Matrix2d> stress;
  std::vector<double> tension;
  relaxCutPattern(m, stress, tension);
  double worst = 0;
  for (const Eigen::Matrix2d& sm : stress)
    worst =
        std::max(worst, (sm - 1000.0 * Eigen::Matrix2d::Identity()).cwiseAbs().maxCoeff() / 1000.0);
  EXPECT_LT(worst, 1e-3) << "membrane stress differs from uniform sigma by " << worst;
  // Cord tensions against sigma t R of the continuous arc (the discrete arc: cos(theta / 2)).
  for (size_t k = 0; k < tension.size(); ++k) {
    const double T = m.cord_arc[k] == 1 ? exact.outer_cord_tension : exact.boom_cord_tension;
    EXPECT_NEAR(tension[k], T, 1e-3 * T) << "cord element " << k;
  }
  // The booms carry the exact cords' compression (the membrane's own corner share is O(h)).
  for (int i = 0; i < 4; ++i)
    EXPECT_NEAR(-m.prestress.boom_axial_force[i], exact.boom_compression,
                1e-3 * exact.boom_compression);
  for (const BeamElement& b : m.structure.beams())
    EXPECT_NEAR(b.axial_force, m.prestress.boom_axial_force[0], 1e-9 * exact.boom_compression);
}

TEST(ScallopPrestress, SelfEquilibratedAndStableFreeFree) {
  const SailFem m = buildSailFem(scalloped());
  const SparseMatrixd K = m.structure.assembleStiffness();
  const Eigen::MatrixXd r = m.structure.calcRigidModes(Eigen::Vector3d::Zero());
  double knorm = 0;
  for (int k = 0; k < K.outerSize(); ++k) {
    double col = 0;
    for (SparseMatrixd::InnerIterator it(K, k); it; ++it) col += std::abs(it.value());
    knorm = std::max(knorm, col);
  }
  for (int j = 0; j < 6; ++j)
    EXPECT_LT((K * r.col(j)).norm() / (knorm * r.col(j).norm()), 1e-13) << "rigid motion " << j;
  // Six rigid modes, far below the first elastic one; the rest positive.
  ExportOptions o;
  o.modes = 10;
  const SailModalExport ex = exportSailModalModel(m, o);
  const double w1 = ex.data.omega[0];
  for (int j = 0; j < 6; ++j) EXPECT_LT(std::sqrt(std::abs(ex.report.near_zero[j])), 1e-3 * w1);
  // Mass: membrane area rho t, cords rho A times their length, booms, hub and vanes.
  const SailDescription& s = m.sail;
  double cords = 0;
  for (const CableElement& c : m.structure.cables())
    cords += c.mu * (m.structure.position(c.n2) - m.structure.position(c.n1)).norm();
  const double mass = m.membrane_area * s.membrane.density * s.membrane.thickness + cords +
                      4 * s.boomLength() * s.boom.area * s.boom.density + s.hub_mass +
                      4 * s.vane_mass;
  EXPECT_NEAR(ex.data.mass, mass, 1e-9 * mass);
}

}  // namespace
}  // namespace sail
