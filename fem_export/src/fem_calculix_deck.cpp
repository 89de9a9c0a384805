// The built-in sail description as a CalculiX deck (docs/calculix.md, "The deck that
// fem_export --solver calculix writes"): the parts both families share, and the straight
// family's deck (corner loads in the pre-stress step). The scalloped family's deck is in
// fem_calculix_deck_scalloped.cpp.
#include <array>
#include <cmath>
#include <iomanip>
#include <map>
#include <sstream>
#include <stdexcept>

#include "fem_calculix_deck_parts.h"
#include "sail/common/errors.h"
#include "sail/fem_export/fem_calculix.h"
#include "sail/geometry/constants.h"

namespace sail {

namespace ccxdeck {

namespace {

std::string withPrecision(double x, int digits) {
  std::ostringstream os;
  os << std::setprecision(digits) << x;
  std::string t = os.str();
  if (t.find_first_of(".eEn") == std::string::npos) t += ".";  // ccx reads integers as int
  return t;
}

void writeMaterialOrtho(std::ostream& os, const std::string& name, double E, double G, double rho,
                        NumFormat num) {
  os << "*MATERIAL, NAME=" << name << "\n*ELASTIC, TYPE=ENGINEERING CONSTANTS\n"
     << num(E) << ", " << num(E) << ", " << num(E) << ", 0., 0., 0., " << num(G) << ", " << num(G)
     << "\n"
     << num(G) << ", 0.\n*DENSITY\n"
     << num(rho) << "\n";
}

}  // namespace

std::string num(double x) { return withPrecision(x, 17); }

std::string num20(double x) {
  for (int digits = 17; digits > 6; --digits) {
    const std::string t = withPrecision(x, digits);
    if (t.size() <= 20) return t;
  }
  return withPrecision(x, 6);
}

std::array<int, 3> quadrantCorners(const SailFem& fem, int j) {
  return {fem.hub_node, fem.tip_node[j], fem.tip_node[(j + 1) % 4]};
}

void writeNodeLine(std::ostream& os, int id, const Eigen::Vector3d& p, NumFormat num) {
  os << id << ", " << num(p.x()) << ", " << num(p.y()) << ", " << num(p.z()) << "\n";
}

int membraneNode(const DeckLayout& L, int quadrant, int n) {
  for (int k = 0; k < 3; ++k)
    if (L.corner_of[quadrant][k] == n) return L.corner[quadrant][k];
  return n + 1;
}

std::vector<int> writeMembranes(std::ostream& os, const SailFem& fem, const DeckLayout& L,
                                double fs, const CalculixDeckOptions& o, int& elem, NumFormat num) {
  const MembraneDescription& md = fem.sail.membrane;
  std::vector<int> id(fem.triangles.size(), 0);
  for (int j = 0; j < 4; ++j) {
    os << "*ELEMENT, TYPE=M3D3, ELSET=Q" << j + 1 << "\n";
    for (size_t t = 0; t < fem.triangles.size(); ++t) {
      if (fem.triangle_quadrant[t] != j + 1) continue;
      id[t] = elem;
      os << elem++;
      for (int a = 0; a < 3; ++a) os << ", " << membraneNode(L, j, fem.triangles[t][a]);
      os << "\n";
    }
  }
  os << "*ELSET, ELSET=MEMBRANE\nQ1, Q2, Q3, Q4\n";
  const double r = md.thickness / o.membrane_thickness;
  os << "*MATERIAL, NAME=FILM\n*ELASTIC\n"
     << num(md.youngs_modulus * r * fs) << ", " << num(md.poisson_ratio) << "\n*DENSITY\n"
     << num(md.density * r) << "\n";
  os << "*MEMBRANE SECTION, ELSET=MEMBRANE, MATERIAL=FILM\n" << num(o.membrane_thickness) << "\n";
  return id;
}

std::pair<double, double> pipeOf(double A, double I) {
  const double s = 4 * I / A, d = A / sail::kPi;  // ro^2 + ri^2, ro^2 - ri^2
  const double ro = std::sqrt(0.5 * (s + d)), ri = std::sqrt(0.5 * (s - d));
  return {ro, ro - ri};
}

std::vector<int> writeBooms(std::ostream& os, const SailFem& fem, const DeckLayout& L, double fs,
                            int& elem, NumFormat num) {
  const BoomDescription& b = fem.sail.boom;
  os << "*ELEMENT, TYPE=B32R, ELSET=BOOMS\n";
  const auto& beams = fem.structure.beams();
  std::vector<int> id;
  for (size_t k = 0; k < beams.size(); ++k) {
    id.push_back(elem);
    os << elem++ << ", " << beams[k].n1 + 1 << ", " << L.boom_mid[k] << ", " << beams[k].n2 + 1
       << "\n";
  }
  const double G = b.youngs_modulus / (2 * (1 + b.poisson_ratio));
  writeMaterialOrtho(os, "BOOM", b.youngs_modulus * fs, G * fs, b.density, num);
  const auto [ro, tw] = pipeOf(b.area, b.second_moment);
  os << "*BEAM SECTION, ELSET=BOOMS, MATERIAL=BOOM, SECTION=PIPE\n"
     << num(ro) << ", " << num(tw) << "\n0., 0., 1.\n";
  return id;
}

std::vector<int> writeHub(std::ostream& os, const SailFem& fem, DeckLayout& L, double fs, int& elem,
                          NumFormat num) {
  const SailDescription& sd = fem.sail;
  const Eigen::Vector3d I = sd.hub_inertia;
  const double a = std::max(1.0, std::sqrt(2 * I.sum() / sd.hub_mass));  // [m] spoke length
  const Eigen::Vector3d mk(I[1] + I[2] - I[0], I[0] + I[2] - I[1], I[0] + I[1] - I[2]);
  const Eigen::Vector3d m_axis = mk / (4 * a * a);  // [kg] at each end of axis k
  const double m_centre = sd.hub_mass - 2 * m_axis.sum();
  if ((mk.array() < 0).any() || m_centre < 0)
    throw sail::InputError(
        "calculix deck: hub.inertia violates the triangle inequality (no point-mass model)");
  std::array<Eigen::Vector3d, 3> e{Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                   Eigen::Vector3d::UnitZ()};
  if (std::abs(I[0] - I[1]) <= 1e-12 * I.maxCoeff()) {  // diagonal spokes stay off the booms
    e[0] = Eigen::Vector3d(1, 1, 0).normalized();
    e[1] = Eigen::Vector3d(-1, 1, 0).normalized();
  }
  const Eigen::Vector3d hub = fem.structure.position(fem.hub_node);
  std::vector<int> ends, mids;
  std::ostringstream nodes;
  nodes << "*NODE, NSET=NALL\n";
  for (int k = 0; k < 3; ++k)
    for (int sgn : {1, -1}) {
      const Eigen::Vector3d pe = hub + sgn * a * e[k], pm = hub + 0.5 * sgn * a * e[k];
      mids.push_back(L.next_node);
      writeNodeLine(nodes, L.next_node++, pm, num20);
      ends.push_back(L.next_node);
      writeNodeLine(nodes, L.next_node++, pe, num20);
    }
  os << nodes.str();
  for (int k = 0; k < 3; ++k) {
    os << "*ELEMENT, TYPE=B32R, ELSET=" << (k < 2 ? "SPOKESXY" : "SPOKESZ") << "\n";
    for (int s = 0; s < 2; ++s)
      os << elem++ << ", " << fem.hub_node + 1 << ", " << mids[2 * k + s] << ", " << ends[2 * k + s]
         << "\n";
  }
  const BoomDescription& b = sd.boom;
  const double G = b.youngs_modulus / (2 * (1 + b.poisson_ratio));
  writeMaterialOrtho(os, "SPOKE", 100 * b.youngs_modulus * fs, 100 * G * fs, 1e-6 * b.density, num);
  const auto [ro, tw] = pipeOf(b.area, b.second_moment);
  os << "*BEAM SECTION, ELSET=SPOKESXY, MATERIAL=SPOKE, SECTION=PIPE\n"
     << num(ro) << ", " << num(tw) << "\n0., 0., 1.\n";
  os << "*BEAM SECTION, ELSET=SPOKESZ, MATERIAL=SPOKE, SECTION=PIPE\n"
     << num(ro) << ", " << num(tw) << "\n1., 0., 0.\n";
  auto mass = [&](const std::string& set, int node, double m) {
    os << "*ELEMENT, TYPE=MASS, ELSET=" << set << "\n"
       << elem++ << ", " << node << "\n*MASS, ELSET=" << set << "\n"
       << num(m) << "\n";
  };
  mass("MHUB", fem.hub_node + 1, m_centre);
  for (int k = 0; k < 6; ++k) mass("MSPOKE" + std::to_string(k + 1), ends[k], m_axis[k / 2]);
  return ends;
}

void writeVaneMasses(std::ostream& os, const SailFem& fem, int& elem, NumFormat num) {
  if (fem.sail.vane_inertia.squaredNorm() > 0)
    throw sail::InputError("calculix deck: vanes.inertia must be 0 (point masses only)");
  for (int i = 0; i < 4; ++i)
    os << "*ELEMENT, TYPE=MASS, ELSET=MVANE" << i + 1 << "\n"
       << elem++ << ", " << fem.tip_node[i] + 1 << "\n*MASS, ELSET=MVANE" << i + 1 << "\n"
       << num(fem.sail.vane_mass) << "\n";
}

void writeSets(std::ostream& os, const SailFem& fem, const DeckLayout& L,
               const std::vector<int>& spoke_ends) {
  os << "*NSET, NSET=HUB\n" << fem.hub_node + 1;
  for (int n : spoke_ends) os << ", " << n;
  os << "\n";
  for (int i = 0; i < 4; ++i)
    os << "*NSET, NSET=TIP" << i + 1 << "\n" << fem.tip_node[i] + 1 << "\n";
  os << "*NSET, NSET=S1\n";
  for (size_t k = 0; k < fem.probe_s1.size(); ++k)
    os << (k ? ", " : "") << fem.probe_s1[k].first + 1;
  os << "\n*NSET, NSET=MEMBINNER\n";
  int count = 0;
  for (int n = 0; n < L.n_fe; ++n)
    if (fem.node_boom[n] < 0) os << (count++ ? (count % 8 == 1 ? ",\n" : ", ") : "") << n + 1;
  os << "\n";
}

}  // namespace ccxdeck

namespace {

using namespace ccxdeck;

void writeNodes(std::ostream& os, const SailFem& fem, DeckLayout& L) {
  const FeStructure& s = fem.structure;
  L.n_fe = s.numNodes();
  os << "*NODE, NSET=NALL\n";
  for (int n = 0; n < s.numNodes(); ++n) writeNodeLine(os, n + 1, s.position(n), num20);
  L.next_node = s.numNodes() + 1;
  for (int j = 0; j < 4; ++j) {
    const std::array<int, 3> c = quadrantCorners(fem, j);
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) centroid += s.position(c[k]) / 3.0;
    for (int k = 0; k < 3; ++k) {
      L.corner[j][k] = L.next_node++;
      L.corner_of[j][k] = c[k];
      // Offset 1e-5 L_b outward along the corner force: the axial spring needs a direction.
      const Eigen::Vector3d a = (s.position(c[k]) - centroid).normalized();
      writeNodeLine(os, L.corner[j][k], s.position(c[k]) + 1e-5 * fem.boom_length * a, num20);
    }
  }
  for (const BeamElement& e : s.beams()) {
    L.boom_mid.push_back(L.next_node);
    writeNodeLine(os, L.next_node++, 0.5 * (s.position(e.n1) + s.position(e.n2)), num20);
  }
}

void writeConnections(std::ostream& os, const SailFem& fem, const DeckLayout& L, double fs,
                      const CalculixDeckOptions& o, int& elem) {
  // The five-point connection (docs/calculix.md): each membrane corner copy follows its
  // structure node out of plane and in the in-plane direction perpendicular to its corner
  // force. The three perpendicular lines of a quadrant are not concurrent, so these ties are
  // statically determinate supports of the quadrant: they carry nothing under the
  // self-equilibrated corner loads, and the pre-stress is exactly the membrane's own.
  const FeStructure& s = fem.structure;
  // Along the corner force: a soft axial spring (it takes a fraction ~ its stiffness over the
  // membrane's of the corner force during the pre-stress step; docs/calculix.md).
  const MembraneDescription& md = fem.sail.membrane;
  const double k_a = o.corner_spring * md.youngs_modulus * md.thickness;  // [N/m]
  os << "*ELEMENT, TYPE=SPRINGA, ELSET=CONNA\n";
  for (int j = 0; j < 4; ++j)
    for (int k = 0; k < 3; ++k)
      os << elem++ << ", " << L.corner[j][k] << ", " << L.corner_of[j][k] + 1 << "\n";
  os << "*SPRING, ELSET=CONNA\n\n" << num(k_a * fs) << "\n";
  os << "*EQUATION\n";
  for (int j = 0; j < 4; ++j) {
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) centroid += s.position(L.corner_of[j][k]) / 3.0;
    for (int k = 0; k < 3; ++k) {
      const int m = L.corner[j][k], b = L.corner_of[j][k] + 1;
      os << "2\n" << m << ", 3, 1., " << b << ", 3, -1.\n";
      const Eigen::Vector3d a = (s.position(L.corner_of[j][k]) - centroid).normalized();
      const Eigen::Vector2d e(-a.y(), a.x());
      const int d = std::abs(e.x()) >= std::abs(e.y()) ? 0 : 1;  // dependent DOF first
      os << "4\n"
         << m << ", " << d + 1 << ", " << num(e[d]) << ", " << m << ", " << 2 - d << ", "
         << num(e[1 - d]) << ", " << b << ", " << d + 1 << ", " << num(-e[d]) << ", " << b << ", "
         << 2 - d << ", " << num(-e[1 - d]) << "\n";
    }
  }
}

