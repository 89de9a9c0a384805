// CalculiX importer, deck writer and model comparison, with the real ccx (calculix-ccx 2.20).
// Analytic cases go through the importer on hand-written decks; the sail goes through
// fem_export's deck writer and is compared with the built-in model.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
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
  const fs::path p = fs::path(SAIL_BINARY_DIR) / "tests" / "scratch" / ("calculix_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

std::string writeFile(const std::string& dir, const std::string& name, const std::string& text) {
  const std::string p = dir + "/" + name;
  std::ofstream(p) << text;
  return p;
}

/// Square membrane a x a, n x n squares split in two triangles, uniform biaxial tension sigma
/// from consistent edge loads, edges fixed out of plane; time unit 1 s, SI.
std::string squareMembraneDeck(int n, double a, double h, double rho, double sigma) {
  std::ostringstream os;
  os.precision(17);
  auto id = [&](int i, int j) { return 1 + i + (n + 1) * j; };
  os << "*NODE, NSET=NALL\n";
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i)
      os << id(i, j) << ", " << a * i / n << ", " << a * j / n << ", 0.\n";
  os << "*ELEMENT, TYPE=M3D3, ELSET=SKIN\n";
  int e = 1;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      os << e++ << ", " << id(i, j) << ", " << id(i + 1, j) << ", " << id(i + 1, j + 1) << "\n";
      os << e++ << ", " << id(i, j) << ", " << id(i + 1, j + 1) << ", " << id(i, j + 1) << "\n";
    }
  os << "*NSET, NSET=EDGE\n";
  for (int k = 0; k <= n; ++k)
    os << id(k, 0) << ", " << id(k, n) << ", " << id(0, k) << ", " << id(n, k) << "\n";
  os << "*NSET, NSET=HUB\n" << id(n / 2, n / 2) << "\n";
  os << "*NSET, NSET=TIP1\n"
     << id(3 * n / 4, n / 2) << "\n*NSET, NSET=TIP2\n"
     << id(n / 2, 3 * n / 4) << "\n*NSET, NSET=TIP3\n"
     << id(n / 4, n / 2) << "\n*NSET, NSET=TIP4\n"
     << id(n / 2, n / 4) << "\n";
  // E = 1000 sigma: strains of 1e-3; bending of the expanded element negligible when
  // sqrt(D / T) << a (D = E h^3 / 12): the test uses a = 100 m, h = 0.01 m.
  os << "*MATERIAL, NAME=FILM\n*ELASTIC\n" << 1000 * sigma << ", 0.3\n*DENSITY\n" << rho << "\n";
  os << "*MEMBRANE SECTION, ELSET=SKIN, MATERIAL=FILM\n" << h << "\n";
  os << "*STEP\n*STATIC\n*BOUNDARY\nEDGE, 3, 3\n"
     << id(0, 0) << ", 1, 2\n"
     << id(n, 0) << ", 2, 2\n*CLOAD\n";
  const double f = sigma * h * a / n;  // [N] per edge node (half at the ends)
  for (int k = 0; k <= n; ++k) {
    const double w = (k == 0 || k == n) ? 0.5 : 1.0;
    os << id(n, k) << ", 1, " << w * f << "\n" << id(0, k) << ", 1, " << -w * f << "\n";
    os << id(k, n) << ", 2, " << w * f << "\n" << id(k, 0) << ", 2, " << -w * f << "\n";
  }
  os << "*END STEP\n*STEP, PERTURBATION\n*FREQUENCY\n8\n*BOUNDARY, OP=NEW\nEDGE, 1, 3\n"
        "*NODE PRINT, NSET=NALL\nU\n*END STEP\n";
  return os.str();
}

sail::SailDescription smallSail() {
  sail::SailDescription s;
  s.name = "small_calculix";
  s.boom.elements = 6;
  s.membrane.divisions = 6;
  return s;
}

}  // namespace

