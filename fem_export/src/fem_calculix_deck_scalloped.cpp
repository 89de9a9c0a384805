// The scalloped sail family as a CalculiX deck (docs/calculix.md, "The scalloped family's
// deck"): the built-in model's imposed pre-stress written as initial stresses (membranes,
// booms) and preloaded springs (cords), which are in equilibrium by themselves, so the static
// step leaves them as they are; membranes and cords share the hub and tip nodes with the booms.
#include <cmath>
#include <map>
#include <sstream>
#include <tuple>

#include "fem_calculix_deck_parts.h"
#include "sail/common/errors.h"
#include "sail/fem_export/fem_calculix.h"

namespace sail::ccxdeck {

namespace {

/// Integration points of ccx 2.20's expanded elements that take an initial stress: M3D3 (a
/// C3D6 wedge: one in-plane point, two through the thickness) and B32R with SECTION=PIPE
/// (two along the axis, eight around the tube).
constexpr int kMembranePoints = 2;
constexpr int kPipePoints = 16;

/// Nodes 1..n (the structure's), the boom mid-side nodes. The membranes and cords use the hub
/// and tip nodes themselves (the layout's corner "copies" are those nodes).
void writeScallopedNodes(std::ostream& os, const SailFem& fem, DeckLayout& L) {
  const FeStructure& s = fem.structure;
  L.n_fe = s.numNodes();
  os << "*NODE, NSET=NALL\n";
  for (int n = 0; n < s.numNodes(); ++n) writeNodeLine(os, n + 1, s.position(n), num20);
  L.next_node = s.numNodes() + 1;
  for (int j = 0; j < 4; ++j) {
    const std::array<int, 3> c = quadrantCorners(fem, j);
    for (int k = 0; k < 3; ++k) {
      L.corner[j][k] = c[k] + 1;
      L.corner_of[j][k] = c[k];
    }
  }
  for (const BeamElement& e : s.beams()) {
    L.boom_mid.push_back(L.next_node);
    writeNodeLine(os, L.next_node++, 0.5 * (s.position(e.n1) + s.position(e.n2)), num20);
  }
}

/// \p x to 12 significant digits.
double round12(double x) {
  std::ostringstream r;
  r.precision(12);
  r << x;
  return std::stod(r.str());
}

/// The cords: one SPRINGA per cable element with a force-elongation line through (0, T) of
/// slope EA/L (ccx counts the spring force of the undeformed deck as a pre-stress: it enters
/// the static step's equilibrium and the perturbation step's geometric stiffness T/L
/// (I - e e^T)); their mass as point masses mu L / 2 at both ends (springs have none).
void writeCords(std::ostream& os, const SailFem& fem, const DeckLayout& L, double fs, int& elem) {
  const FeStructure& s = fem.structure;
  // Grouped by (T, EA/L, L) to 12 digits (the arcs of the four quadrants differ in round-off
  // only); each group is written with the values of its first element.
  struct Group {
    double T = 0, k = 0, len = 0;
    std::vector<std::array<int, 2>> members;
  };
  std::map<std::tuple<double, double, double>, Group> springs;

  std::map<int, double> node_mass;  // deck node -> [kg]
  for (size_t k = 0; k < s.cables().size(); ++k) {
    const CableElement& c = s.cables()[k];
    if (c.sliding)
      throw InputError(fem.sail.source_file + ": the CalculiX deck writer has no sliding cords");
    const int q = fem.cord_quadrant[k] - 1;
    const std::array<int, 2> n{membraneNode(L, q, c.n1), membraneNode(L, q, c.n2)};
    const double len = (s.position(c.n2) - s.position(c.n1)).norm();
    Group& g = springs[{round12(c.tension), round12(c.EA / len), round12(len)}];
    if (g.members.empty()) g = Group{c.tension, c.EA / len, len, {}};
    g.members.push_back(n);
    for (int a : n) node_mass[a] += 0.5 * c.mu * len;
  }
  int set = 0;
  for (const auto& [key, g] : springs) {
    const double T = g.T, k = g.k, len = g.len;
    const auto& members = g.members;
    const std::string name = "CORD" + std::to_string(++set);
    os << "*ELEMENT, TYPE=SPRINGA, ELSET=" << name << "\n";
    for (const auto& n : members) os << elem++ << ", " << n[0] << ", " << n[1] << "\n";
    const double d = 0.5 * len;  // [m] elongations +-d: ccx keeps the force constant beyond
    os << "*SPRING, ELSET=" << name << ", NONLINEAR\n\n"
       << num20((T - k * d) * fs) << ", " << num20(-d) << "\n"
       << num20(T * fs) << ", 0.\n"
       << num20((T + k * d) * fs) << ", " << num20(d) << "\n";
  }
  os << "*ELSET, ELSET=CORDS\n";
  for (int k = 1; k <= set; ++k) os << (k > 1 ? (k % 8 == 1 ? ",\n" : ", ") : "") << "CORD" << k;
  os << "\n";
  // Point masses grouped by value to 12 digits (written with the first node's value).
  std::map<double, std::pair<double, std::vector<int>>> by_mass;
  for (const auto& [n, m] : node_mass) {
    auto& g = by_mass[round12(m)];
    if (g.second.empty()) g.first = m;
    g.second.push_back(n);
  }
  set = 0;
  for (const auto& [key, g] : by_mass) {
    const std::string name = "MCORD" + std::to_string(++set);
    os << "*ELEMENT, TYPE=MASS, ELSET=" << name << "\n";
    for (int n : g.second) os << elem++ << ", " << n << "\n";
    os << "*MASS, ELSET=" << name << "\n" << num20(g.first) << "\n";
  }
}

/// One *INITIAL CONDITIONS line per integration point: xx, yy, zz, xy, xz, yz (global axes).
void writeStressLines(std::ostream& os, int elem, int points, const Eigen::Matrix3d& S) {
  for (int p = 1; p <= points; ++p)
    os << elem << ", " << p << ", " << num20(S(0, 0)) << ", " << num20(S(1, 1)) << ", "
       << num20(S(2, 2)) << ", " << num20(S(0, 1)) << ", " << num20(S(0, 2)) << ", "
       << num20(S(1, 2)) << "\n";
}

/// The imposed pre-stress: sigma0 of every membrane at the equivalent thickness (sigma t
/// kept) and N / A along every boom element, in deck units (x fs).
void writeInitialStresses(std::ostream& os, const SailFem& fem, const std::vector<int>& memb_id,
                          const std::vector<int>& beam_id, double fs,
                          const CalculixDeckOptions& o) {
  const FeStructure& s = fem.structure;
  os << "*INITIAL CONDITIONS, TYPE=STRESS\n";
  for (size_t t = 0; t < s.membranes().size(); ++t) {
    const MembraneElement& e = s.membranes()[t];
    Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
    S.topLeftCorner<2, 2>() = e.sigma0 * (e.t / o.membrane_thickness) * fs;
    writeStressLines(os, memb_id[t], kMembranePoints, S);
  }
  for (size_t k = 0; k < s.beams().size(); ++k) {
    const BeamElement& b = s.beams()[k];
    const Eigen::Vector3d e = (s.position(b.n2) - s.position(b.n1)).normalized();
    const Eigen::Matrix3d S = b.axial_force / b.section.A * fs * e * e.transpose();
    writeStressLines(os, beam_id[k], kPipePoints, S);
  }
}

/// Largest nodal imbalance [N] of the imposed state (membrane sigma0, cord tensions, boom
/// axial forces) away from the hub, which the static step clamps.
double imposedResidual(const SailFem& fem) {
  const FeStructure& s = fem.structure;
  std::vector<Eigen::Vector3d> f(s.numNodes(), Eigen::Vector3d::Zero());
  for (const MembraneElement& e : s.membranes()) {
    const CstGeometry g = calcCstGeometry(
        s.position(e.n[0]).head<2>(), s.position(e.n[1]).head<2>(), s.position(e.n[2]).head<2>());
    for (int a = 0; a < 3; ++a) f[e.n[a]].head<2>() += e.t * g.area * e.sigma0 * g.grad.col(a);
  }
  auto axial = [&](int n1, int n2, double N) {
    const Eigen::Vector3d d = (s.position(n2) - s.position(n1)).normalized();
    f[n1] -= N * d;
    f[n2] += N * d;
  };
  for (const CableElement& c : s.cables()) axial(c.n1, c.n2, c.tension);
  for (const BeamElement& b : s.beams()) axial(b.n1, b.n2, b.axial_force);
  double r = 0;
  for (int n = 0; n < s.numNodes(); ++n)
    if (n != fem.hub_node) r = std::max(r, f[n].norm());
  return r;
}

void writeScallopedSteps(std::ostream& os, const SailFem& fem, const CalculixDeckOptions& o) {
  os << "** Step 1: linear static step on the imposed pre-stress, which is in equilibrium by\n"
        "** itself: displacements ~0 and stresses unchanged (printed for the check).\n"
        "*STEP\n*STATIC\n*BOUNDARY\n"
     << fem.hub_node + 1 << ", 1, 6\nMEMBINNER, 3, 3\n"
     << "*NODE PRINT, NSET=NALL\nU\n*EL PRINT, ELSET=PRESTRESSED\nS\n*END STEP\n"
        "** Step 2: free-free modes about the pre-stressed state.\n"
        "*STEP, PERTURBATION\n*FREQUENCY\n"
     << o.frequencies << "\n*BOUNDARY, OP=NEW\n*NODE PRINT, NSET=NALL\nU\n*END STEP\n";
}

}  // namespace

std::string writeScallopedDeck(const SailFem& fem, const CalculixDeckOptions& o) {
  double scale = 0;  // [N] the largest imposed member force
  for (const CableElement& c : fem.structure.cables()) scale = std::max(scale, c.tension);
  for (const BeamElement& b : fem.structure.beams())
    scale = std::max(scale, std::abs(b.axial_force));
  const double residual = imposedResidual(fem);
  if (!(residual <= 1e-9 * scale))
    throw NumericalError(fem.sail.source_file +
                         ": the imposed pre-stress is out of equilibrium "
                         "by " +
                         formatNumber(residual) + " N (largest member force " +
                         formatNumber(scale) + " N); the CalculiX static step would change it");
  const double fs = o.time_unit * o.time_unit;  // force, stress and E scale of the deck
  std::ostringstream os;
  os << "*HEADING\nsailsim " << fem.sail.name << " (scalloped): time unit " << num20(o.time_unit)
     << " s (forces x" << num20(fs) << "), membrane thickness " << num20(o.membrane_thickness)
     << " m (E t, rho t kept)\n";
  DeckLayout L;
  writeScallopedNodes(os, fem, L);
  int elem = 1;
  const std::vector<int> memb_id = writeMembranes(os, fem, L, fs, o, elem, num20);
  const std::vector<int> beam_id = writeBooms(os, fem, L, fs, elem, num20);
  writeCords(os, fem, L, fs, elem);
  const std::vector<int> ends = writeHub(os, fem, L, fs, elem, num20);
  writeVaneMasses(os, fem, elem, num20);
  writeSets(os, fem, L, ends);
  os << "*ELSET, ELSET=PRESTRESSED\nMEMBRANE, BOOMS\n";
  writeInitialStresses(os, fem, memb_id, beam_id, fs, o);
  writeScallopedSteps(os, fem, o);
  return os.str();
}

}  // namespace sail::ccxdeck
