#include "sail/fem_export/sail_fem.h"

#include <Eigen/SparseCholesky>
#include <cmath>
#include <map>
#include <stdexcept>

#include "sail/common/errors.h"
#include "sail/fem_export/scallop.h"
#include "sail/geometry/constants.h"
#include "sail/geometry/frames.h"

namespace sail {

namespace {

/// Structured mesh of one quadrant with n divisions per leg: grid point (a, b), a + b <= n,
/// at hub + (a/n)(tip_j - hub) + (b/n)(tip_j+1 - hub).
struct QuadrantGrid {
  int n = 0;
  std::vector<int> node;  // global node of grid point, index gridIndex(a, b)
  int index(int a, int b) const { return a * (n + 1) - a * (a - 1) / 2 + b; }
};

/// In-plane stiffness triplets of a quadrant's membrane elements (their CST geometry in \p geom)
/// and edge cords, in the local numbering \p local (2 DOFs per node).
std::vector<Eigen::Triplet<double>> assembleInPlaneStiffness(
    const FeStructure& s, const std::vector<MembraneElement>& elems,
    const std::vector<CableElement>& cables, const std::map<int, int>& local,
    std::vector<CstGeometry>& geom) {
  std::vector<Eigen::Triplet<double>> trip;
  geom.reserve(elems.size());
  for (const MembraneElement& e : elems) {
    const CstGeometry g = calcCstGeometry(
        s.position(e.n[0]).head<2>(), s.position(e.n[1]).head<2>(), s.position(e.n[2]).head<2>());
    geom.push_back(g);
    const Matrix6d k = calcCstStiffness(g, e.E, e.nu, e.t);
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b)
        for (int i = 0; i < 2; ++i)
          for (int j = 0; j < 2; ++j)
            trip.emplace_back(2 * local.at(e.n[a]) + i, 2 * local.at(e.n[b]) + j,
                              k(2 * a + i, 2 * b + j));
  }
  for (const CableElement& c : cables) {
    const Eigen::Vector2d d = s.position(c.n2).head<2>() - s.position(c.n1).head<2>();
    const Eigen::Matrix2d k = c.EA / d.norm() * d * d.transpose() / d.squaredNorm();
    const int ia = 2 * local.at(c.n1), ib = 2 * local.at(c.n2);
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j) {
        trip.emplace_back(ia + i, ia + j, k(i, j));
        trip.emplace_back(ib + i, ib + j, k(i, j));
        trip.emplace_back(ia + i, ib + j, -k(i, j));
        trip.emplace_back(ib + i, ia + j, -k(i, j));
      }
  }
  return trip;
}

/// Displacements under the unit corner forces (from the centroid to each corner), with three
/// supports: both components at corner 0, and at corner 1 the component along which an
/// in-plane rotation about corner 0 moves it most.
Eigen::VectorXd solveUnitCornerLoad(const FeStructure& s,
                                    const std::vector<Eigen::Triplet<double>>& trip,
                                    const std::map<int, int>& local,
                                    const std::array<int, 3>& corner,
                                    const Eigen::Vector2d& centroid) {
  const int n = 2 * static_cast<int>(local.size());
  Eigen::VectorXd f = Eigen::VectorXd::Zero(n);
  for (int k = 0; k < 3; ++k)
    f.segment<2>(2 * local.at(corner[k])) = s.position(corner[k]).head<2>() - centroid;
  const Eigen::Vector2d r = s.position(corner[1]).head<2>() - s.position(corner[0]).head<2>();
  const int c1 = std::abs(r.x()) > std::abs(r.y()) ? 1 : 0;
  std::vector<bool> fixed(n, false);
  fixed[2 * local.at(corner[0])] = fixed[2 * local.at(corner[0]) + 1] = true;
  fixed[2 * local.at(corner[1]) + c1] = true;
  std::vector<int> red(n, -1);
  int nr = 0;
  for (int i = 0; i < n; ++i)
    if (!fixed[i]) red[i] = nr++;
  std::vector<Eigen::Triplet<double>> rt;
  rt.reserve(trip.size());
  for (const auto& t : trip)
    if (red[t.row()] >= 0 && red[t.col()] >= 0)
      rt.emplace_back(red[t.row()], red[t.col()], t.value());
  SparseMatrixd K(nr, nr);
  K.setFromTriplets(rt.begin(), rt.end());
  Eigen::VectorXd fr(nr);
  for (int i = 0; i < n; ++i)
    if (red[i] >= 0) fr[red[i]] = f[i];
  Eigen::SimplicialLDLT<SparseMatrixd> ldlt(K);
  if (ldlt.info() != Eigen::Success)
    throw sail::NumericalError("pre-stress: in-plane quadrant stiffness factorisation failed");
  const Eigen::VectorXd ur = ldlt.solve(fr);
  Eigen::VectorXd u = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < n; ++i)
    if (red[i] >= 0) u[i] = ur[red[i]];
  return u;
}