TEST(CalculixImport, PrestressedSquareMembraneMatchesAnalytic) {
  const std::string dir = scratch("square");
  const double a = 100.0, h = 0.01, rho = 1000.0, sigma = 1e7;  // sqrt(T / (rho h)) = 100 m/s
  // f_mn = (1 / 2a) sqrt(T / (rho h)) sqrt(m^2 + n^2): (1,1), (1,2)=(2,1), (2,2).
  const double c = std::sqrt(sigma / rho) / (2 * a);
  const std::vector<double> exact{c * std::sqrt(2.0), c * std::sqrt(5.0), c * std::sqrt(5.0),
                                  c * std::sqrt(8.0)};
  std::vector<std::vector<double>> err;
  for (int n : {8, 16}) {
    const std::string deck = writeFile(dir, "square" + std::to_string(n) + ".inp",
                                       squareMembraneDeck(n, a, h, rho, sigma));
    sail::CalculixImportOptions o;
    o.scratch_parent = dir;
    const sail::CalculixImport im = sail::importCalculix(deck, o);
    EXPECT_EQ(im.report.rigid_modes, 0);
    EXPECT_EQ(im.report.mass_source.rfind("element", 0), 0u);
    EXPECT_NEAR(im.data.mass, rho * h * a * a, 1e-12 * rho * h * a * a);  // exact integral
    EXPECT_NEAR(im.data.inertia(2, 2) / (rho * h * a * a * a * a / 6), 1.0, 1e-12);  // m a^2/6
    ASSERT_GE(im.data.omega.size(), 4);
    err.emplace_back();
    for (int k = 0; k < 4; ++k)
      err.back().push_back(im.data.omega[k] / (2 * sail::kPi) / exact[k] - 1);
    // Q_hat_z of the (1,1) mode = integral of phi_z dA, one sign over the plate: non-zero.
    EXPECT_GT(std::abs(im.data.Q_hat(0, 2)), 0.1 * a * a * std::abs(im.data.S_U(2, 0)));
    EXPECT_TRUE(im.report.run_dir.empty());  // scratch folder removed
  }
  // n = 16: within 1.5 % (mode 1) and 4 % (modes 2-4); linear triangles converge from above,
  // the error falls by more than 2.5 from n = 8 to 16 (second order would be 4).
  for (int k = 0; k < 4; ++k) {
    EXPECT_GT(err[1][k], 0.0) << "mode " << k + 1;
    EXPECT_LT(err[1][k], k == 0 ? 0.015 : 0.04) << "mode " << k + 1;
    EXPECT_LT(err[1][k], err[0][k] / 2.5) << "mode " << k + 1;
  }
}

