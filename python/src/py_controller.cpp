// Python controllers (py_controller.h).
#include "py_controller.h"
#include "sail/geometry/constants.h"

#include <cmath>
#include "sail/common/errors.h"

namespace sailpy {
namespace {

sail::VaneAllocationOptions allocationFor(const sail::FlexibleSail& sail,
                                          sail::VaneAllocationOptions o) {
  // As controllers/src/controller_handler.cpp: the sail's nominal pressure and vane area.
  const double P = sail.getOptions().sun.pressure;
  if (P > 0) o.pressure = P;
  if (sail.getModel()->vane_area > 0) o.vaneArea = sail.getModel()->vane_area;
  return o;
}

template <int N>
Eigen::Matrix<double, N, 1> fixedVector(py::handle h, const char* what) {
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(h);
  if (!a || a.size() != N)
    throw py::value_error(std::string("Python controller: ") + what + " must be " +
                          std::to_string(N) + " numbers, got " +
                          py::str(py::repr(h)).cast<std::string>());
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) {
    v[i] = a.data()[i];
    if (!std::isfinite(v[i]))
      throw py::value_error(std::string("Python controller: ") + what + "[" + std::to_string(i) +
                            "] = " + sail::formatNumber(v[i]) + " is not finite");
  }
  return v;
}

// The lateral model a Sensors object shares with its controller (always set by handleEvent;
// a Sensors made otherwise has none).
const sail::ControlModel& lateralModel(const Sensors& s) {
  if (!s.model) throw py::value_error("Sensors: no lateral model (only a controller's Sensors have R, B_U, boom_length)");
  return *s.model;
}

}  // namespace

VaneCommand::VaneCommand(const sail::FlexibleSail& sail, const sail::VaneAllocationOptions& options)
    : sail_(sail), allocator_(allocationFor(sail, options)) {}

sail::LateralForces VaneCommand::apply(SimTK::State& s, const sail::LateralForces& z, double dt) {
  const sail::VaneAngles alphaPrev = sail_.getVaneAngles(s);
  const double P0 = allocator_.getOptions().pressure;
  const double P = sail_.getOptions().sun.calcPressure(s.getTime());
  sail::VaneAngles alpha = alphaPrev;
  sail::LateralForces achieved = sail::LateralForces::Zero();
  if (P > 0) {
    const double scale = P0 / P;
    const sail::AllocationResult r =
        allocator_.allocate(sail_.getSunDirection_B(s), z * scale, alphaPrev, dt);
    alpha = r.alpha;
    achieved = r.zAchieved / scale;
  }
  sail_.setVaneAngles(s, alpha);
  sail_.setCommandedForces(s, z);
  return achieved;
}

PythonController::PythonController(const sail::FlexibleSail& sail, const sail::ControlModel& model,
                                   const Eigen::Vector4d& q_d, double rateHz,
                                   const sail::VaneAllocationOptions& allocation,
                                   py::object callback, std::shared_ptr<ErrorBox> box)
    : SimTK::PeriodicEventHandler(1.0 / rateHz), sail_(sail),
      model_(std::make_shared<const sail::ControlModel>(model)), q_d_(q_d),
      period_(1.0 / rateHz), command_(sail, allocation),
      callback_(new py::object(std::move(callback))), box_(std::move(box)) {}

PythonController::~PythonController() {
  py::gil_scoped_acquire gil;
  delete callback_;
}

void ErrorBox::rethrow() {
  std::shared_ptr<py::error_already_set> e = std::move(error);
  error.reset();
  e->restore();
  throw py::error_already_set();
}