/// Element stresses of one quadrant under unit corner-force scale (c = 1 N/m), in-plane
/// static problem with the in-plane rigid motion removed by three supports (statically
/// determinate, so they carry no load: the corner forces are self-equilibrated).
/// The quadrant's edge cords (if any) add their axial stiffness to the in-plane problem;
/// \p cable_force returns their axial forces under the unit load.
std::vector<Eigen::Matrix2d> solveQuadrantUnitStress(const FeStructure& s,
                                                     const std::vector<MembraneElement>& elems,
                                                     const std::vector<CableElement>& cables,
                                                     const std::vector<int>& nodes,
                                                     const std::array<int, 3>& corner,
                                                     const Eigen::Vector2d& centroid,
                                                     std::vector<double>& cable_force) {
  std::map<int, int> local;
  for (int g : nodes) local.emplace(g, static_cast<int>(local.size()));
  std::vector<CstGeometry> geom;
  const std::vector<Eigen::Triplet<double>> trip =
      assembleInPlaneStiffness(s, elems, cables, local, geom);
  const Eigen::VectorXd u = solveUnitCornerLoad(s, trip, local, corner, centroid);
  std::vector<Eigen::Matrix2d> sig;
  sig.reserve(elems.size());
  for (size_t k = 0; k < elems.size(); ++k) {
    const MembraneElement& e = elems[k];
    Eigen::Matrix<double, 6, 1> ue;
    for (int a = 0; a < 3; ++a) ue.segment<2>(2 * a) = u.segment<2>(2 * local.at(e.n[a]));
    const Eigen::Vector3d sv = calcPlaneStressD(e.E, e.nu) * calcCstB(geom[k]) * ue;
    Eigen::Matrix2d m;
    m << sv[0], sv[2], sv[2], sv[1];
    sig.push_back(m);
  }
  cable_force.clear();
  for (const CableElement& c : cables) {
    const Eigen::Vector2d d = s.position(c.n2).head<2>() - s.position(c.n1).head<2>();
    const Eigen::Vector2d du = u.segment<2>(2 * local.at(c.n2)) - u.segment<2>(2 * local.at(c.n1));
    cable_force.push_back(c.EA / d.norm() * du.dot(d / d.norm()));
  }
  return sig;
}

bool triangleContains(const FeStructure& s, const MembraneElement& e, const Eigen::Vector2d& p) {
  const Eigen::Vector2d a = s.position(e.n[0]).head<2>(), b = s.position(e.n[1]).head<2>(),
                        c = s.position(e.n[2]).head<2>();
  auto cross = [](const Eigen::Vector2d& u, const Eigen::Vector2d& v) {
    return u.x() * v.y() - u.y() * v.x();
  };
  const double tol = -1e-12 * (b - a).squaredNorm();
  return cross(b - a, p - a) >= tol && cross(c - b, p - b) >= tol && cross(a - c, p - c) >= tol;
}

using QuadrantGrids = std::array<QuadrantGrid, 4>;
using QuadrantElements = std::array<std::vector<int>, 4>;

BeamSection boomSection(const SailDescription& sail) {
  BeamSection sec;
  sec.E = sail.boom.youngs_modulus;
  sec.G = sail.boom.youngs_modulus / (2.0 * (1.0 + sail.boom.poisson_ratio));
  sec.A = sail.boom.area;
  sec.Iy = sec.Iz = sail.boom.second_moment;
  sec.J = sail.boom.torsion_constant;
  sec.rho = sail.boom.density;
  return sec;
}