TEST(CalculixImport, FreeFreeBoomCrossHasCantileverSaddleMode) {
  // Four 10 m pipes from a hub: in the saddle mode (booms 1, 3 up, 2, 4 down) the hub neither
  // moves nor turns, so each boom is a cantilever: f = 1.8751^2 / (2 pi L^2) sqrt(EI / rho A).
  const std::string dir = scratch("cross");
  const double L = 10, r = 0.05, t = 0.002, E = 7e10, rho = 2700;
  const int ne = 8;
  std::ostringstream os;
  os.precision(17);
  os << "*NODE, NSET=NALL\n1, 0, 0, 0\n";
  const double dx[4] = {1, 0, -1, 0}, dy[4] = {0, 1, 0, -1};
  for (int b = 0; b < 4; ++b)
    for (int k = 1; k <= 2 * ne; ++k)
      os << 2 + b * 2 * ne + (k - 1) << ", " << dx[b] * L * k / (2 * ne) << ", "
         << dy[b] * L * k / (2 * ne) << ", 0.\n";
  os << "*ELEMENT, TYPE=B32R, ELSET=BOOMS\n";
  int e = 1;
  for (int b = 0; b < 4; ++b)
    for (int k = 0; k < ne; ++k) {
      auto nd = [&](int q) { return q == 0 ? 1 : 2 + b * 2 * ne + (q - 1); };
      os << e++ << ", " << nd(2 * k) << ", " << nd(2 * k + 1) << ", " << nd(2 * k + 2) << "\n";
    }
  // A membrane patch is needed by the contract (SRP area): one tiny triangle at the hub.
  os << "*NODE, NSET=NALL\n900, 0.5, 0.5, 0.\n901, 0.6, 0.5, 0.\n902, 0.5, 0.6, 0.\n"
        "*ELEMENT, TYPE=M3D3, ELSET=PATCH\n900, 900, 901, 902\n"
        "*MATERIAL, NAME=FOIL\n*ELASTIC\n1.e6, 0.3\n*DENSITY\n1.e-6\n"
        "*MEMBRANE SECTION, ELSET=PATCH, MATERIAL=FOIL\n0.001\n"
        "*BOUNDARY\n900, 1, 3\n901, 1, 3\n902, 1, 3\n";
  os << "*MATERIAL, NAME=AL\n*ELASTIC, TYPE=ENGINEERING CONSTANTS\n"
     << E << ", " << E << ", " << E << ", 0., 0., 0., " << E / 2.6 << ", " << E / 2.6 << "\n"
     << E / 2.6 << ", 0.\n*DENSITY\n"
     << rho << "\n"
     << "*BEAM SECTION, ELSET=BOOMS, MATERIAL=AL, SECTION=PIPE\n"
     << r << ", " << t << "\n0., 0., 1.\n";
  os << "*NSET, NSET=HUB\n1\n";
  for (int b = 0; b < 4; ++b)
    os << "*NSET, NSET=TIP" << b + 1 << "\n" << 1 + (b + 1) * 2 * ne << "\n";
  os << "*STEP\n*FREQUENCY\n12\n*NODE PRINT, NSET=NALL\nU\n*END STEP\n";
  const std::string deck = writeFile(dir, "cross.inp", os.str());
  sail::CalculixImportOptions o;
  o.scratch_parent = dir;
  o.membrane_sets = {"PATCH"};
  const sail::CalculixImport im = sail::importCalculix(deck, o);
  const double A = sail::kPi * (r * r - (r - t) * (r - t));
  const double I = sail::kPi / 4 * (std::pow(r, 4) - std::pow(r - t, 4));
  const double f_cant =
      1.8751041 * 1.8751041 / (2 * sail::kPi * L * L) * std::sqrt(E * I / (rho * A));
  double best = 1e9;
  for (int k = 0; k < im.data.omega.size(); ++k)
    best = std::min(best, std::abs(im.data.omega[k] / (2 * sail::kPi) / f_cant - 1));
  EXPECT_LT(best, 2e-3) << "cantilever f = " << f_cant << " Hz";
  // The cross is free-free (the clamped patch is not attached): mass from ccx's mass matrix
  // (its PIPE section integration: 3e-8), element masses exact.
  EXPECT_EQ(im.report.rigid_modes, 6);
  EXPECT_LT(im.report.max_rigid_coupling, 1e-4);
  EXPECT_NEAR(im.data.mass / (4 * rho * A * L), 1.0, 1e-6);
  EXPECT_NEAR(im.report.mass_elements / (4 * rho * A * L + 1e-6 * 0.001 * 0.005), 1.0, 1e-12);
}

TEST(CalculixImport, SmallSailAgreesWithBuiltinModel) {
  const std::string dir = scratch("small_sail");
  const sail::SailFem fem = sail::buildSailFem(smallSail());
  sail::ExportOptions eo;
  eo.modes = 10;
  const sail::SailModalExport builtin = sail::exportSailModalModel(fem, eo);
  sail::CalculixImportOptions io;
  io.scratch_parent = dir;
  const sail::CalculixImport cx =
      sail::exportSailWithCalculix(fem, 10, sail::CalculixDeckOptions{}, io);
  EXPECT_EQ(cx.report.rigid_modes, 6);
  EXPECT_LT(cx.report.max_rigid_coupling, 1e-4);
  // Mass from ccx's mass matrix: total exact to the deck's rounding; J low by the M3D3
  // mass matrix's missing element rotary inertia (0.8 % at 6 divisions; docs/calculix.md).
  EXPECT_NEAR(cx.data.mass / builtin.data.mass, 1.0, 1e-5);
  EXPECT_NEAR(cx.report.mass_elements / builtin.data.mass, 1.0, 1e-5);
  EXPECT_NEAR(cx.report.inertia_elements(2, 2) / builtin.data.inertia(2, 2), 1.0, 1e-5);
  EXPECT_NEAR(cx.data.inertia(2, 2) / builtin.data.inertia(2, 2), 1.0, 0.01);
  const sail::ModelComparison c = sail::compareModalModels(builtin.data, cx.data);
  // First two modes (umbrella and alternating drum): frequency within 0.5 %, MAC > 0.7.
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(c.pair[k], k);
    EXPECT_NEAR(c.f_b[k] / c.f_a[k], 1.0, 5e-3) << "mode " << k + 1;
    EXPECT_GT(c.pair_mac[k], 0.7) << "mode " << k + 1;
  }
  // B_U, B_Theta come from the same geometry.
  EXPECT_LT((cx.data.B_U - builtin.data.B_U).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((cx.data.B_Theta - builtin.data.B_Theta).cwiseAbs().maxCoeff(), 1e-6);
  // Corner copies sit 1e-5 L_b outside the corners (the axial springs need a direction).
  EXPECT_NEAR(cx.data.area, builtin.data.area, 1e-4 * builtin.data.area);
}

