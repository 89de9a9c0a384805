// Python controllers (py_controller.h).
#include "py_controller.h"

#include <cctype>
#include <cmath>
#include <limits>

#include "sail/common/errors.h"
#include "sail/geometry/constants.h"
#include "sail/scenarios/run_status.h"
#include "sail/simbody_sail/state_vector.h"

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
  if (!s.model)
    throw py::value_error(
        "Sensors: no lateral model (only a controller's Sensors have R, B_U, boom_length)");
  return *s.model;
}

}  // namespace

VaneCommand::VaneCommand(const sail::FlexibleSail& sail, const sail::VaneAllocationOptions& options)
    : sail_(sail), allocator_(allocationFor(sail, options)) {}

sail::LateralForces VaneCommand::apply(SimTK::State& s, const sail::LateralForces& z, double dt) {
  const sail::VaneAngles alphaPrev = sail_.getVaneAngles(s);
  const double P0 = allocator_.getOptions().pressure;
  const double P = sail_.getSolarPressure(s);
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

// ---- the State element holding the controller's memory ------------------------------------

/// The memory discrete variable (sail/simbody_sail/state_vector.h), as the built-in
/// controllers keep theirs.
class PythonMemoryElement final : public sail::StateVectorElement {
 public:
  using sail::StateVectorElement::StateVectorElement;
};

namespace {

using L = PythonMemoryLayout;

SimTK::Vector initialMemory(double rateHz, const Eigen::VectorXd& user) {
  SimTK::Vector m(L::kUser + static_cast<int>(user.size()));
  m[L::kLastTime] = std::numeric_limits<double>::quiet_NaN();
  m[L::kUpdates] = 0;
  m[L::kRate] = rateHz;
  for (int i = 0; i < user.size(); ++i) m[L::kUser + i] = user[i];
  return m;
}

}  // namespace

/// What the callback returned.
struct PythonController::Reply {
  bool angles = false;
  sail::LateralForces z = sail::LateralForces::Zero();
  sail::VaneAngles alpha = sail::VaneAngles::Zero();
  std::optional<Eigen::VectorXd> memory;
};

PythonController::PythonController(const sail::FlexibleSail& sail, const sail::ControlModel& model,
                                   const Eigen::Vector4d& q_d, double rateHz,
                                   const sail::VaneAllocationOptions& allocation,
                                   py::object callback, std::shared_ptr<ErrorBox> box,
                                   const Eigen::VectorXd& memory, std::string name)
    : sail::ExternalController(1.0 / rateHz),
      sail_(sail),
      model_(std::make_shared<const sail::ControlModel>(model)),
      q_d_(q_d),
      rateHz_(rateHz),
      userSize_(static_cast<int>(memory.size())),
      name_(std::move(name)),
      command_(sail, allocation),
      callback_(new py::object(std::move(callback))),
      box_(std::move(box)) {
  auto& forces = const_cast<SimTK::GeneralForceSubsystem&>(sail.getForceSubsystem());
  auto* element =
      new PythonMemoryElement(forces.getMySubsystemIndex(), initialMemory(rateHz, memory));
  SimTK::Force::Custom(forces, element);  // the subsystem owns it
  memory_ = element;
}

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

long PythonController::getNumUpdates(const SimTK::State& s) const {
  return static_cast<long>(memory_->get(s)[L::kUpdates]);
}

Eigen::VectorXd PythonController::getUserMemory(const SimTK::State& s) const {
  const SimTK::Vector& m = memory_->get(s);
  Eigen::VectorXd v(userSize_);
  for (int i = 0; i < userSize_; ++i) v[i] = m[L::kUser + i];
  return v;
}

// The sensors of the built-in laws at the State's time, and the memory the State holds.
Sensors PythonController::sense(SimTK::State& s) const {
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
  sn.index = getNumUpdates(s);
  sn.memory = getUserMemory(s);
  return sn;
}

namespace {

// The returned "memory": \p n finite numbers.
Eigen::VectorXd userMemory(py::handle h, int n, const std::string& name) {
  if (n == 0)
    throw py::value_error("Python controller '" + name +
                          "': returned 'memory' but declared "
                          "none; give memory= (its initial value) to run() / Simulation()");
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(h);
  if (!a || a.ndim() > 1 || a.size() != n)
    throw py::value_error("Python controller '" + name + "': the returned 'memory' must be " +
                          std::to_string(n) + " numbers (the size of memory=), got " +
                          py::str(py::repr(h)).cast<std::string>());
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) {
    v[i] = a.data()[i];
    if (!std::isfinite(v[i]))
      throw py::value_error("Python controller '" + name + "': the returned 'memory'[" +
                            std::to_string(i) + "] = " + sail::formatNumber(v[i]) +
                            " is not finite");
  }
  return v;
}

}  // namespace