/// Hub node and the four booms (nodes 0 .. 4 nb, hub first).
void addBooms(SailFem& m, const BeamSection& sec) {
  FeStructure& st = m.structure;
  const int nb = m.sail.boom.elements;
  const double L = m.boom_length;
  for (int i = 0; i < kNumVanes; ++i) m.boom_dir[i] = calcBoomDirection_B(i + 1);
  m.hub_node = st.addNode(Eigen::Vector3d::Zero(), true);
  m.node_boom.push_back(0);
  m.boom_nodes.resize(4);
  for (int i = 0; i < 4; ++i) {
    m.boom_nodes[i].push_back(m.hub_node);
    for (int k = 1; k <= nb; ++k) {
      m.boom_nodes[i].push_back(st.addNode(L * k / nb * m.boom_dir[i], true));
      m.node_boom.push_back(i + 1);
    }
    m.tip_node[i] = m.boom_nodes[i].back();
    for (int k = 0; k < nb; ++k) {
      BeamElement e;
      e.n1 = m.boom_nodes[i][k];
      e.n2 = m.boom_nodes[i][k + 1];
      e.section = sec;
      e.z_hint = Eigen::Vector3d::UnitZ();
      st.addBeam(e);
      m.boom_segments.push_back({e.n1, e.n2});
    }
  }
}

/// Membrane quadrants: corners are the hub and tip nodes (translations shared by index).
void addQuadrants(SailFem& m, QuadrantGrids& grids, QuadrantElements& quad_elems) {
  FeStructure& st = m.structure;
  const SailDescription& sail = m.sail;
  const int nd = sail.membrane.divisions;
  for (int j = 0; j < 4; ++j) {
    QuadrantGrid& q = grids[j];
    q.n = nd;
    q.node.assign((nd + 1) * (nd + 2) / 2, -1);
    const int ta = m.tip_node[j], tb = m.tip_node[(j + 1) % 4];
    const Eigen::Vector3d ea = st.position(ta) - st.position(m.hub_node);
    const Eigen::Vector3d eb = st.position(tb) - st.position(m.hub_node);
    for (int a = 0; a <= nd; ++a)
      for (int b = 0; a + b <= nd; ++b) {
        int node;
        if (a == 0 && b == 0)
          node = m.hub_node;
        else if (a == nd)
          node = ta;
        else if (b == nd)
          node = tb;
        else {
          node = st.addNode(st.position(m.hub_node) + ea * (double(a) / nd) + eb * (double(b) / nd),
                            false);
          m.node_boom.push_back(-(j + 1));
        }
        q.node[q.index(a, b)] = node;
      }
    auto addTri = [&](int n0, int n1, int n2) {
      MembraneElement e;
      e.n[0] = n0;
      e.n[1] = n1;
      e.n[2] = n2;
      e.E = sail.membrane.youngs_modulus;
      e.nu = sail.membrane.poisson_ratio;
      e.t = sail.membrane.thickness;
      e.rho = sail.membrane.density;
      quad_elems[j].push_back(static_cast<int>(st.membranes().size()));
      st.addMembrane(e);
      m.triangles.push_back({n0, n1, n2});
      m.triangle_quadrant.push_back(j + 1);
    };
    for (int a = 0; a < nd; ++a)
      for (int b = 0; a + b < nd; ++b) {
        addTri(q.node[q.index(a, b)], q.node[q.index(a + 1, b)], q.node[q.index(a, b + 1)]);
        if (a + b < nd - 1)
          addTri(q.node[q.index(a + 1, b)], q.node[q.index(a + 1, b + 1)],
                 q.node[q.index(a, b + 1)]);
      }
  }
  for (const MembraneElement& e : st.membranes())
    m.membrane_area += calcCstGeometry(st.position(e.n[0]).head<2>(), st.position(e.n[1]).head<2>(),
                                       st.position(e.n[2]).head<2>())
                           .area;
}

/// Edge cords (sail.edge_cord): one cable element per membrane edge segment of the outer edge
/// (tip j to tip j+1) of each quadrant, and with edges "all" also of its two edges beside the
/// booms (hub to tip j, hub to tip j+1; on the quadrant's own edge nodes, as the membrane).
/// The tension is set by the pre-stress (setMembranePrestress).
void addCords(SailFem& m, const QuadrantGrids& grids) {
  const EdgeCordDescription& cd = m.sail.edge_cord;
  if (!cd.enabled) return;
  const int nd = m.sail.membrane.divisions;
  for (int j = 0; j < 4; ++j) {
    const QuadrantGrid& q = grids[j];
    // Each edge as a list of grid points (a, b) from one corner to the other.
    std::vector<std::vector<std::pair<int, int>>> edges(1);
    for (int a = nd; a >= 0; --a) edges[0].push_back({a, nd - a});  // tip j -> tip j+1
    if (cd.allEdges()) {
      edges.emplace_back();
      edges.emplace_back();
      for (int k = 0; k <= nd; ++k) {
        edges[1].push_back({k, 0});  // hub -> tip j
        edges[2].push_back({0, k});  // hub -> tip j+1
      }
    }
    for (const auto& edge : edges) {
      const std::array<int, 2> ends{q.node[q.index(edge.front().first, edge.front().second)],
                                    q.node[q.index(edge.back().first, edge.back().second)]};
      for (size_t k = 0; k + 1 < edge.size(); ++k) {
        CableElement c;
        c.n1 = q.node[q.index(edge[k].first, edge[k].second)];
        c.n2 = q.node[q.index(edge[k + 1].first, edge[k + 1].second)];
        c.EA = cd.sliding() ? 0.0 : cd.youngs_modulus * cd.area;  // sliding: constant force
        c.sliding = cd.sliding();
        c.mu = cd.density * cd.area;
        c.tension = cd.tension;
        m.structure.addCable(c);
        m.cord_quadrant.push_back(j + 1);
        m.cord_ends.push_back(ends);
      }
    }
  }
}