void writeSteps(std::ostream& os, const SailFem& fem, const DeckLayout& L, double fs,
                const CalculixDeckOptions& o) {
  const FeStructure& s = fem.structure;
  const double c = fem.prestress.c;
  os << "** Step 1: linear pre-stress. Corner forces F_k = c (v_k - centroid) on each quadrant's\n"
        "** corner copies, -F_k on the boom nodes; hub clamped, membrane held out of plane.\n"
        "*STEP\n*STATIC\n*BOUNDARY\n"
     << fem.hub_node + 1 << ", 1, 6\nMEMBINNER, 3, 3\n*CLOAD\n";
  std::map<std::pair<int, int>, double> boom_load;  // summed: repeated CLOAD lines replace
  for (int j = 0; j < 4; ++j) {
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) centroid += s.position(L.corner_of[j][k]) / 3.0;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d F = c * fs * (s.position(L.corner_of[j][k]) - centroid);
      for (int a = 0; a < 2; ++a) {
        os << L.corner[j][k] << ", " << a + 1 << ", " << num(F[a]) << "\n";
        boom_load[{L.corner_of[j][k] + 1, a + 1}] -= F[a];
      }
    }
  }
  for (const auto& [key, f] : boom_load)
    os << key.first << ", " << key.second << ", " << num(f) << "\n";
  os << "*END STEP\n"
        "** Step 2: free-free modes about the pre-stressed state.\n"
        "*STEP, PERTURBATION\n*FREQUENCY\n"
     << o.frequencies << "\n*BOUNDARY, OP=NEW\n*NODE PRINT, NSET=NALL\nU\n*END STEP\n";
}

