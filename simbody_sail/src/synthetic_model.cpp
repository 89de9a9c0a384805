#include "sail/simbody_sail/synthetic_model.h"

#include <Eigen/Dense>
#include <cmath>
#include <map>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>

#include "sail/common/errors.h"
#include "sail/geometry/frames.h"

namespace sail {

namespace {

constexpr int kBasis = 10;  // 1, x, y, x^2, xy, y^2, x^3, x^2 y, x y^2, y^3 (x, y in units of L)

Eigen::Matrix<double, kBasis, 1> basis(const Eigen::Vector3d& p, double L) {
  const double x = p.x() / L, y = p.y() / L;
  Eigen::Matrix<double, kBasis, 1> b;
  b << 1, x, y, x * x, x * y, y * y, x * x * x, x * x * y, x * y * y, y * y * y;
  return b;
}

void require(bool ok, const std::string& what) {
  if (!ok) throw sail::InputError("makeSyntheticSailModel: " + what);
}

using ShapeCoefficients = Eigen::Matrix<double, 3, kBasis>;

// Mode-shape field u_k(x) = C_k basis(x).
Eigen::Vector3d field(const ShapeCoefficients& Ck, const Eigen::Vector3d& x, double L) {
  return Ck * basis(x, L);
}

void checkParams(const SyntheticSailParams& p) {
  require(p.numModes >= 1, "numModes = " + std::to_string(p.numModes) + " must be >= 1");
  require(p.boomLength > 0, "boomLength must be > 0 m");
  require(p.mass > 0, "mass must be > 0 kg");
  require(p.inertiaDiag.minCoeff() > 0, "inertiaDiag must be > 0 kg m^2");
  require(p.vaneArea > 0, "vaneArea must be > 0 m^2");
  require(p.omegaMin > 0 && p.omegaMax >= p.omegaMin, "need 0 < omegaMin <= omegaMax [rad/s]");
  require(p.zeta >= 0, "zeta must be >= 0");
  require(p.meshDivisions >= 1,
          "meshDivisions = " + std::to_string(p.meshDivisions) + " must be >= 1");
}

// Frequencies (geometric spacing), damping and mode names.
void setModes(const SyntheticSailParams& p, ModalModelData& d) {
  const int N = p.numModes;
  d.omega.resize(N);
  for (int k = 0; k < N; ++k)
    d.omega[k] =
        N == 1 ? p.omegaMin : p.omegaMin * std::pow(p.omegaMax / p.omegaMin, double(k) / (N - 1));
  d.zeta = Eigen::VectorXd::Constant(N, p.zeta);
  d.mode_character.assign(N, "synthetic");
}

// Mode-shape fields u_k(p) = C_k basis(p), C_k (3 x 10), random in [-shapeScale, shapeScale].
std::vector<ShapeCoefficients> randomShapes(const SyntheticSailParams& p) {
  std::mt19937 rng(p.seed);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::vector<ShapeCoefficients> C(p.numModes);
  for (auto& c : C)
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < kBasis; ++j) c(i, j) = p.shapeScale * uni(rng);
  return C;
}

struct SyntheticMesh {
  std::vector<Eigen::Vector3d> nodes;
  std::vector<Eigen::Vector3i> tris;
  std::vector<int> quadrant;
  std::vector<Eigen::Vector2i> segs;
};

// Mesh: each quadrant (hub, tip j, tip j+1) on a barycentric grid, nodes shared by position;
// boom segments from the hub to each tip.
SyntheticMesh buildMesh(const ModalModelData& d, int D, double L) {
  SyntheticMesh m;
  std::map<std::pair<long, long>, int> nodeIndex;
  auto nodeAt = [&](const Eigen::Vector3d& x) {
    const std::pair<long, long> key(std::lround(x.x() * 1e6 / L), std::lround(x.y() * 1e6 / L));
    auto it = nodeIndex.find(key);
    if (it != nodeIndex.end()) return it->second;
    m.nodes.push_back(x);
    return nodeIndex[key] = static_cast<int>(m.nodes.size()) - 1;
  };
  for (int q = 0; q < kNumVanes; ++q) {
    const Eigen::Vector3d a = d.p_tip_B.row(q).transpose();
    const Eigen::Vector3d b = d.p_tip_B.row((q + 1) % kNumVanes).transpose();
    auto grid = [&](int i, int j) { return nodeAt((double(i) / D) * a + (double(j) / D) * b); };
    for (int i = 0; i < D; ++i)
      for (int j = 0; i + j < D; ++j) {
        m.tris.emplace_back(grid(i, j), grid(i + 1, j), grid(i, j + 1));
        m.quadrant.push_back(q + 1);
        if (i + j + 2 <= D) {
          m.tris.emplace_back(grid(i + 1, j), grid(i + 1, j + 1), grid(i, j + 1));
          m.quadrant.push_back(q + 1);
        }
      }
  }
  for (int q = 0; q < kNumVanes; ++q) {
    const Eigen::Vector3d a = d.p_tip_B.row(q).transpose();
    for (int i = 0; i < D; ++i)
      m.segs.emplace_back(nodeAt((double(i) / D) * a), nodeAt((double(i + 1) / D) * a));
  }
  return m;
}

void storeMesh(const SyntheticMesh& m, ModalModelData& d) {
  const int nn = static_cast<int>(m.nodes.size());
  d.nodes.resize(nn, 3);
  for (int k = 0; k < nn; ++k) d.nodes.row(k) = m.nodes[k].transpose();
  d.triangles.resize(static_cast<Eigen::Index>(m.tris.size()), 3);
  d.triangle_quadrant.resize(static_cast<Eigen::Index>(m.tris.size()));
  for (size_t e = 0; e < m.tris.size(); ++e) {
    d.triangles.row(e) = m.tris[e].transpose();
    d.triangle_quadrant[e] = m.quadrant[e];
  }
  d.boom_segments.resize(static_cast<Eigen::Index>(m.segs.size()), 2);
  for (size_t e = 0; e < m.segs.size(); ++e) d.boom_segments.row(e) = m.segs[e].transpose();
}

// The modal matrices from the fields.
void fillModalMatrices(const std::vector<ShapeCoefficients>& C, const SyntheticMesh& m, double L,
                       ModalModelData& d) {
  const int N = static_cast<int>(C.size());
  const int nn = static_cast<int>(m.nodes.size());
  d.Phi_nodes.resize(3 * nn, N);
  d.S_U.resize(3, N);
  d.S_Theta.resize(3, N);
  d.S_b1_tip.resize(3, N);
  d.S_s1.resize(3, N);
  d.B_hat.resize(N, kNumVaneForces);
  d.Q_hat.setZero(N, 3);
  for (int k = 0; k < N; ++k) {
    for (int n = 0; n < nn; ++n) d.Phi_nodes.block<3, 1>(3 * n, k) = field(C[k], m.nodes[n], L);
    d.S_U.col(k) = field(C[k], Eigen::Vector3d::Zero(), L);
    // Hub rotation from the field's gradient at the hub (basis columns 1 and 2 are d/dx, d/dy).
    const Eigen::Vector3d dudx = C[k].col(1) / L, dudy = C[k].col(2) / L;
    d.S_Theta.col(k) = Eigen::Vector3d(dudy.z(), -dudx.z(), 0.5 * (dudx.y() - dudy.x()));
    d.S_b1_tip.col(k) = field(C[k], d.p_tip_B.row(0).transpose(), L);
    d.S_s1.col(k) = field(C[k], d.p_s1_B, L);
    for (int i = 0; i < kNumVanes; ++i)
      d.B_hat.block<1, 3>(k, 3 * i) =
          (calcR_BK(i + 1).transpose() * field(C[k], d.p_tip_B.row(i).transpose(), L)).transpose();
    // Centroid rule on the mesh triangles.
    for (size_t e = 0; e < m.tris.size(); ++e) {
      const Eigen::Vector3d x0 = m.nodes[m.tris[e][0]], x1 = m.nodes[m.tris[e][1]],
                            x2 = m.nodes[m.tris[e][2]];
      const double A = 0.5 * (x1 - x0).cross(x2 - x0).norm();
      d.Q_hat.row(k) += A * field(C[k], (x0 + x1 + x2) / 3.0, L).transpose();
    }
  }
}

// Vane input matrices from the geometry (Eq. 9): force R_BK f at the tip.
void setVaneInputs(ModalModelData& d) {
  for (int i = 0; i < kNumVanes; ++i) {
    const Eigen::Matrix3d R_BK = calcR_BK(i + 1);
    const Eigen::Vector3d tip = d.p_tip_B.row(i).transpose();
    d.B_U.block<3, 3>(0, 3 * i) = R_BK;
    for (int c = 0; c < 3; ++c) d.B_Theta.col(3 * i + c) = tip.cross(R_BK.col(c));
  }
  d.R = calcR(selectLateralColumns(d.B_Theta, d.lateral_columns));
}

}  // namespace