TEST(CalculixImport, ErrorsNameTheSetStepAndLine) {
  const std::string dir = scratch("errors");
  const std::string good = squareMembraneDeck(4, 100.0, 0.01, 1000, 1e7);
  sail::CalculixImportOptions o;
  o.scratch_parent = dir;
  auto expectError = [&](const std::string& text, const std::string& needle) {
    const std::string p = writeFile(dir, "bad.inp", text);
    try {
      sail::importCalculix(p, o);
      ADD_FAILURE() << "no error, expected '" << needle << "'";
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  std::string t = good;
  t.replace(t.find("*NSET, NSET=TIP3"), 16, "*NSET, NSET=TIPX");
  expectError(t, "'TIP3'");
  t = good.substr(0, good.find("*STEP, PERTURBATION"));
  expectError(t, "no *FREQUENCY step");
  t = good;
  t.replace(t.find("*STEP, PERTURBATION"), 19, "*STEP");
  expectError(t, "lacks PERTURBATION");
  t = good;
  t.replace(t.find("*DENSITY\n1000"), 14, "*DENSITY\nx000");
  expectError(t, "bad.inp:");
  t = good;
  t.insert(t.find("*MATERIAL"), "*INCLUDE, INPUT=other.inp\n");
  expectError(t, "*INCLUDE");
  o.results_base = dir + "/no_such_run";
  expectError(good, "no_such_run.dat");
  o.results_base.clear();
  o.ccx = "no_such_ccx_program";
  expectError(good, "no_such_ccx_program");
}

TEST(FemCompare, IdenticalAndPermutedModels) {
  const sail::SailFem fem = sail::buildSailFem(smallSail());
  sail::ExportOptions eo;
  eo.modes = 8;
  const sail::ModalModelData a = sail::exportSailModalModel(fem, eo).data;
  const sail::ModelComparison same = sail::compareModalModels(a, a);
  for (int k = 0; k < 8; ++k) {
    EXPECT_EQ(same.pair[k], k);
    EXPECT_NEAR(same.pair_mac[k], 1.0, 1e-12);
    EXPECT_NEAR(same.bhat_diff[k], 0.0, 1e-14);
  }
  EXPECT_EQ(same.common_nodes, a.nodes.rows());
  // B: modes 1 and 2 swapped, mode 3 sign-flipped, nodes sorted by x (stable, so that
  // coincident nodes, e.g. neighbouring quadrants' free edges, keep their order), with the
  // triangles and boom segments renumbered to follow their nodes (the matching keeps boom and
  // membrane nodes, and the quadrants, apart).
  sail::ModalModelData b = a;
  const std::vector<int> perm{1, 0, 2, 3, 4, 5, 6, 7};
  const int nn = static_cast<int>(a.nodes.rows());
  std::vector<int> order(nn);
  for (int i = 0; i < nn; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](int x, int y) { return a.nodes(x, 0) < a.nodes(y, 0); });
  for (int k = 0; k < 8; ++k) {
    const double s = k == 2 ? -1.0 : 1.0;
    b.omega[k] = a.omega[perm[k]];
    b.B_hat.row(k) = s * a.B_hat.row(perm[k]);
    b.Q_hat.row(k) = s * a.Q_hat.row(perm[k]);
    for (int i = 0; i < nn; ++i) {
      b.nodes.row(i) = a.nodes.row(order[i]);
      b.Phi_nodes.block(3 * i, k, 3, 1) = s * a.Phi_nodes.block(3 * order[i], perm[k], 3, 1);
    }
  }
  std::vector<int> renumber(nn);
  for (int i = 0; i < nn; ++i) renumber[order[i]] = i;
  for (Eigen::Index t = 0; t < b.triangles.rows(); ++t)
    for (int k = 0; k < 3; ++k) b.triangles(t, k) = renumber[a.triangles(t, k)];
  for (Eigen::Index e = 0; e < b.boom_segments.rows(); ++e)
    for (int k = 0; k < 2; ++k) b.boom_segments(e, k) = renumber[a.boom_segments(e, k)];
  const sail::ModelComparison c = sail::compareModalModels(a, b);
  EXPECT_EQ(c.matched_nodes, nn);
  for (int k = 0; k < 8; ++k) {
    EXPECT_EQ(c.pair[k], perm[k]);
    EXPECT_NEAR(c.pair_mac[k], 1.0, 1e-12);
    EXPECT_NEAR(c.bhat_diff[k], 0.0, 1e-14);
    EXPECT_NEAR(c.qhat_diff[k], 0.0, 1e-14);
  }
}

TEST(FemCompare, RichardsonRecoversOrderAndLimit) {
  // f = 1 + 2 h^1.5 at h = 1, 1/2, 1/3.
  std::vector<double> h{1.0, 0.5, 1.0 / 3}, f;
  for (double x : h) f.push_back(1 + 2 * std::pow(x, 1.5));
  double p = 0;
  EXPECT_NEAR(sail::richardsonExtrapolate(h, f, 2.0, &p), 1.0, 1e-9);
  EXPECT_NEAR(p, 1.5, 1e-9);
  // Two values with p = 2 given: exact for f = 3 - h^2.
  EXPECT_NEAR(sail::richardsonExtrapolate({1.0, 0.5}, {2.0, 2.75}, 2.0), 3.0, 1e-12);
}

TEST(CalculixMassMatrix, OnePointMembraneMassReproducesIndependentCalculixModel) {
  // docs/fem_validation.md: the difference between the built-in model and CalculiX is mostly
  // the membrane mass matrix. With ccx's one-point M3D3 mass the built-in paper sail gives the
  // independent CalculiX model's first six frequencies (issue 13) to 5e-4, and its J comes out
  // low by the triangles' own rotary inertia (0.031 %).
  const sail::SailFem fem = sail::buildSailFem(sail::SailDescription{});
  sail::ExportOptions o;
  o.modes = 6;
  o.membrane_one_point_mass = true;
  const sail::SailModalExport ex = sail::exportSailModalModel(fem, o);
  const double ccx[6] = {0.009114, 0.009935, 0.010843, 0.010983, 0.010985, 0.011242};
  for (int k = 0; k < 6; ++k)
    EXPECT_NEAR(ex.data.omega[k] / (2 * sail::kPi) / ccx[k], 1.0, 5e-4) << "mode " << k + 1;
  o.membrane_one_point_mass = false;
  const sail::SailModalExport consistent = sail::exportSailModalModel(fem, o);
  EXPECT_NEAR(ex.data.mass / consistent.data.mass, 1.0, 1e-12);
  EXPECT_NEAR(ex.data.inertia(2, 2) / consistent.data.inertia(2, 2), 1.0 - 3.1e-4, 2e-5);
}

// Issue 27 items 10-11: decks that would make ccx spin or overflow, and a ccx that does not end.
namespace {

/// A stand-in for ccx that records its pid in $SAIL_FAKE_CCX_PID and sleeps (a ccx that spins).
std::string fakeSpinningCcx(const std::string& dir) {
  const std::string p = writeFile(dir, "spinning_ccx",
                                  "#!/bin/sh\necho $$ > \"$SAIL_FAKE_CCX_PID\"\nexec sleep 60\n");
  fs::permissions(p, fs::perms::owner_all);
  return p;
}

bool processGone(pid_t pid) {
  for (int k = 0; k < 100; ++k) {
    if (kill(pid, 0) != 0 && errno == ESRCH) return true;
    usleep(20000);
  }
  return false;
}

int countScratchFolders(const std::string& dir) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().rfind("sail_ccx_", 0) == 0) ++n;
  return n;
}

}  // namespace