void checkDeckOptions(const SailFem& fem, const CalculixDeckOptions& o) {
  const bool divisions_ok = fem.sail.scalloped() || fem.sail.membrane.divisions >= 2;
  if (!(o.time_unit > 0) || !(o.membrane_thickness > 0) || o.frequencies < 7 || !divisions_ok)
    throw sail::InputError(
        "calculix deck: time unit and thickness must be > 0, at least 7 "
        "frequencies requested and membrane.divisions >= 2");
}

/// The straight family's deck: corner copies with determinate ties and soft springs, corner
/// loads in a linear static step (docs/calculix.md).
std::string writeStraightDeck(const SailFem& fem, const CalculixDeckOptions& o) {
  // The deck's corner ties (docs/calculix.md) carry nothing in the static step, which is what
  // keeps the membrane pre-stress exact; cords anchored at the corners would need them to carry
  // the cord tension. Not written: refused rather than silently left out.
  if (fem.sail.edge_cord.enabled)
    throw InputError(fem.sail.source_file +
                     ": key 'edge_cord.enabled' = true: the CalculiX deck writer "
                     "(fem_export --solver calculix) does not write edge cords; valid value "
                     "false for this solver (use the built-in solver for sails with cords)");
  const double fs = o.time_unit * o.time_unit;  // force, stress and E scale of the deck
  std::ostringstream os;
  os << "*HEADING\nsailsim " << fem.sail.name << ": time unit " << num(o.time_unit)
     << " s (forces x" << num(fs) << "), membrane thickness " << num(o.membrane_thickness)
     << " m (E t, rho t kept)\n";
  DeckLayout L;
  writeNodes(os, fem, L);
  int elem = 1;
  writeMembranes(os, fem, L, fs, o, elem, num);
  writeBooms(os, fem, L, fs, elem, num);
  const std::vector<int> ends = writeHub(os, fem, L, fs, elem, num);
  writeVaneMasses(os, fem, elem, num);
  writeConnections(os, fem, L, fs, o, elem);
  writeSets(os, fem, L, ends);
  writeSteps(os, fem, L, fs, o);
  return os.str();
}

}  // namespace

std::string writeCalculixDeck(const SailFem& fem, const CalculixDeckOptions& o) {
  checkDeckOptions(fem, o);
  return fem.sail.scalloped() ? ccxdeck::writeScallopedDeck(fem, o) : writeStraightDeck(fem, o);
}

}  // namespace sail