/// s1: midpoint of quadrant 1's outer edge, grid point (n/2, n/2).
void setProbeS1(SailFem& m, const QuadrantGrid& q) {
  const int nd = q.n;
  if (nd % 2 == 0) {
    m.probe_s1 = {{q.node[q.index(nd / 2, nd / 2)], 1.0}};
  } else {
    m.probe_s1 = {{q.node[q.index(nd / 2, nd / 2 + 1)], 0.5},
                  {q.node[q.index(nd / 2 + 1, nd / 2)], 0.5}};
  }
  for (const auto& [node, w] : m.probe_s1) m.p_s1_B += w * m.structure.position(node);
}

/// Stress "at the centroid" (docs/theory.md section 5): area-weighted mean over the elements
/// sharing the centroid node if there is one, else the element containing the centroid.
Eigen::Matrix2d centroidStress(const FeStructure& st, const std::vector<MembraneElement>& elems,
                               const std::vector<Eigen::Matrix2d>& unit_stress,
                               const QuadrantGrid& q, const Eigen::Vector2d& centroid, int& count) {
  const int nd = q.n;
  Eigen::Matrix2d sc = Eigen::Matrix2d::Zero();
  count = 0;
  if (nd % 3 == 0) {
    const int cn = q.node[q.index(nd / 3, nd / 3)];
    double wsum = 0;
    for (size_t k = 0; k < elems.size(); ++k) {
      const MembraneElement& e = elems[k];
      if (e.n[0] == cn || e.n[1] == cn || e.n[2] == cn) {
        const double A =
            calcCstGeometry(st.position(e.n[0]).head<2>(), st.position(e.n[1]).head<2>(),
                            st.position(e.n[2]).head<2>())
                .area;
        sc += A * unit_stress[k];
        wsum += A;
        ++count;
      }
    }
    sc /= wsum;
  } else {
    for (size_t k = 0; k < elems.size(); ++k)
      if (triangleContains(st, elems[k], centroid)) {
        sc = unit_stress[k];
        count = 1;
        break;
      }
  }
  if (count == 0)
    throw sail::NumericalError("pre-stress: no element found at the quadrant centroid");
  return sc;
}

/// Pre-stress step 1: one quadrant at a time, unit corner-force scale; c per quadrant.
struct UnitPrestress {
  std::array<std::vector<Eigen::Matrix2d>, 4> stress;
  std::array<std::vector<int>, 4> cables;          ///< indices into structure.cables()
  std::array<std::vector<double>, 4> cable_force;  ///< [N] per unit c, same order
  std::array<std::array<Eigen::Vector2d, 3>, 4> corner_force;
  std::array<double, 4> c{};
};

