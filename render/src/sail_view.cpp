#include "sail/sail_view.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "sail/colormap.h"

namespace sail {

StateRecord captureStateRecord(const FlexibleSail& sail, const SimTK::State& s) {
  StateRecord r;
  r.time = s.getTime();
  const SimTK::Vector& q = sail.getBody().getQAsVector(s);
  const SimTK::Vector& u = sail.getBody().getUAsVector(s);
  if (q.size() != 7 || u.size() != 6)
    throw std::invalid_argument("captureStateRecord: the sail body has " +
                                std::to_string(q.size()) + " q and " + std::to_string(u.size()) +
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
    throw std::invalid_argument("applyStateRecord: record has " + std::to_string(r.eta.size()) +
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
    throw std::invalid_argument("StateHistoryReporter: interval = " + std::to_string(interval) +
                                " s must be finite and > 0");
  return interval;
}
}  // namespace

StateHistoryReporter::StateHistoryReporter(const FlexibleSail& sail, SimTK::Real interval,
                                           const std::string& path, const StateHistoryInfo& info,
                                           int rowsPerFlush)
    : SimTK::PeriodicEventReporter(checkedInterval(interval)), sail_(sail) {
  if (info.modes != sail.getNumModes())
    throw std::invalid_argument(
        "StateHistoryReporter(" + path + "): info.modes = " + std::to_string(info.modes) +
        " but the sail has " + std::to_string(sail.getNumModes()) + " modes");
  writer_ = std::make_unique<StateHistoryWriter>(path, info, rowsPerFlush);
}

void StateHistoryReporter::handleEvent(const SimTK::State& state) const {
  writer_->append(captureStateRecord(sail_, state));
}

double calcSailSide(const ModalModel& model) {
  if (model->boom_length > 0) return std::sqrt(2.0) * model->boom_length;
  if (model.numNodes() == 0) return 1.0;
  const Eigen::RowVector3d extent =
      model->nodes.colwise().maxCoeff() - model->nodes.colwise().minCoeff();
  return std::max(extent.maxCoeff(), 1e-6);
}

double calcMaxNodalDisplacement(const ModalModel& model, const Eigen::VectorXd& eta) {
  if (model.numNodes() == 0 || eta.size() == 0) return 0;
  const Eigen::VectorXd d = model->Phi_nodes.leftCols(eta.size()) * eta;
  double m = 0;
  for (int i = 0; i < model.numNodes(); ++i) m = std::max(m, d.segment<3>(3 * i).norm());
  return m;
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
    throw std::invalid_argument("SailView: exaggeration = " + std::to_string(exaggeration) +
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
      p.body.getBodyRotation(p.state).convertRotationToBodyFixedXYZ() * (180.0 / SimTK::Pi);
  o.caption.push_back(format("Euler XYZ (body-fixed): %.1f, %.1f, %.1f deg", e[0], e[1], e[2]));
  if (!controller.empty()) o.caption.push_back("controller: " + controller);
  o.caption.push_back(format("deflection exaggerated x %.4g", exaggeration_));
  const Eigen::Vector2d range = p.sail->calcOutOfPlaneRange(p.state);
  if (range[1] > range[0]) {
    o.legend = Legend{range[0], range[1], "w elastic [m]", {}};
  }
  return o;
}

}  // namespace sail