// Calls the callable with the GIL taken; a Python exception is kept in the box and stops the
// run (status failed, reason = the Python message); the caller re-raises the original one.
PythonController::Reply PythonController::call(const Sensors& sn) const {
  py::gil_scoped_acquire gil;
  Reply out;
  try {
    py::object r = (*callback_)(py::cast(sn));  // a copy: safe to keep
    if (py::isinstance<py::dict>(r)) {
      py::dict d = r;
      if (d.contains("alpha")) {
        out.alpha = fixedVector<8>(d["alpha"], "the returned 'alpha'");
        out.angles = true;
      } else if (d.contains("z")) {
        out.z = fixedVector<8>(d["z"], "the returned 'z'");
      } else {
        throw py::value_error(
            "Python controller: a returned dict needs the key 'z' (8 lateral "
            "forces [N]) or 'alpha' (8 vane angles [rad])");
      }
      if (d.contains("memory")) out.memory = userMemory(d["memory"], userSize_, name_);
    } else {
      out.z = fixedVector<8>(r, "the returned lateral forces z");
    }
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();  // Ctrl-C
  } catch (py::error_already_set& e) {
    if (box_->signalsInterrupt && e.matches(PyExc_KeyboardInterrupt)) {
      // Ctrl-C (in the callable or right after it): the run is interrupted before this
      // update, whose State is the last restart point (the checkpoint).
      if (!box_->signal) box_->signal = std::make_shared<py::error_already_set>(std::move(e));
      sail::requestInterrupt();
      throw sail::RunInterrupted(sn.t);
    }
    box_->error = std::make_shared<py::error_already_set>(std::move(e));
  } catch (const py::builtin_exception& e) {
    e.set_error();
    box_->error = std::make_shared<py::error_already_set>();
  }
  if (box_->error)
    throw sail::CallbackError("Python controller raised at t = " + sail::formatNumber(sn.t) +
                              " s: " + box_->error->what());
  return out;
}

// A State whose memory was made at another rate (a checkpoint resumed with another rate=).
void PythonController::checkRate(const SimTK::Vector& m, double t) const {
  if (m[L::kRate] == rateHz_) return;
  throw sail::InputError("Python controller '" + name_ + "' at t = " + sail::formatNumber(t) +
                         " s: the State's controller memory was made at rate " +
                         sail::formatNumber(m[L::kRate]) + " Hz, this controller runs at " +
                         sail::formatNumber(rateHz_) +
                         " Hz; resume a run with the rate it was started with");
}

void PythonController::handleEvent(SimTK::State& s, SimTK::Real, bool& terminate) const {
  terminate = false;
  if (restartPoint) restartPoint(s);  // before the update: a restart point (checkpoint.h)
  checkRate(memory_->get(s), s.getTime());
  const Sensors sn = sense(s);
  const double last = memory_->get(s)[L::kLastTime];
  const double dt = std::isnan(last) ? 0.0 : sn.t - last;
  const Reply r = call(sn);
  if (r.angles) {
    for (int i = 0; i < 8; ++i)
      if (std::abs(r.alpha[i]) > sail::kPi / 2)
        throw sail::InputError("Python controller: vane angle alpha[" + std::to_string(i) + "] = " +
                               sail::formatNumber(r.alpha[i]) + " rad is outside [-pi/2, pi/2]");
    sail_.setVaneAngles(s, r.alpha);
  } else {
    command_.apply(s, r.z, dt);
  }
  SimTK::Vector& m = memory_->upd(s);
  m[L::kLastTime] = sn.t;
  m[L::kUpdates] += 1;
  if (r.memory)
    for (int i = 0; i < userSize_; ++i) m[L::kUser + i] = (*r.memory)[i];
}