TEST(FemCalculixFaults, NonFiniteNumbersAreRefusedWithTheirLine) {
  const std::string dir = scratch("faults_nonfinite");
  const std::string good = squareMembraneDeck(2, 100.0, 0.01, 1000, 1e7);
  for (const std::string bad : {"nan", "inf", "-inf", "1e999"}) {
    std::string t = good;
    const size_t at = t.find("*NODE");
    const size_t line_start = t.find('\n', at) + 1;
    const size_t comma = t.find(',', line_start);
    t.replace(comma + 1, t.find(',', comma + 1) - comma - 1, " " + bad);
    const int line = static_cast<int>(std::count(t.begin(), t.begin() + line_start, '\n')) + 1;
    const std::string p = writeFile(dir, "bad.inp", t);
    sail::CalculixImportOptions o;
    o.scratch_parent = dir;
    o.ccx = "no_such_ccx_program";  // refused before ccx would run
    try {
      sail::importCalculix(p, o);
      ADD_FAILURE() << bad << " accepted";
    } catch (const sail::InputError& e) {
      const std::string msg = e.what();
      const bool named = msg.find(p + ":" + std::to_string(line) + ": *NODE: '" + bad +
                                  "' is not a") != std::string::npos;
      EXPECT_TRUE(named) << msg;
    }
  }
  EXPECT_EQ(countScratchFolders(dir), 0);
}