UnitPrestress prestressStep1(SailFem& m, const QuadrantGrids& grids,
                             const QuadrantElements& quad_elems) {
  const FeStructure& st = m.structure;
  PrestressReport& pr = m.prestress;
  UnitPrestress u;
  for (int j = 0; j < 4; ++j) {
    const std::array<int, 3> corner{m.hub_node, m.tip_node[j], m.tip_node[(j + 1) % 4]};
    Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
    for (int k = 0; k < 3; ++k) centroid += st.position(corner[k]).head<2>() / 3.0;
    std::vector<MembraneElement> elems;
    for (int e : quad_elems[j]) elems.push_back(st.membranes()[e]);
    std::vector<CableElement> cables;
    for (size_t k = 0; k < st.cables().size(); ++k)
      if (m.cord_quadrant[k] == j + 1) {
        cables.push_back(st.cables()[k]);
        u.cables[j].push_back(static_cast<int>(k));
      }
    u.stress[j] = solveQuadrantUnitStress(st, elems, cables, grids[j].node, corner, centroid,
                                          u.cable_force[j]);
    for (int k = 0; k < 3; ++k) u.corner_force[j][k] = st.position(corner[k]).head<2>() - centroid;
    int count = 0;
    const Eigen::Matrix2d sc = centroidStress(st, elems, u.stress[j], grids[j], centroid, count);
    const double vm = calcVonMises(sc);
    if (!(vm > 0)) throw sail::NumericalError("pre-stress: zero stress at the quadrant centroid");
    u.c[j] =
        m.sail.corner_force_scale > 0 ? m.sail.corner_force_scale : m.sail.centroid_von_mises / vm;
    if (j == 0) {
      pr.centroid_stress = u.c[0] * sc;
      pr.centroid_elements = count;
    }
  }
  pr.c = u.c[0];
  pr.centroid_von_mises = calcVonMises(pr.centroid_stress);
  for (int k = 0; k < 3; ++k) pr.corner_force[k] = pr.c * u.corner_force[0][k].norm();
  return u;
}

/// Membrane pre-stress sigma0 = c sigma_unit and the compressive-stress statistics.
void setMembranePrestress(SailFem& m, const QuadrantElements& quad_elems, const UnitPrestress& u) {
  PrestressReport& pr = m.prestress;
  const double target = m.sail.centroid_von_mises;
  int n_comp = 0, n_comp10 = 0, n_elem = 0;
  pr.min_principal_ratio = 1e300;
  for (int j = 0; j < 4; ++j)
    for (size_t k = 0; k < quad_elems[j].size(); ++k) {
      const Eigen::Matrix2d sig = u.c[j] * u.stress[j][k];
      m.structure.updMembranes()[quad_elems[j][k]].sigma0 = sig;
      const double smin = 0.5 * (sig(0, 0) + sig(1, 1)) -
                          std::sqrt(0.25 * (sig(0, 0) - sig(1, 1)) * (sig(0, 0) - sig(1, 1)) +
                                    sig(0, 1) * sig(0, 1));
      ++n_elem;
      if (smin < 0) ++n_comp;
      if (smin < -0.1 * target) ++n_comp10;
      pr.min_principal_ratio = std::min(pr.min_principal_ratio, smin / target);
    }
  pr.compressive_fraction = double(n_comp) / n_elem;
  pr.compressive_over_10pct = double(n_comp10) / n_elem;
  // Cords: tension = T0 + c N_unit, N_unit what the unit corner loads add through the cord
  // stiffness; the pre-tension T0 of each cord is set so that its mean tension (equal-length
  // elements) is the edge_cord.tension asked for.
  m.cord_pretension.assign(m.structure.cables().size(), 0.0);
  pr.cord_tension_min = pr.cord_tension_max = 0;
  bool first = true;
  for (int j = 0; j < 4; ++j) {
    std::map<std::array<int, 2>, std::pair<double, int>> sum;  // per cord: sum of N, count
    for (size_t k = 0; k < u.cables[j].size(); ++k) {
      auto& acc = sum[m.cord_ends[u.cables[j][k]]];
      acc.first += u.c[j] * u.cable_force[j][k];
      acc.second += 1;
    }
    for (size_t k = 0; k < u.cables[j].size(); ++k) {
      const auto& acc = sum.at(m.cord_ends[u.cables[j][k]]);
      const double t0 = m.sail.edge_cord.tension - acc.first / acc.second;
      CableElement& c = m.structure.updCables()[u.cables[j][k]];
      m.cord_pretension[u.cables[j][k]] = t0;
      c.tension = t0 + u.c[j] * u.cable_force[j][k];
      pr.cord_tension_min = first ? c.tension : std::min(pr.cord_tension_min, c.tension);
      pr.cord_tension_max = first ? c.tension : std::max(pr.cord_tension_max, c.tension);
      first = false;
    }
  }
  if (!first && !(pr.cord_tension_min > 0))
    throw InputError(m.sail.source_file +
                     ": key 'edge_cord.tension' = " + formatNumber(m.sail.edge_cord.tension) +
                     " [N]: the cords' tension varies along them by the corner loads they share, "
                     "and falls to " +
                     formatNumber(pr.cord_tension_min) +
                     " N; a cord must stay in tension: raise edge_cord.tension above " +
                     formatNumber(m.sail.edge_cord.tension - pr.cord_tension_min));
}