namespace {

const char* const kBuiltinNames[] = {"attitude", "av1", "av2", "none"};

bool isBuiltinName(const std::string& n) {
  for (const char* b : kBuiltinNames)
    if (n == b) return true;
  return false;
}

// "PiLaw" -> "pi_law", "AV3Law" -> "av3_law"; characters other than letters and digits -> '_'.
std::string snakeCase(const std::string& in) {
  std::string out;
  for (size_t i = 0; i < in.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(in[i]);
    const bool upper = std::isupper(c) != 0;
    if (upper && i > 0 && !out.empty() && out.back() != '_') {
      const unsigned char p = static_cast<unsigned char>(in[i - 1]);
      const bool nextLower =
          i + 1 < in.size() && std::islower(static_cast<unsigned char>(in[i + 1]));
      if (std::islower(p) || std::isdigit(p) || (std::isupper(p) && nextLower)) out += '_';
    }
    out += std::isalnum(c) ? static_cast<char>(std::tolower(c)) : '_';
  }
  return out.empty() ? std::string("python") : out;
}

void checkName(const std::string& n) {
  const bool ok = !n.empty() && n.size() <= 100 && n[0] != '.' &&
                  n.find_first_not_of(
                      "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                      "0123456789_-.") == std::string::npos;
  if (!ok)
    throw py::value_error("controller name '" + n +
                          "': a name is 1 to 100 letters, digits, "
                          "'_', '-' or '.', not starting with '.' (it names the run folder)");
  if (isBuiltinName(n))
    throw py::value_error("controller name '" + n +
                          "' is a built-in controller's (attitude, "
                          "av1, av2, none); give the Python controller another name");
}

}  // namespace

std::string pythonControllerName(py::handle controller, py::handle name) {
  if (!name.is_none()) {
    if (!py::isinstance<py::str>(name))
      throw py::type_error("controller name must be a str, got " +
                           py::str(py::repr(name)).cast<std::string>());
    const std::string n = name.cast<std::string>();
    checkName(n);
    return n;
  }
  const py::handle type = reinterpret_cast<PyObject*>(Py_TYPE(controller.ptr()));
  const std::string module = py::str(type.attr("__module__")).cast<std::string>();
  if (module == "builtins" || module == "functools") return "python";
  std::string n = snakeCase(py::str(type.attr("__name__")).cast<std::string>());
  if (isBuiltinName(n)) n = "python_" + n;
  checkName(n);
  return n;
}

Eigen::VectorXd pythonControllerMemory(py::handle memory, const std::string& name) {
  py::object m = py::reinterpret_borrow<py::object>(memory);
  if (m.is_none()) return Eigen::VectorXd();
  const std::string what =
      "Python controller '" + name + "': memory = " + py::str(py::repr(m)).cast<std::string>();
  if (py::isinstance<py::bool_>(m)) throw py::value_error(what + ": give None, a size or numbers");
  if (py::isinstance<py::int_>(m)) {
    const long n = m.cast<long>();
    if (n < 0 || n > 1000000) throw py::value_error(what + ": a size is 0 to 1000000 numbers");
    return Eigen::VectorXd::Zero(n);
  }
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(m);
  if (!a || a.ndim() != 1)
    throw py::value_error(what + ": give None, a size (int) or a 1-D sequence of numbers");
  Eigen::VectorXd v(a.size());
  for (py::ssize_t i = 0; i < a.size(); ++i) {
    v[i] = a.data()[i];
    if (!std::isfinite(v[i]))
      throw py::value_error(what + ": entry " + std::to_string(i) + " is not finite");
  }
  return v;
}

void bindController(py::module_& m) {
  py::class_<Sensors>(m, "Sensors", R"(What a Python controller sees at one update (read-only).

The collocated measurements of the built-in laws (docs/controllers.md, control.h): Ry [rad]
(3) = 2 eps_e + R B_hat^T eta, Ry_dot [rad/s] (3), y_dot [m/s] (8, lateral tip velocities),
v_hub_B [m/s] (3); v_traj_B [m/s] (3) the exact trajectory (CM) velocity that av2 uses;
and the state behind them: t [s], q_IB and q_d (w, x, y, z), w_IB_B [rad/s] (3), s_B (Sun unit
vector in B), eta [kg^1/2 m] and eta_dot (N), alpha [rad] (8, the vane angles held now), R
[1/m] (3, 8) and B_U (3, 8) lateral matrices, boom_length [m], index (update number from 0),
memory (the controller's own memory as it returned it last time, its initial value at the first
update; empty without memory=; kept in the Simbody State, so it is checkpointed and resumed).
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
      .def_readonly("memory", &Sensors::memory)
      .def_property_readonly("R",
                             [](const Sensors& s) { return Eigen::MatrixXd(lateralModel(s).R); })
      .def_property_readonly("B_U",
                             [](const Sensors& s) { return Eigen::MatrixXd(lateralModel(s).B_U); })
      .def_property_readonly("boom_length",
                             [](const Sensors& s) { return lateralModel(s).boomLength; });
}

}  // namespace sailpy
