#include "sail/render/sail_view.h"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "sail/common/choices.h"
#include "sail/common/errors.h"
#include "sail/geometry/constants.h"
#include "sail/geometry/frames.h"
#include "sail/simbody_sail/colormap.h"

namespace sail {

StateRecord captureStateRecord(const FlexibleSail& sail, const SimTK::State& s) {
  StateRecord r;
  r.time = s.getTime();
  const SimTK::Vector& q = sail.getBody().getQAsVector(s);
  const SimTK::Vector& u = sail.getBody().getUAsVector(s);
  if (q.size() != 7 || u.size() != 6)
    throw sail::InputError("captureStateRecord: the sail body has " + std::to_string(q.size()) +
                           " q and " + std::to_string(u.size()) +
                           " u; expected a quaternion Free mobilizer (7 q, 6 u)");
  for (int k = 0; k < 7; ++k) r.q[k] = q[k];
  for (int k = 0; k < 6; ++k) r.u[k] = u[k];
  r.eta = sail.getEta(s);
  r.etaDot = sail.getEtaDot(s);
  r.alpha = sail.getVaneAngles(s);
  return r;
}

void applyStateRecord(const FlexibleSail& sail, const StateRecord& r, SimTK::State& s) {
  if (r.eta.size() != sail.getNumModes() || r.etaDot.size() != sail.getNumModes())
    throw sail::InputError("applyStateRecord: record has " + std::to_string(r.eta.size()) +
                           " modes, the sail " + std::to_string(sail.getNumModes()));
  s.setTime(r.time);
  SimTK::Vector q(7), u(6);
  for (int k = 0; k < 7; ++k) q[k] = r.q[k];
  for (int k = 0; k < 6; ++k) u[k] = r.u[k];
  sail.getBody().setQFromVector(s, q);
  sail.getBody().setUFromVector(s, u);
  sail.setEta(s, r.eta);
  sail.setEtaDot(s, r.etaDot);
  sail.setVaneAngles(s, r.alpha);
}

namespace {
SimTK::Real checkedInterval(SimTK::Real interval) {
  if (!(interval > 0) || !std::isfinite(interval))
    throw sail::InputError("StateHistoryReporter: interval = " + sail::formatNumber(interval) +
                           " s must be finite and > 0");
  return interval;
}
}  // namespace

StateHistoryReporter::StateHistoryReporter(const FlexibleSail& sail, SimTK::Real interval,
                                           const std::string& path, const StateHistoryInfo& info,
                                           int rowsPerFlush)
    : SimTK::PeriodicEventReporter(checkedInterval(interval)), sail_(sail) {
  if (info.modes != sail.getNumModes())
    throw sail::InputError("StateHistoryReporter(" + path +
                           "): info.modes = " + std::to_string(info.modes) + " but the sail has " +
                           std::to_string(sail.getNumModes()) + " modes");
  writer_ = std::make_unique<StateHistoryWriter>(path, info, rowsPerFlush);
}

void StateHistoryReporter::handleEvent(const SimTK::State& state) const {
  writer_->append(captureStateRecord(sail_, state));
}

MembraneColoring parseMembraneColoring(const std::string& name) {
  static const ChoiceTable<MembraneColoring> names{{MembraneColoring::Smooth, "smooth"},
                                                   {MembraneColoring::Bands, "bands"}};
  return names.parse(name, "membrane colouring");
}

namespace {
/// Finds out whether a decoration is a DecorativeMesh (the handles are not polymorphic).
struct IsMesh : SimTK::DecorativeGeometryImplementation {
  bool mesh = false;
  void implementPointGeometry(const SimTK::DecorativePoint&) override {}
  void implementLineGeometry(const SimTK::DecorativeLine&) override {}
  void implementBrickGeometry(const SimTK::DecorativeBrick&) override {}
  void implementCylinderGeometry(const SimTK::DecorativeCylinder&) override {}
  void implementCircleGeometry(const SimTK::DecorativeCircle&) override {}
  void implementSphereGeometry(const SimTK::DecorativeSphere&) override {}
  void implementEllipsoidGeometry(const SimTK::DecorativeEllipsoid&) override {}
  void implementFrameGeometry(const SimTK::DecorativeFrame&) override {}
  void implementTextGeometry(const SimTK::DecorativeText&) override {}
  void implementMeshGeometry(const SimTK::DecorativeMesh&) override { mesh = true; }
  void implementMeshFileGeometry(const SimTK::DecorativeMeshFile&) override {}
  void implementTorusGeometry(const SimTK::DecorativeTorus&) override {}
  void implementArrowGeometry(const SimTK::DecorativeArrow&) override {}
  void implementConeGeometry(const SimTK::DecorativeCone&) override {}
};
}  // namespace

bool isBandedMembraneMesh(const FlexibleSail& sail, const SimTK::DecorativeGeometry& g) {
  if (g.getBodyId() != static_cast<int>(sail.getBody().getMobilizedBodyIndex()) ||
      g.getIndexOnBody() < 0 || g.getIndexOnBody() >= kDisplacementColorBands)
    return false;
  IsMesh probe;
  g.implementGeometry(probe);
  return probe.mesh;
}

ColoredMesh makeSmoothMembrane(const FlexibleSail& sail, const SimTK::State& s,
                               const std::optional<Eigen::Vector2d>& givenRange) {
  ColoredMesh m;
  const ModalModel& model = sail.getModel();
  const ModalModelData& d = model.data();
  const int nNodes = model.numNodes();
  if (nNodes == 0 || d.triangles.rows() == 0) return m;
  const Eigen::VectorXd disp = d.Phi_nodes.leftCols(sail.getNumModes()) * sail.getEta(s);
  const Eigen::Vector2d range = givenRange ? *givenRange : sail.calcOutOfPlaneRange(s);
  const double scale = sail.getOptions().decorationScale;
  const SimTK::Transform& X_IB = sail.getBody().getBodyTransform(s);
  // Only the nodes the membrane triangles use (booms and hub nodes are drawn as lines).
  std::vector<int> vertexOf(nNodes, -1);
  m.triangles.reserve(d.triangles.rows());
  for (int e = 0; e < d.triangles.rows(); ++e) {
    std::array<int, 3> t{};
    for (int c = 0; c < 3; ++c) {
      const int k = d.triangles(e, c);
      if (vertexOf[k] < 0) {
        vertexOf[k] = static_cast<int>(m.p_I.size());
        const SimTK::Vec3 p_B(d.nodes(k, 0) + scale * disp[3 * k],
                              d.nodes(k, 1) + scale * disp[3 * k + 1],
                              d.nodes(k, 2) + scale * disp[3 * k + 2]);
        m.p_I.push_back(X_IB * p_B);
        m.color.push_back(calcSmoothColor(disp[3 * k + 2], range[0], range[1]));
      }
      t[c] = vertexOf[k];
    }
    m.triangles.push_back(t);
  }
  return m;
}

std::optional<Legend> makeDisplacementLegend(const FlexibleSail& sail, const SimTK::State& s,
                                             MembraneColoring coloring) {
  const Eigen::Vector2d range = sail.calcOutOfPlaneRange(s);
  if (!(range[1] > range[0])) return std::nullopt;
  Legend lg{range[0], range[1], "w elastic [m]", {}};
  if (coloring == MembraneColoring::Smooth) lg.colormap = calcSmoothColor;
  return lg;
}

std::vector<TriadAxis> makeInertialTriad(const FlexibleSail& sail, const SimTK::State& s) {
  // s_I = R_IB s_B: with the Sun at the origin of I it follows the sail's position.
  const Eigen::Vector4d q = sail.calcRigidOutputs(s).q_IB;
  const Eigen::Vector3d sun =
      Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix() * sail.getSunDirection_B(s);

  return {{{1, 0, 0}, {0.95, 0.3, 0.3}, "X"},
          {{0, 1, 0}, {0.35, 0.9, 0.35}, "Y"},
          {{0, 0, 1}, {0.45, 0.6, 1.0}, "Z"},
          {{0.6 * sun[0], 0.6 * sun[1], 0.6 * sun[2]}, {1.0, 0.8, 0.0}, "Sun"}};
}

RenderOptions makeSailRenderOptions(const FlexibleSail& sail, MembraneColoring coloring,
                                    RenderOptions base) {
  if (coloring == MembraneColoring::Smooth) {
    const FlexibleSail* p = &sail;
    base.skipGeometry = [p](const SimTK::DecorativeGeometry& g) {
      return isBandedMembraneMesh(*p, g);
    };
  }
  return base;
}

std::vector<ColoredMesh> makeSailExtras(const FlexibleSail& sail, const SimTK::State& s,
                                        MembraneColoring coloring,
                                        const std::optional<Eigen::Vector2d>& range) {
  if (coloring != MembraneColoring::Smooth) return {};
  std::vector<ColoredMesh> v;
  v.push_back(makeSmoothMembrane(sail, s, range));
  if (v.back().triangles.empty()) v.clear();
  return v;
}

double calcSailSide(const ModalModel& model) {
  if (model->boom_length > 0) return std::sqrt(2.0) * model->boom_length;
  if (model.numNodes() == 0) return 1.0;
  const Eigen::RowVector3d extent =
      model->nodes.colwise().maxCoeff() - model->nodes.colwise().minCoeff();
  return std::max(extent.maxCoeff(), 1e-6);
}

Eigen::Vector2d calcRunColorRange(const ModalModel& model, int modes, const StateHistory& history,
                                  int every) {
  double m = 0;
  if (model.numNodes() > 0 && modes > 0)
    for (int i = 0; i < history.numRows(); i += std::max(1, every)) {
      const Eigen::VectorXd d =
          model->Phi_nodes.leftCols(modes) * history.eta.row(i).head(modes).transpose();
      for (int k = 0; k < model.numNodes(); ++k) m = std::max(m, std::abs(d[3 * k + 2]));
    }
  m = std::max(m, 1e-12);
  return {-m, m};
}

double calcMaxNodalDisplacement(const ModalModel& model, const Eigen::VectorXd& eta) {
  if (model.numNodes() == 0 || eta.size() == 0) return 0;
  const Eigen::VectorXd d = model->Phi_nodes.leftCols(eta.size()) * eta;
  double m = 0;
  for (int i = 0; i < model.numNodes(); ++i) m = std::max(m, d.segment<3>(3 * i).norm());
  return m;
}

RunDeformation calcRunDeformation(
    const ModalModel& model,
    const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>& eta) {
  RunDeformation r;
  if (model.numNodes() == 0 || eta.cols() == 0 || eta.rows() == 0) return r;
  const auto phi = model->Phi_nodes.leftCols(eta.cols());
  r.wMin = std::numeric_limits<double>::max();
  r.wMax = std::numeric_limits<double>::lowest();
  // Blocks of rows: one matrix product per block (the 5001 states of the paper run in ~0.5 s).
  const int block = 128;
  for (Eigen::Index first = 0; first < eta.rows(); first += block) {
    const Eigen::Index n = std::min<Eigen::Index>(block, eta.rows() - first);
    const Eigen::MatrixXd d = phi * eta.middleRows(first, n).transpose();
    for (Eigen::Index c = 0; c < n; ++c)
      for (int i = 0; i < model.numNodes(); ++i) {
        r.maxDisplacement = std::max(r.maxDisplacement, d.col(c).segment<3>(3 * i).norm());
        r.wMin = std::min(r.wMin, d(3 * i + 2, c));
        r.wMax = std::max(r.wMax, d(3 * i + 2, c));
      }
  }
  return r;
}

double calcRunExaggeration(const ModalModel& model, const RunDeformation& deformation) {
  return deformation.maxDisplacement > 0 ? 0.03 * calcSailSide(model) / deformation.maxDisplacement
                                         : 1.0;
}

std::array<Eigen::Vector3d, 3> calcVaneTriangle_B(const ModalModel& model, int vane, double alpha1,
                                                  double alpha2) {
  if (vane < 0 || vane >= kNumVanes)
    throw sail::InputError("calcVaneTriangle_B: vane = " + std::to_string(vane) +
                           " outside [0, 3]");
  const Eigen::Vector3d tip = model->p_tip_B.row(vane).transpose();
  const double leg = std::sqrt(2.0 * model->vane_area);
  const Eigen::Matrix3d R_BV =
      calcR_BK(vane + 1) * (Eigen::AngleAxisd(alpha1, Eigen::Vector3d::UnitX()) *
                            Eigen::AngleAxisd(alpha2, Eigen::Vector3d::UnitY()))
                               .toRotationMatrix();
  return {tip, tip + R_BV * Eigen::Vector3d(1, 1, 0).normalized() * leg,
          tip + R_BV * Eigen::Vector3d(1, -1, 0).normalized() * leg};
}

int findTipNode(const ModalModel& model, int vane) {
  const double tol = 1e-6 * std::max(1.0, model->boom_length);
  int found = -1;
  double best = tol;
  for (int k = 0; k < model.numNodes(); ++k) {
    const double dist = (model->nodes.row(k) - model->p_tip_B.row(vane)).norm();
    if (dist <= best) {
      best = dist;
      found = k;
    }
  }
  return found;
}

struct SailView::Parts {
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::GeneralForceSubsystem forces{system};
  SimTK::MobilizedBody::Free body;
  std::unique_ptr<FlexibleSail> sail;
  SimTK::State state;
  double side = 1;
};

SailView::SailView(const ModalModel& model, int numModes, double exaggeration)
    : parts_(std::make_unique<Parts>()), exaggeration_(exaggeration) {
  if (!(exaggeration > 0) || !std::isfinite(exaggeration))
    throw sail::InputError("SailView: exaggeration = " + sail::formatNumber(exaggeration) +
                           " must be finite and > 0");
  Parts& p = *parts_;
  p.matter.setShowDefaultGeometry(false);
  p.body = FlexibleSail::makeSailBody(p.matter.updGround(), model);
  FlexibleSailOptions options;
  options.numModes = numModes;
  options.decorationScale = exaggeration;
  p.sail = std::make_unique<FlexibleSail>(p.forces, p.body, model, options);
  p.state = p.system.realizeTopology();
  p.system.realize(p.state, SimTK::Stage::Velocity);
  p.side = calcSailSide(model);
}

SailView::~SailView() = default;

SimTK::MultibodySystem& SailView::updSystem() { return parts_->system; }
const FlexibleSail& SailView::getSail() const { return *parts_->sail; }
SimTK::State& SailView::updState() { return parts_->state; }

void SailView::setRecord(const StateRecord& record) {
  applyStateRecord(*parts_->sail, record, parts_->state);
  parts_->system.realize(parts_->state, SimTK::Stage::Velocity);
}

Camera SailView::makeCamera(Camera::Mode mode, int width, int height) const {
  Camera c = Camera::makeSailView(parts_->side, mode, parts_->body.getMobilizedBodyIndex());
  c.setImageSize(width, height);
  return c;
}

namespace {
std::string format(const char* fmt, double a, double b = 0, double c = 0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, fmt, a, b, c);
  return buf;
}
}  // namespace