ModalModel makeSyntheticSailModel(const SyntheticSailParams& p) {
  checkParams(p);
  const int N = p.numModes;
  const double L = p.boomLength;

  ModalModelData d;
  d.mass = p.mass;
  d.inertia = p.inertiaDiag.asDiagonal();
  d.boom_length = L;
  d.vane_area = p.vaneArea;
  for (int i = 0; i < kNumVanes; ++i)
    d.p_tip_B.row(i) = (L * calcBoomDirection_B(i + 1)).transpose();
  d.p_s1_B = Eigen::Vector3d(L / 2, L / 2, 0);
  setModes(p, d);
  const std::vector<ShapeCoefficients> C = randomShapes(p);
  const SyntheticMesh mesh = buildMesh(d, p.meshDivisions, L);
  storeMesh(mesh, d);
  // Membrane area (exact for the flat quadrants).
  d.area = 2.0 * L * L;
  d.area_first_moment = p.areaFirstMoment;
  fillModalMatrices(C, mesh, L, d);
  setVaneInputs(d);
  d.provenance.software = "sailsim makeSyntheticSailModel";
  d.provenance.options = "numModes=" + std::to_string(N) + " seed=" + std::to_string(p.seed);
  return ModalModel::fromData(std::move(d), "<synthetic>");
}

}  // namespace sail