/// The booms alone (the structure's beam nodes 0..4 nb, hub first, and its beams).
FeStructure boomStructure(const SailFem& m) {
  const FeStructure& st = m.structure;
  FeStructure beams;
  for (int n = 0; n <= 4 * m.sail.boom.elements; ++n) beams.addNode(st.position(n), true);
  for (const BeamElement& e : st.beams()) beams.addBeam(e);
  return beams;
}

/// The booms' static problem under the loads \p f on boomStructure(m), hub clamped: every beam
/// element's axial force, the mean per boom and the free-tip Euler load into the report.
void solveBoomAxialForces(SailFem& m, const FeStructure& beams, const Eigen::VectorXd& f,
                          const BeamSection& sec) {
  FeStructure& st = m.structure;
  PrestressReport& pr = m.prestress;
  const int nb = m.sail.boom.elements;
  FeStructure::Parts elastic_only;
  elastic_only.geometric = false;
  const SparseMatrixd Kb = beams.assembleStiffness(elastic_only);
  const int nf = beams.numDofs() - 6;  // hub DOFs 0..5 clamped
  const SparseMatrixd Kff = Kb.bottomRightCorner(nf, nf);
  Eigen::SimplicialLDLT<SparseMatrixd> ldlt(Kff);
  if (ldlt.info() != Eigen::Success)
    throw sail::NumericalError("pre-stress: boom stiffness factorisation failed");
  Eigen::VectorXd x = Eigen::VectorXd::Zero(beams.numDofs());
  x.tail(nf) = ldlt.solve(f.tail(nf));
  for (int i = 0; i < 4; ++i) pr.boom_axial_force[i] = 0;
  for (size_t k = 0; k < st.beams().size(); ++k) {
    BeamElement& e = st.updBeams()[k];
    const Eigen::Vector3d d = st.position(e.n2) - st.position(e.n1);
    const double Le = d.norm();
    const Eigen::Vector3d du(x[beams.dof(e.n2, 0)] - x[beams.dof(e.n1, 0)],
                             x[beams.dof(e.n2, 1)] - x[beams.dof(e.n1, 1)],
                             x[beams.dof(e.n2, 2)] - x[beams.dof(e.n1, 2)]);
    e.axial_force = e.section.E * e.section.A / Le * du.dot(d / Le);
    pr.boom_axial_force[k / nb] += e.axial_force / nb;
  }
  pr.euler_load_free_tip =
      sail::kPi * sail::kPi * sec.E * sec.Iz / (4 * m.boom_length * m.boom_length);
}

/// Pre-stress step 2: booms and hub under the reactions of the corner forces. Beam-only
/// structure with the same beam nodes (indices 0..4 nb), hub clamped; element axial forces.
void prestressStep2(SailFem& m, const UnitPrestress& u, const BeamSection& sec) {
  FeStructure& st = m.structure;
  const FeStructure beams = boomStructure(m);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(beams.numDofs());
  for (int j = 0; j < 4; ++j) {
    const std::array<int, 3> corner{m.hub_node, m.tip_node[j], m.tip_node[(j + 1) % 4]};
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 2; ++c) f[beams.dof(corner[k], c)] -= u.c[j] * u.corner_force[j][k][c];
  }
  // Each cord pulls the two corners it is anchored at towards each other with its pre-tension
  // T0 (what the corner loads add to it is inside the corner forces above).
  for (size_t k = 0; k < st.cables().size(); ++k) {
    const double T = m.cord_pretension[k];
    const CableElement& c = st.cables()[k];
    const auto& [a, b] = m.cord_ends[k];
    const Eigen::Vector3d d = st.position(b) - st.position(a);
    // Count each cord once, at its first element (the one starting at corner a).
    if (c.n1 != a) continue;
    for (int i = 0; i < 3; ++i) {
      f[beams.dof(a, i)] += T * d[i] / d.norm();
      f[beams.dof(b, i)] -= T * d[i] / d.norm();
    }
  }
  solveBoomAxialForces(m, beams, f, sec);
}

void addLumpedMasses(SailFem& m) {
  PointMass hub;
  hub.node = m.hub_node;
  hub.mass = m.sail.hub_mass;
  hub.inertia = m.sail.hub_inertia.asDiagonal();
  m.structure.addPointMass(hub);
  for (int i = 0; i < 4; ++i) {
    PointMass v;
    v.node = m.tip_node[i];
    v.mass = m.sail.vane_mass;
    v.inertia = m.sail.vane_inertia.asDiagonal();
    m.structure.addPointMass(v);
  }
}