TEST(FemCalculixFaults, IdsBeyond32BitsAndHugeGeneratedSetsAreRefused) {
  const std::string dir = scratch("faults_ids");
  const std::string good = squareMembraneDeck(2, 100.0, 0.01, 1000, 1e7);
  sail::CalculixImportOptions o;
  o.scratch_parent = dir;
  o.ccx = "no_such_ccx_program";
  auto errorOf = [&](const std::string& text) {
    try {
      sail::importCalculix(writeFile(dir, "bad.inp", text), o);
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  std::string t = good;
  t.insert(t.find("*ELEMENT"), "*NODE, NSET=NALL\n7000000000, 0, 0, 0\n");
  EXPECT_NE(errorOf(t).find("'7000000000' is out of range: CalculiX's ids and counts are 32-bit "
                            "integers, valid range [-2147483647, 2147483647]"),
            std::string::npos)
      << errorOf(t);
  // Up to the largest int: counted in 64 bits, read (then refused as undefined nodes, not
  // looping forever); a range of 2e9 members is refused naming its line.
  t = good;
  t.insert(t.find("*ELEMENT"), "*NSET, NSET=BIG, GENERATE\n2147483000, 2147483647\n");
  std::string e = errorOf(t);
  EXPECT_EQ(e.find("GENERATE"), std::string::npos) << e;
  t = good;
  t.insert(t.find("*ELEMENT"), "*NSET, NSET=BIG, GENERATE\n1, 2000000000\n");
  e = errorOf(t);
  EXPECT_NE(e.find("GENERATE from 1 to 2000000000 step 1 gives 2000000000 members, more than the "
                   "10000000 one line may generate"),
            std::string::npos)
      << e;
}

TEST(FemCalculixFaults, TimeLimitStopsCcx) {
  const std::string dir = scratch("faults_time_limit");
  const std::string deck = writeFile(dir, "sq.inp", squareMembraneDeck(2, 100.0, 0.01, 1000, 1e7));
  setenv("SAIL_FAKE_CCX_PID", (dir + "/ccx.pid").c_str(), 1);
  sail::CalculixImportOptions o;
  o.scratch_parent = dir;
  o.ccx = fakeSpinningCcx(dir);
  o.ccx_time_limit = 0.5;
  try {
    sail::importCalculix(deck, o);
    ADD_FAILURE() << "no error";
  } catch (const sail::IoError& e) {
    EXPECT_NE(std::string(e.what()).find("time limit of 0.5 s"), std::string::npos) << e.what();
  }
  std::ifstream in(dir + "/ccx.pid");
  pid_t pid = 0;
  ASSERT_TRUE(in >> pid);
  EXPECT_TRUE(processGone(pid));
  EXPECT_EQ(countScratchFolders(dir), 0);
}

TEST(FemCalculixFaults, SignalStopsCcxAndRemovesItsFolder) {
  const std::string dir = scratch("faults_signal");
  const std::string deck = writeFile(dir, "sq.inp", squareMembraneDeck(2, 100.0, 0.01, 1000, 1e7));
  const std::string pidfile = dir + "/ccx.pid";
  const std::string ccx = fakeSpinningCcx(dir);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    setenv("SAIL_FAKE_CCX_PID", pidfile.c_str(), 1);
    sail::CalculixImportOptions o;
    o.scratch_parent = dir;
    o.ccx = ccx;
    try {
      sail::importCalculix(deck, o);
    } catch (...) {
    }
    _exit(3);  // not reached when the signal ends the process
  }
  std::ifstream in;
  for (int k = 0; k < 500 && !fs::exists(pidfile); ++k) usleep(20000);
  usleep(100000);
  kill(child, SIGTERM);
  int status = 0;
  waitpid(child, &status, 0);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM) << "status " << status;
  in.open(pidfile);
  pid_t pid = 0;
  ASSERT_TRUE(in >> pid);
  EXPECT_TRUE(processGone(pid));
  EXPECT_EQ(countScratchFolders(dir), 0);
}