Overlay SailView::makeOverlay(const std::string& controller, const std::string& scenario) const {
  const Parts& p = *parts_;
  Overlay o;
  std::string line = format("t = %.1f s", p.state.getTime());
  if (!scenario.empty()) line += "   scenario: " + scenario;
  o.caption.push_back(line);
  const SimTK::Vec3 e =
      p.body.getBodyRotation(p.state).convertRotationToBodyFixedXYZ() * (180.0 / sail::kPi);
  o.caption.push_back(format("Euler XYZ (body-fixed): %.1f, %.1f, %.1f deg", e[0], e[1], e[2]));
  if (!controller.empty()) o.caption.push_back("controller: " + controller);
  o.caption.push_back(format("deflection exaggerated x %.4g", exaggeration_));
  if (colorRange_ && coloring_ == MembraneColoring::Smooth)  // the run's range, every frame
    o.legend = Legend{(*colorRange_)[0], (*colorRange_)[1], "w elastic [m]", calcSmoothColor};
  else
    o.legend = makeDisplacementLegend(*p.sail, p.state, coloring_);
  o.triad = makeInertialTriad(*p.sail, p.state);
  return o;
}

Image SailView::render(Renderer& renderer, const Camera& camera, const Overlay& overlay) {
  return renderer.render(parts_->system, parts_->state, camera, overlay,
                         makeSailExtras(*parts_->sail, parts_->state, coloring_, colorRange_));
}

}  // namespace sail
