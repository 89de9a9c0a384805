// The imposed pre-stress recipe of the scalloped sail's CalculiX deck (docs/calculix.md, "The
// scalloped family's deck"), with the real ccx (calculix-ccx 2.20):
// - an annular membrane under a uniform isotropic *INITIAL CONDITIONS stress whose inner edge
//   is a cord (preloaded nonlinear SPRINGA elements with lumped masses) at the tension that
//   balances it, outer edge fixed: drum modes against the Bessel-function solution, and the
//   static step leaves the imposed stresses as they are (and changes them when the cord
//   tension is off by 1 %);
// - the deck writer on a small scalloped sail against the built-in model with CalculiX's
//   one-point membrane mass.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "sail/common/errors.h"
#include "sail/fem_export/fem_calculix.h"
#include "sail/fem_export/fem_compare.h"
#include "sail/fem_export/fem_modal.h"
#include "sail/fem_export/sail_fem.h"
#include "sail/geometry/constants.h"

namespace fs = std::filesystem;

namespace {

std::string scratch(const std::string& name) {
  const fs::path p =
      fs::path(SAIL_BINARY_DIR) / "tests" / "scratch" / ("calculix_prestress_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

/// The annulus b < r < a: membrane thickness h, density rho, stress sigma; inner cord of mass
/// per length mu. Time unit 1 s, SI.
struct Annulus {
  double a = 100, b = 40, h = 0.01, rho = 1000, sigma = 1e7, mu = 100;
};

/// Lowest \p count frequencies [Hz] of the out-of-plane modes w = R(r) cos(m theta): with
/// k^2 = omega^2 rho / sigma, R = A J_m(kr) + B Y_m(kr), R(a) = 0, and at the cord (tension
/// T = sigma h b, so T / b^2 = sigma h / b) sigma h (R' - m^2 R / b) + mu omega^2 R = 0.
/// Modes with m >= 1 come twice (cos and sin).
std::vector<double> annulusFrequencies(const Annulus& s, int count) {
  std::vector<double> f;
  for (int m = 0; m <= 8; ++m) {
    auto X = [&](bool J, int n, double x) {
      return J ? std::cyl_bessel_j(n, x) : std::cyl_neumann(n, x);
    };
    auto dX = [&](bool J, double x) {  // d/dx X_m(x)
      return m == 0 ? -X(J, 1, x) : X(J, m - 1, x) - m / x * X(J, m, x);
    };
    auto g = [&](bool J, double k) {
      return k * dX(J, k * s.b) - m * m / s.b * X(J, m, k * s.b) +
             s.mu * k * k / (s.rho * s.h) * X(J, m, k * s.b);
    };
    auto D = [&](double k) {
      return X(true, m, k * s.a) * g(false, k) - X(false, m, k * s.a) * g(true, k);
    };
    const double dk = 1e-4;
    for (double k = dk; k < 0.3; k += dk) {
      if (D(k) * D(k + dk) > 0) continue;
      double lo = k, hi = k + dk;
      for (int it = 0; it < 100; ++it)
        (D(lo) * D(0.5 * (lo + hi)) <= 0 ? hi : lo) = 0.5 * (lo + hi);
      const double hz = 0.5 * (lo + hi) * std::sqrt(s.sigma / s.rho) / (2 * sail::kPi);
      for (int c = 0; c < (m == 0 ? 1 : 2); ++c) f.push_back(hz);
    }
  }
  std::sort(f.begin(), f.end());
  f.resize(count);
  return f;
}

std::string num(double x) {
  std::ostringstream os;
  os.precision(14);  // at most 20 characters: ccx reads real fields as f20.0
  os << x;
  std::string t = os.str();
  if (t.find_first_of(".e") == std::string::npos) t += ".";
  return t;
}

/// Polar mesh of nt x nr quads split in two M3D3; sigma I at both integration points of every
/// membrane; the inner polygon's edges are SPRINGA cords with the force-elongation line
/// through (0, T) of slope EA / l, T = cord_factor sigma h b cos(pi / nt) (the exact discrete
/// balance of the membrane's nodal forces), masses mu l at the inner nodes. Outer edge fixed.
std::string annulusDeck(const Annulus& s, int nt, int nr, double cord_factor) {
  std::ostringstream os;
  auto id = [&](int i, int j) { return 1 + (i % nt) + nt * j; };  // ring j = 0 inner .. nr
  os << "*NODE, NSET=NALL\n";
  for (int j = 0; j <= nr; ++j)
    for (int i = 0; i < nt; ++i) {
      const double r = s.b + (s.a - s.b) * j / nr, t = 2 * sail::kPi * i / nt;
      os << id(i, j) << ", " << num(r * std::cos(t)) << ", " << num(r * std::sin(t)) << ", 0.\n";
    }
  os << "*ELEMENT, TYPE=M3D3, ELSET=SKIN\n";
  int e = 1;
  for (int j = 0; j < nr; ++j)
    for (int i = 0; i < nt; ++i) {
      os << e++ << ", " << id(i, j) << ", " << id(i + 1, j) << ", " << id(i + 1, j + 1) << "\n";
      os << e++ << ", " << id(i, j) << ", " << id(i + 1, j + 1) << ", " << id(i, j + 1) << "\n";
    }
  const int membranes = e - 1;
  const double l = 2 * s.b * std::sin(sail::kPi / nt),
               T = cord_factor * s.sigma * s.h * s.b * std::cos(sail::kPi / nt);
  const double k = 1000 * T / l;  // EA = 1000 T
  os << "*ELEMENT, TYPE=SPRINGA, ELSET=CORD\n";
  for (int i = 0; i < nt; ++i) os << e++ << ", " << id(i, 0) << ", " << id(i + 1, 0) << "\n";
  os << "*SPRING, ELSET=CORD, NONLINEAR\n\n"
     << num(T - k * l / 2) << ", " << num(-l / 2) << "\n"
     << num(T) << ", 0.\n"
     << num(T + k * l / 2) << ", " << num(l / 2) << "\n";
  os << "*ELEMENT, TYPE=MASS, ELSET=CORDMASS\n";
  for (int i = 0; i < nt; ++i) os << e++ << ", " << id(i, 0) << "\n";
  os << "*MASS, ELSET=CORDMASS\n" << num(s.mu * l) << "\n";
  os << "*MATERIAL, NAME=FILM\n*ELASTIC\n"
     << num(1000 * s.sigma) << ", 0.3\n*DENSITY\n"
     << num(s.rho) << "\n*MEMBRANE SECTION, ELSET=SKIN, MATERIAL=FILM\n"
     << num(s.h) << "\n";
  os << "*INITIAL CONDITIONS, TYPE=STRESS\n";
  for (int m = 1; m <= membranes; ++m)
    for (int p = 1; p <= 2; ++p)
      os << m << ", " << p << ", " << num(s.sigma) << ", " << num(s.sigma) << ", 0., 0., 0., 0.\n";
  os << "*NSET, NSET=OUTER\n";
  for (int i = 0; i < nt; ++i) os << id(i, nr) << "\n";
  os << "*NSET, NSET=INNER\n";
  for (int j = 0; j < nr; ++j)
    for (int i = 0; i < nt; ++i) os << id(i, j) << "\n";
  // The importer's output rows need HUB and TIP1..4: any nodes.
  os << "*NSET, NSET=HUB\n" << id(0, nr / 2) << "\n";
  for (int q = 0; q < 4; ++q) os << "*NSET, NSET=TIP" << q + 1 << "\n" << id(q * nt / 4, 0) << "\n";
  os << "*STEP\n*STATIC\n*BOUNDARY\nOUTER, 1, 3\nINNER, 3, 3\n*NODE PRINT, NSET=NALL\nU\n"
        "*EL PRINT, ELSET=SKIN\nS\n*END STEP\n"
        "*STEP, PERTURBATION\n*FREQUENCY\n12\n*BOUNDARY, OP=NEW\nOUTER, 1, 3\n"
        "*NODE PRINT, NSET=NALL\nU\n*END STEP\n";
  return os.str();
}

sail::CalculixImport runAnnulus(const std::string& dir, const std::string& name,
                                const std::string& deck) {
  const std::string path = dir + "/" + name + ".inp";
  std::ofstream(path) << deck;
  sail::CalculixImportOptions o;
  o.scratch_parent = dir;
  return sail::importCalculix(path, o);
}

}  // namespace

TEST(CalculixImposedPrestress, AnnulusWithInnerCordMatchesBesselModes) {
  const std::string dir = scratch("annulus");
  const Annulus s;
  const std::vector<double> exact = annulusFrequencies(s, 8);
  // m = 0 single; 1, 2, 3 pairs; then the second m = 0 mode (0.4380, 0.6154, 0.8603, 1.0513,
  // 1.1162 Hz).
  ASSERT_NEAR(exact[0], 0.437979, 1e-5);
  ASSERT_NEAR(exact[7], 1.116210, 1e-5);
  std::vector<std::vector<double>> err;
  for (const auto& [nt, nr] : {std::pair{32, 8}, std::pair{64, 16}}) {
    const sail::CalculixImport im =
        runAnnulus(dir, "annulus" + std::to_string(nt), annulusDeck(s, nt, nr, 1.0));
    // The static step leaves the imposed state alone: every membrane point compared, the
    // stresses as imposed to ccx's 7 printed digits, displacements at round-off.
    EXPECT_EQ(im.report.prestress_points, 2 * 2 * nt * nr);
    EXPECT_LT(im.report.prestress_change, 1e-6);
    EXPECT_GE(im.report.static_max_displacement, 0.0);
    EXPECT_LT(im.report.static_max_displacement, 1e-9 * s.a);
    for (const std::string& w : im.report.warnings)  // (others: no S1 set, one HUB node)
      EXPECT_EQ(w.find("not in equilibrium"), std::string::npos) << w;
    ASSERT_GE(im.data.omega.size(), 8);
    err.emplace_back();
    for (int k = 0; k < 8; ++k)
      err.back().push_back(im.data.omega[k] / (2 * sail::kPi) / exact[k] - 1);
  }
  // 64 x 16: within 1.5 % from above (linear triangles, one-point mass), the error down by
  // more than 3 from 32 x 8 (second order: 4).
  for (int k = 0; k < 8; ++k) {
    EXPECT_GT(err[1][k], 0.0) << "mode " << k + 1;
    EXPECT_LT(err[1][k], 0.015) << "mode " << k + 1;
    EXPECT_LT(err[1][k], err[0][k] / 3) << "mode " << k + 1;
  }
}

TEST(CalculixImposedPrestress, StaticStepChangesAnUnbalancedImposedState) {
  // The same deck with the cord 1 % too taut: not in equilibrium, so ccx's static step moves
  // the inner edge and changes the membrane stress, and the importer says so.
  const std::string dir = scratch("unbalanced");
  const sail::CalculixImport im = runAnnulus(dir, "annulus", annulusDeck(Annulus{}, 32, 8, 1.01));
  EXPECT_GT(im.report.prestress_change, 1e-3);
  EXPECT_GT(im.report.static_max_displacement, 1e-6);
  ASSERT_FALSE(im.report.warnings.empty());
  EXPECT_NE(im.report.warnings.front().find("not in equilibrium"), std::string::npos);
}

namespace {

/// Mode k of A against B: its MAC with its paired mode, or for a cluster of (near-)equal
/// frequencies (the C4 pairs) the subspace MAC of the cluster.
double shapeAgreement(const sail::ModelComparison& c, int k) {
  return c.clusters_a[c.cluster_of_a[k]].size > 1 ? c.subspace_mac[k] : c.pair_mac[k];
}

/// The scalloped family at a coarse mesh (15 m triangles, 6 boom elements): ~200 nodes.
sail::SailFem smallScallopedSail() {
  return sail::buildSailFem(sail::parseSailDescription(
      "name: scalloped_small\nboom:\n  elements: 6\nmembrane:\n  edges: scalloped\n"
      "  element_size: 15.0\n",
      "scalloped_small.yaml"));
}

}  // namespace

TEST(CalculixScallopedSail, DeckAgreesWithBuiltinModelWithOnePointMembraneMass) {
  const std::string dir = scratch("scalloped_small");
  const sail::SailFem fem = smallScallopedSail();
  sail::ExportOptions eo;
  eo.modes = 20;
  eo.membrane_one_point_mass = true;  // CalculiX's M3D3 mass matrix
  const sail::SailModalExport builtin = sail::exportSailModalModel(fem, eo);
  sail::CalculixImportOptions io;
  io.scratch_parent = dir;
  const sail::CalculixImport cx =
      sail::exportSailWithCalculix(fem, 20, sail::CalculixDeckOptions{}, io);
  EXPECT_EQ(cx.report.rigid_modes, 6);
  EXPECT_LT(cx.report.max_rigid_coupling, 1e-4);
  // The imposed pre-stress survives the static step: every membrane and boom point, to ccx's
  // printed digits; the largest displacement is round-off.
  const int points = 2 * static_cast<int>(fem.triangles.size()) +
                     16 * static_cast<int>(fem.structure.beams().size());
  EXPECT_EQ(cx.report.prestress_points, points);
  EXPECT_LT(cx.report.prestress_change, 1e-6);
  EXPECT_LT(cx.report.static_max_displacement, 1e-9 * fem.boom_length);
  EXPECT_TRUE(cx.report.warnings.empty()) << cx.report.warnings.front();
  // Mass exact; J from ccx's mass matrix within 1e-4 (the one-point membrane mass is in both;
  // ccx's cords have lumped instead of consistent mass).
  EXPECT_NEAR(cx.data.mass / builtin.data.mass, 1.0, 1e-6);
  for (int a = 0; a < 3; ++a)
    EXPECT_NEAR(cx.data.inertia(a, a) / builtin.data.inertia(a, a), 1.0, 1e-4);
  // First 20 elastic modes: paired by MAC within 0.05 %; single modes MAC > 0.99, the C4
  // pairs (each solver turns them arbitrarily) as subspaces.
  const sail::ModelComparison c = sail::compareModalModels(builtin.data, cx.data);
  int pairs = 0;
  for (int k = 0; k < 20; ++k) {
    ASSERT_GE(c.pair[k], 0);
    EXPECT_NEAR(c.f_b[c.pair[k]] / c.f_a[k], 1.0, 5e-4) << "mode " << k + 1;
    EXPECT_NEAR(c.f_b[k] / c.f_a[k], 1.0, 5e-4) << "mode " << k + 1 << " (same order)";
    EXPECT_GT(shapeAgreement(c, k), 0.99) << "mode " << k + 1;
    if (c.clusters_a[c.cluster_of_a[k]].size > 1 && c.clusters_a[c.cluster_of_a[k]].first == k)
      ++pairs;
  }
  EXPECT_GE(pairs, 4);  // C4 pairs among the first 20
}

TEST(CalculixScallopedSail, DeckNumbersFitCalculixFieldsAndEquilibriumIsChecked) {
  sail::SailFem fem = smallScallopedSail();
  const std::string deck = sail::writeCalculixDeck(fem, sail::CalculixDeckOptions{});
  std::istringstream in(deck);
  std::string line;
  int fields = 0;
  bool heading = false;
  while (std::getline(in, line)) {
    const bool text = heading;  // the line after *HEADING is free text
    heading = line == "*HEADING";
    if (line.empty() || line[0] == '*' || text) continue;
    std::stringstream ls(line);
    std::string f;
    while (std::getline(ls, f, ',')) {
      f.erase(std::remove(f.begin(), f.end(), ' '), f.end());
      EXPECT_LE(f.size(), 20u) << line;
      ++fields;
    }
  }
  EXPECT_GT(fields, 1000);
  EXPECT_NE(deck.find("*INITIAL CONDITIONS, TYPE=STRESS"), std::string::npos);
  EXPECT_NE(deck.find("TYPE=SPRINGA"), std::string::npos);
  EXPECT_EQ(deck.find("*EQUATION"), std::string::npos);  // corners shared, no ties
  // A cord 1 % too taut is out of equilibrium: refused before ccx runs.
  fem.structure.updCables()[0].tension *= 1.01;
  try {
    (void)sail::writeCalculixDeck(fem, sail::CalculixDeckOptions{});
    FAIL() << "expected the deck writer to refuse an unbalanced pre-stress";
  } catch (const sail::NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("out of equilibrium"), std::string::npos) << e.what();
  }
}

TEST(CalculixScallopedSail, ShippedElementSizeAgreesWithBuiltinModel) {
  // membrane.element_size 4 m as in fem_export/sails/scalloped_150m.yaml (booms 6 elements):
  // at the default equivalent thickness 0.1 m ccx 2.20 spoils a rigid mode on this mesh (one
  // M3D3, docs/calculix.md), and the export reruns at 0.09 m; either way the result must be
  // the built-in model's.
  const std::string dir = scratch("scalloped_h4");
  const sail::SailFem fem = sail::buildSailFem(sail::parseSailDescription(
      "name: scalloped_h4\nboom:\n  elements: 6\nmembrane:\n  edges: scalloped\n"
      "  element_size: 4.0\n",
      "scalloped_h4.yaml"));
  sail::ExportOptions eo;
  eo.modes = 10;
  eo.membrane_one_point_mass = true;
  const sail::SailModalExport builtin = sail::exportSailModalModel(fem, eo);
  sail::CalculixImportOptions io;
  io.scratch_parent = dir;
  const sail::CalculixImport cx =
      sail::exportSailWithCalculix(fem, 10, sail::CalculixDeckOptions{}, io);
  EXPECT_EQ(cx.report.rigid_modes, 6);
  EXPECT_LT(cx.report.prestress_change, 1e-6);
  for (const std::string& w : cx.report.warnings)
    EXPECT_NE(w.find("rerun at 0.09 m"), std::string::npos) << w;
  const sail::ModelComparison c = sail::compareModalModels(builtin.data, cx.data);
  for (int k = 0; k < 10; ++k) {
    EXPECT_NEAR(c.f_b[c.pair[k]] / c.f_a[k], 1.0, 5e-4) << "mode " << k + 1;
    EXPECT_GT(shapeAgreement(c, k), 0.99) << "mode " << k + 1;
  }
  EXPECT_TRUE(fs::is_empty(dir));  // deck and run folders removed, also the first attempt's
}