void PythonController::handleEvent(SimTK::State& s, SimTK::Real, bool& terminate) const {
  terminate = false;
  const SimTK::System& system = sail_.getBody().getMatterSubsystem().getSystem();
  if (s.getSystemStage() < SimTK::Stage::Velocity) system.realize(s, SimTK::Stage::Velocity);
  const sail::SailOutputs o = sail_.calcOutputs(s);
  Sensors sn;
  sn.t = s.getTime();
  sail::SensorInput in;
  in.q_IB = o.q_IB;
  in.q_IB_desired = q_d_;
  in.w_IB_B = o.w_IB_B;
  in.v_IB_B = o.v_IB_B;
  in.eta = sail_.getEta(s);
  in.etaDot = sail_.getEtaDot(s);
  sn.m = sail::calcMeasurements(*model_, in);
  sn.v_traj_B = o.v_IB_B;
  sn.q_IB = o.q_IB;
  sn.q_d = q_d_;
  sn.w_IB_B = o.w_IB_B;
  sn.s_B = o.s_B;
  sn.eta = std::move(in.eta);
  sn.etaDot = std::move(in.etaDot);
  sn.alpha = sail_.getVaneAngles(s);
  sn.model = model_;  // shared: a Sensors kept by Python outlives the handler safely
  sn.index = box_->calls;
  const double dt = lastTime_ < 0 ? 0.0 : sn.t - lastTime_;

  bool angles = false;
  sail::LateralForces z = sail::LateralForces::Zero();
  sail::VaneAngles alpha = sail::VaneAngles::Zero();
  {
    py::gil_scoped_acquire gil;
    try {
      py::object r = (*callback_)(py::cast(sn));  // a copy: safe to keep
      if (py::isinstance<py::dict>(r)) {
        py::dict d = r;
        if (d.contains("alpha")) {
          alpha = fixedVector<8>(d["alpha"], "the returned 'alpha'");
          angles = true;
        } else if (d.contains("z")) {
          z = fixedVector<8>(d["z"], "the returned 'z'");
        } else {
          throw py::value_error("Python controller: a returned dict needs the key 'z' (8 lateral "
                                "forces [N]) or 'alpha' (8 vane angles [rad])");
        }
      } else {
        z = fixedVector<8>(r, "the returned lateral forces z");
      }
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();  // Ctrl-C
    } catch (py::error_already_set& e) {
      box_->error = std::make_shared<py::error_already_set>(std::move(e));
    } catch (const py::builtin_exception& e) {
      e.set_error();
      box_->error = std::make_shared<py::error_already_set>();
    }
    if (box_->error) {
      // Stops the run (status failed, reason = the Python message); the caller re-raises the
      // original exception with its traceback.
      const std::string what = box_->error->what();
      throw sail::CallbackError("Python controller raised at t = " + sail::formatNumber(sn.t) +
                               " s: " + what);
    }
  }
  ++box_->calls;
  lastTime_ = sn.t;
  if (angles) {
    for (int i = 0; i < 8; ++i)
      if (std::abs(alpha[i]) > sail::kPi / 2)
        throw sail::InputError("Python controller: vane angle alpha[" + std::to_string(i) +
                               "] = " + sail::formatNumber(alpha[i]) +
                               " rad is outside [-pi/2, pi/2]");
    sail_.setVaneAngles(s, alpha);
  } else {
    command_.apply(s, z, dt);
  }
}

void bindController(py::module_& m) {
  py::class_<Sensors>(m, "Sensors", R"(What a Python controller sees at one update (read-only).

The collocated measurements of the built-in laws (docs/controllers.md, control.h): Ry [rad]
(3) = 2 eps_e + R B_hat^T eta, Ry_dot [rad/s] (3), y_dot [m/s] (8, lateral tip velocities),
v_hub_B [m/s] (3); v_traj_B [m/s] (3) the exact trajectory (CM) velocity that av2 uses;
and the state behind them: t [s], q_IB and q_d (w, x, y, z), w_IB_B [rad/s] (3), s_B (Sun unit
vector in B), eta [kg^1/2 m] and eta_dot (N), alpha [rad] (8, the vane angles held now), R
[1/m] (3, 8) and B_U (3, 8) lateral matrices, boom_length [m], index (update number from 0).
Arrays are fresh copies. A Sensors object kept after its simulation (or run) is gone stays
valid: it holds its own values and shares the lateral model with its controller.)")
      .def_readonly("t", &Sensors::t)
      .def_property_readonly("Ry", [](const Sensors& s) { return s.m.Ry; })
      .def_property_readonly("Ry_dot", [](const Sensors& s) { return s.m.Ry_dot; })
      .def_property_readonly("y_dot", [](const Sensors& s) { return s.m.y_dot; })
      .def_property_readonly("v_hub_B", [](const Sensors& s) { return s.m.v_hub_B; })
      .def_readonly("v_traj_B", &Sensors::v_traj_B)
      .def_readonly("q_IB", &Sensors::q_IB)
      .def_readonly("q_d", &Sensors::q_d)
      .def_readonly("w_IB_B", &Sensors::w_IB_B)
      .def_readonly("s_B", &Sensors::s_B)
      .def_readonly("eta", &Sensors::eta)
      .def_readonly("eta_dot", &Sensors::etaDot)
      .def_readonly("alpha", &Sensors::alpha)
      .def_readonly("index", &Sensors::index)
      .def_property_readonly("R", [](const Sensors& s) { return Eigen::MatrixXd(lateralModel(s).R); })
      .def_property_readonly("B_U", [](const Sensors& s) { return Eigen::MatrixXd(lateralModel(s).B_U); })
      .def_property_readonly("boom_length", [](const Sensors& s) { return lateralModel(s).boomLength; });
}

}  // namespace sailpy