// ---- Scalloped family (docs/fem_model.md, "Two sail families") ----------------------------

/// (x, y) turned by j quarter turns about x3, exactly (no trigonometry: the four quadrants are
/// exact images of each other).
Eigen::Vector2d quarterTurns(const Eigen::Vector2d& p, int j) {
  switch (j % 4) {
    case 1:
      return {-p.y(), p.x()};
    case 2:
      return {-p.x(), -p.y()};
    case 3:
      return {p.y(), -p.x()};
    default:
      return p;
  }
}

/// The four quadrants from quadrant 1's gmsh mesh: membranes at sigma I, and per arc segment a
/// cable at the tension that balances the membrane exactly (equal chords of angle theta on a
/// circle of radius R: sigma t R cos(theta / 2)).
void addScallopedQuadrants(SailFem& m, const QuadrantMesh& q, double sigma) {
  FeStructure& st = m.structure;
  const SailDescription& sail = m.sail;
  const std::array<EdgeArc, 3> arcs = calcQuadrantArcs(sail);
  const ScallopDescription& sc = sail.scallop;
  Eigen::Matrix2d sig0 = sigma * Eigen::Matrix2d::Identity();
  for (int j = 0; j < 4; ++j) {
    std::vector<int> node(q.nodes.size(), -1);
    node[q.corner[0]] = m.hub_node;
    node[q.corner[1]] = m.tip_node[j];
    node[q.corner[2]] = m.tip_node[(j + 1) % 4];
    for (size_t i = 0; i < q.nodes.size(); ++i) {
      if (node[i] >= 0) continue;
      const Eigen::Vector2d p = quarterTurns(q.nodes[i], j);
      node[i] = st.addNode(Eigen::Vector3d(p.x(), p.y(), 0), false);
      m.node_boom.push_back(-(j + 1));
    }
    for (const auto& t : q.triangles) {
      MembraneElement e;
      for (int a = 0; a < 3; ++a) e.n[a] = node[t[a]];
      e.E = sail.membrane.youngs_modulus;
      e.nu = sail.membrane.poisson_ratio;
      e.t = sail.membrane.thickness;
      e.rho = sail.membrane.density;
      e.sigma0 = sig0;
      st.addMembrane(e);
      m.triangles.push_back({e.n[0], e.n[1], e.n[2]});
      m.triangle_quadrant.push_back(j + 1);
    }
    for (int k = 0; k < 3; ++k) {
      const std::vector<int>& an = q.arc_nodes[k];
      const double theta = 2 * arcs[k].half_angle / (an.size() - 1);
      for (size_t s = 0; s + 1 < an.size(); ++s) {
        CableElement c;
        c.n1 = node[an[s]];
        c.n2 = node[an[s + 1]];
        c.EA = sc.cord_youngs_modulus * sc.cord_area;
        c.mu = sc.cord_density * sc.cord_area;
        c.tension = sigma * sail.membrane.thickness * arcs[k].radius * std::cos(0.5 * theta);
        st.addCable(c);
        m.cord_quadrant.push_back(j + 1);
        m.cord_ends.push_back({node[an.front()], node[an.back()]});
        m.cord_arc.push_back(k);
      }
    }
    if (j == 0) {
      const std::vector<int>& outer = q.arc_nodes[1];
      m.probe_s1 = {{node[outer[outer.size() / 2]], 1.0}};
      m.p_s1_B = st.position(m.probe_s1[0].first);
    }
  }
  for (const MembraneElement& e : st.membranes())
    m.membrane_area += calcCstGeometry(st.position(e.n[0]).head<2>(), st.position(e.n[1]).head<2>(),
                                       st.position(e.n[2]).head<2>())
                           .area;
}

/// In-plane internal forces of the membranes (t A B^T sigma0) and cords (+-N e) per node [N],
/// of quadrant \p quadrant (1..4) only, or of all four (0).
std::vector<Eigen::Vector2d> membraneCordInternalForces(const SailFem& m, int quadrant) {
  const FeStructure& st = m.structure;
  std::vector<Eigen::Vector2d> f(st.numNodes(), Eigen::Vector2d::Zero());
  for (size_t k = 0; k < st.membranes().size(); ++k) {
    if (quadrant && m.triangle_quadrant[k] != quadrant) continue;
    const MembraneElement& e = st.membranes()[k];
    const CstGeometry g =
        calcCstGeometry(st.position(e.n[0]).head<2>(), st.position(e.n[1]).head<2>(),
                        st.position(e.n[2]).head<2>());
    for (int a = 0; a < 3; ++a) f[e.n[a]] += e.t * g.area * e.sigma0 * g.grad.col(a);
  }
  for (size_t k = 0; k < st.cables().size(); ++k) {
    if (quadrant && m.cord_quadrant[k] != quadrant) continue;
    const CableElement& c = st.cables()[k];
    const Eigen::Vector2d d = st.position(c.n2).head<2>() - st.position(c.n1).head<2>();
    f[c.n1] -= c.tension * d / d.norm();
    f[c.n2] += c.tension * d / d.norm();
  }
  return f;
}

/// Step 2 for the scalloped family: the corners take what membrane and cords pull with (their
/// internal forces there), the booms carry it; the report of the imposed state.
void prestressScalloped(SailFem& m, double sigma, const BeamSection& sec) {
  const FeStructure& st = m.structure;
  PrestressReport& pr = m.prestress;
  const std::vector<Eigen::Vector2d> fint = membraneCordInternalForces(m, 0);
  const std::vector<Eigen::Vector2d> fint1 = membraneCordInternalForces(m, 1);
  const FeStructure beams = boomStructure(m);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(beams.numDofs());
  std::vector<bool> corner(st.numNodes(), false);
  corner[m.hub_node] = true;
  for (int i = 0; i < 4; ++i) corner[m.tip_node[i]] = true;
  double seg = 0, residual = 0;
  for (const CableElement& c : st.cables()) seg += (st.position(c.n2) - st.position(c.n1)).norm();
  seg /= st.cables().size();
  for (int n = 0; n < st.numNodes(); ++n) {
    if (corner[n]) {
      // The membrane and cords need f_int applied at the corner; the boom node gets -f_int.
      for (int c = 0; c < 2; ++c) f[beams.dof(n, c)] -= fint[n][c];
    } else if (n > 4 * m.sail.boom.elements) {
      residual = std::max(residual, fint[n].norm());
    }
  }
  solveBoomAxialForces(m, beams, f, sec);
  const ScallopLoads exact = calcScallopLoads(m.sail);
  pr.c = 0;
  pr.centroid_stress = sigma * Eigen::Matrix2d::Identity();
  pr.centroid_von_mises = calcVonMises(pr.centroid_stress);
  pr.centroid_elements = 0;
  pr.corner_force = {fint1[m.hub_node].norm(), fint1[m.tip_node[0]].norm(),
                     fint1[m.tip_node[1]].norm()};
  pr.compressive_fraction = pr.compressive_over_10pct = 0;
  pr.min_principal_ratio = 1;
  pr.membrane_stress = sigma;
  pr.outer_cord_tension_exact = exact.outer_cord_tension;
  pr.boom_cord_tension_exact = exact.boom_cord_tension;
  pr.boom_compression_exact = exact.boom_compression;
  pr.equilibrium_residual = residual / (sigma * m.sail.membrane.thickness * seg);
  pr.cord_tension_min = pr.cord_tension_max = st.cables().front().tension;
  for (const CableElement& c : st.cables()) {
    pr.cord_tension_min = std::min(pr.cord_tension_min, c.tension);
    pr.cord_tension_max = std::max(pr.cord_tension_max, c.tension);
  }
}

}  // namespace

SailFem buildSailFem(const SailDescription& sail) {
  validateSailDescription(sail);
  checkFemFitsInMemory(sail, physicalMemoryBytes());
  SailFem m;
  m.sail = sail;
  m.boom_length = sail.boomLength();
  const BeamSection sec = boomSection(sail);
  addBooms(m, sec);
  if (sail.scalloped()) {
    const double sigma = calcScallopStress(sail);
    addScallopedQuadrants(m, meshScallopedQuadrant(sail), sigma);
    prestressScalloped(m, sigma, sec);
    addLumpedMasses(m);
    return m;
  }

  QuadrantGrids grids;
  QuadrantElements quad_elems;
  addQuadrants(m, grids, quad_elems);
  addCords(m, grids);
  setProbeS1(m, grids[0]);
  const UnitPrestress u = prestressStep1(m, grids, quad_elems);
  setMembranePrestress(m, quad_elems, u);
  prestressStep2(m, u, sec);
  addLumpedMasses(m);
  return m;
}

}  // namespace sail
