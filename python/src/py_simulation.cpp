// sailsim.Simulation: one run stepped from Python (sail::Simulation, scenarios/simulation.h),
// and the runs of sailsim.run() with a Python controller or a progress callback.
#include "py_controller.h"

#include <cmath>

#include "sail/common/errors.h"
#include "sail/scenarios/run_status.h"
#include "sail/scenarios/scenario_runner.h"
#include "sail/scenarios/simulation.h"

namespace sailpy {
namespace {

constexpr double kDeg = sail::kRadToDeg;

// Python's pending signals (Ctrl-C) are checked this often while advance_to integrates with
// the GIL released: every 100 derivative evaluations of the integrator (the GIL is taken just
// for the check).
constexpr int kSignalCheckEvaluations = 100;

sail::VaneAllocationOptions allocationOptions(const sail::ScenarioConfig& c) {
  sail::VaneAllocationOptions a;
  a.w1 = c.w1;
  a.w2 = c.w2;
  a.slewRateLimit = c.slewRateLimit;
  a.lagTimeConstant = c.lagTimeConstant;
  return a;
}

// Checks the controller argument; returns the controller the C++ Simulation is built with
// (std::nullopt for "none" and for a Python callable, which drives the vanes itself).
sail::RunController simulationController(py::handle controller) {
  if (py::isinstance<py::str>(controller)) {
    const std::string name = controller.cast<std::string>();
    return translateErrors([&] { return sail::parseRunController(name); });
  }
  if (!PyCallable_Check(controller.ptr()))
    throw py::type_error("controller must be 'attitude', 'av1', 'av2', 'none' or a callable");
  return std::nullopt;
}

class PySimulation {
public:
  PySimulation(const PyModel& model, const PyScenario& scenario, py::object controller,
               py::object rate)
      : model_(model.model), config_(scenario.config) {
    const sail::RunController rc = simulationController(controller);
    label_ = PyCallable_Check(controller.ptr()) && !py::isinstance<py::str>(controller)
                 ? "python"
                 : sail::toString(rc);
    translateErrors([&] {
      sim_ = std::make_unique<sail::Simulation>(config_, model_, rc,
                                                model.path.empty() ? model.model.source() : model.path);
      return 0;
    });
    if (label_ == "python") {
      const double hz = rate.is_none() ? config_.controlRateHz : rate.cast<double>();
      if (!(hz > 0) || !std::isfinite(hz))
        throw py::value_error("Simulation: rate = " + sail::formatNumber(hz) + " Hz: must be > 0");
      pyController_ = new PythonController(
          sim_->getSail(), sail::ControlModel::fromModalModel(sim_->getSail().getModel()),
          sim_->getTargetQuaternion(), hz, allocationOptions(config_), controller, box_);
      sim_->addEventHandler(pyController_);  // Simbody owns it
    }
    command_ = std::make_unique<VaneCommand>(sim_->getSail(), allocationOptions(config_));
    // Ctrl-C while advance_to integrates: the integrator loop asks Python for its signals; a
    // raised KeyboardInterrupt stops advance_to (the State is where the integrator was) and
    // is re-raised there.
    sim_->setStopPoll(
        [this] {
          py::gil_scoped_acquire gil;
          if (PyErr_CheckSignals() == 0) return false;
          signal_ = std::make_shared<py::error_already_set>();  // takes the raised exception
          return true;
        },
        kSignalCheckEvaluations);
    translateErrors([&] {
      py::gil_scoped_release nogil;
      sim_->initialize();
      return 0;
    });
    raisePythonError();
  }

  ~PySimulation() {
    // The handler's destructor takes the GIL, which we hold: release it meanwhile.
    py::gil_scoped_release nogil;
    sim_.reset();
  }

  std::string advanceTo(double t) {
    if (!std::isfinite(t))
      throw py::value_error("advance_to: t = " + sail::formatNumber(t) +
                            " s is not a finite time; give the end time [s], >= the current "
                            "time " + sail::formatNumber(sim_->time()) + " s");
    if (!(t >= sim_->time()))
      throw py::value_error("advance_to: t = " + sail::formatNumber(t) + " s is before the current time " +
                            sail::formatNumber(sim_->time()) + " s");
    sail::RunStatus st = sail::RunStatus::Completed;
    try {
      py::gil_scoped_release nogil;
      st = sim_->advanceTo(t);
    } catch (const std::exception& e) {
      raisePythonError();
      translateErrors([&]() -> int { throw; });
    }
    raisePythonError();
    if (signal_) {  // KeyboardInterrupt (or what a SIGINT handler raised) while integrating
      std::shared_ptr<py::error_already_set> e = std::move(signal_);
      signal_.reset();
      e->restore();
      throw py::error_already_set();
    }
    return sail::toString(st);
  }

  const SimTK::State& state() const { return sim_->getState(); }
  sail::SailOutputs outputs() const {
    sim_->getSystem().realize(state(), SimTK::Stage::Velocity);
    return sim_->getSail().calcOutputs(state());
  }

  void setVaneAngles(const sail::VaneAngles& a) {
    translateErrors([&] {
      sim_->modifyState([&](SimTK::State& s) { sim_->getSail().setVaneAngles(s, a); });
      return 0;
    });
  }

  sail::LateralForces setLateralForces(const sail::LateralForces& z) {
    sail::LateralForces achieved;
    translateErrors([&] {
      sim_->modifyState([&](SimTK::State& s) {
        sim_->getSystem().realize(s, SimTK::Stage::Position);
        const double t = s.getTime();
        achieved = command_->apply(s, z, lastCommand_ < 0 ? 0.0 : t - lastCommand_);
        lastCommand_ = t;
      });
      return 0;
    });
    return achieved;
  }

  sail::Simulation& sim() { return *sim_; }
  const std::string& label() const { return label_; }
  long pythonCalls() const { return box_->calls; }

private:
  void raisePythonError() {
    if (box_->error) box_->rethrow();
  }

  sail::ModalModel model_;
  sail::ScenarioConfig config_;
  std::unique_ptr<sail::Simulation> sim_;
  PythonController* pyController_ = nullptr;  // owned by the Simbody system
  std::shared_ptr<ErrorBox> box_ = std::make_shared<ErrorBox>();
  std::unique_ptr<VaneCommand> command_;
  std::shared_ptr<py::error_already_set> signal_;  // raised by a signal handler while stepping
  std::string label_;
  double lastCommand_ = -1;
};

// sailsim.run() for every controller kind: the runner's own single run (the files sail_run
// writes), with a Python controller and a progress callback hooked in.
py::tuple runWithHooks(const PyScenario& s, py::object controller, const std::string& outDir,
                       py::object model, py::object plots, py::object writeStates,
                       py::object progress, py::object rate, bool verbose) {
  const sail::RunController rc = simulationController(controller);
  const bool python = !py::isinstance<py::str>(controller);
  sail::ScenarioConfig c = s.config;
  if (!plots.is_none()) c.plots = plots.cast<bool>();
  if (!writeStates.is_none()) c.writeStates = writeStates.cast<bool>();
  std::string modelFile;
  std::optional<sail::ModalModel> mm;
  if (!model.is_none()) {
    const PyModel& m = model.cast<const PyModel&>();
    if (m.path.empty())
      throw py::value_error("run: the model has no file (save it first with Model.save(path))");
    modelFile = m.path;
    mm = m.model;
  } else {
    modelFile = translateErrors([&] {
      py::gil_scoped_release nogil;
      return sail::prepareModelFile(c);
    });
    mm = translateErrors([&] {
      py::gil_scoped_release nogil;
      return sail::readModalModel(modelFile);
    });
  }
  double hz = rate.is_none() ? c.controlRateHz : rate.cast<double>();
  if (python && (!(hz > 0) || !std::isfinite(hz)))
    throw py::value_error("run: rate = " + sail::formatNumber(hz) + " Hz: must be > 0");

  auto box = std::make_shared<ErrorBox>();
  sail::RunHooks hooks;
  hooks.quiet = !verbose;
  if (python) {
    hooks.controllerLabel = "python";
    hooks.configure = [&](sail::Simulation& sim) {
      py::gil_scoped_acquire gil;
      sim.addEventHandler(new PythonController(
          sim.getSail(), sail::ControlModel::fromModalModel(sim.getSail().getModel()),
          sim.getTargetQuaternion(), hz, allocationOptions(c), controller, box));
    };
  }
  // After every chunk: the progress callback, and Python's pending signals (Ctrl-C), which
  // otherwise would wait for the end of the run. A raised exception interrupts the run and is
  // re-raised below.
  std::shared_ptr<py::error_already_set> progressError;
  {
    hooks.progress = [&](double t) {
      py::gil_scoped_acquire gil;
      if (progressError) return;
      try {
        if (!progress.is_none()) progress(t, c.duration);
        if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      } catch (py::error_already_set& e) {
        progressError = std::make_shared<py::error_already_set>(std::move(e));
        sail::requestInterrupt();
      }
    };
  }
  const std::string label = python ? "python" : sail::toString(rc);
  sail::RunSummary r;
  {
    py::gil_scoped_release nogil;
    r = sail::runSingle(c, *mm, modelFile, rc, outDir + "/" + label, hooks);
  }
  if (box->error) box->rethrow();  // the system is gone; the box kept the original exception
  if (progressError) {
    sail::clearInterrupt();
    progressError->restore();
    throw py::error_already_set();
  }
  return py::make_tuple(sail::toString(r.status), r.reason, r.outDir);
}

}  // namespace

void bindSimulation(py::module_& m) {
  py::class_<PySimulation>(m, "Simulation", R"(One simulation stepped from Python.

Simulation(model, scenario, controller='none', rate=None): the flexible sail of `model` (a
Model) with the scenario's environment, initial conditions, integrator and gains, and a
controller: 'attitude', 'av1', 'av2', 'none' (the vanes hold what you set) or a Python
callable f(sensors) -> 8 lateral forces z [N] (or {'z': ...} / {'alpha': 8 angles [rad]}),
called every 1/rate s (default: the scenario's control.rate_hz) with a Sensors object. The
simulation starts initialised at t = 0 (the controller has run once). advance_to(t) integrates
with the GIL released. Frames: B body (mean axes at the CM), I inertial; SI units.)")
      .def(py::init<const PyModel&, const PyScenario&, py::object, py::object>(), py::arg("model"),
           py::arg("scenario"), py::arg("controller") = "none", py::arg("rate") = py::none())
      .def("advance_to", &PySimulation::advanceTo, py::arg("t"),
           "Integrates to t [s] (finite, >= time; else ValueError); returns 'completed' or "
           "'interrupted'. Ctrl-C stops it within milliseconds with KeyboardInterrupt (the "
           "simulation stays where the integrator was and can be advanced again). A Python "
           "controller's exception is re-raised with its traceback; non-finite states raise "
           "RuntimeError.")
      .def_property_readonly("time", [](PySimulation& s) { return s.sim().time(); }, "[s] simulated time.")
      .def_property_readonly("controller", &PySimulation::label)
      .def_property_readonly("python_calls", &PySimulation::pythonCalls,
                             "Number of Python controller calls so far.")
      .def_property_readonly("quaternion", [](PySimulation& s) { return Eigen::Vector4d(s.outputs().q_IB); },
                             "(4,) attitude quaternion (w, x, y, z) taking B to I.")
      .def_property_readonly("angular_velocity", [](PySimulation& s) { return Eigen::Vector3d(s.outputs().w_IB_B); },
                             "[rad/s] (3,) angular velocity of B in I, B components.")
      .def_property_readonly("euler_deg", [](PySimulation& s) { return Eigen::Vector3d(s.outputs().euler123 * kDeg); },
                             "[deg] (3,) body-fixed x1-x2-x3 Euler angles.")
      .def_property_readonly("attitude_error_deg", [](PySimulation& s) {
            const Eigen::Vector4d qe = sail::calcErrorQuaternion(s.sim().getTargetQuaternion(), s.outputs().q_IB);
            return 2.0 * std::acos(std::min(1.0, std::abs(qe[0]))) * kDeg;
          }, "[deg] principal angle of the error quaternion q_d^-1 q.")
      .def_property_readonly("eta", [](PySimulation& s) { return s.sim().getSail().getEta(s.state()); },
                             "[kg^1/2 m] (N,) modal coordinates.")
      .def_property_readonly("eta_dot", [](PySimulation& s) { return s.sim().getSail().getEtaDot(s.state()); },
                             "[kg^1/2 m/s] (N,) modal rates.")
      .def_property_readonly("vane_angles", [](PySimulation& s) { return sail::VaneAngles(s.sim().getSail().getVaneAngles(s.state())); },
                             "[rad] (8,) (alpha1, alpha2) of vanes 1..4.")
      .def_property_readonly("commanded_forces", [](PySimulation& s) { return sail::LateralForces(s.sim().getSail().getCommandedForces(s.state())); },
                             "[N] (8,) last commanded lateral forces z.")
      .def_property_readonly("tip_velocity", [](PySimulation& s) { return Eigen::Vector3d(s.outputs().ud_b1_B); },
                             "[m/s] (3,) elastic velocity of the boom-1 tip, in B.")
      .def_property_readonly("s1_velocity", [](PySimulation& s) { return Eigen::Vector3d(s.outputs().ud_s1_B); },
                             "[m/s] (3,) elastic velocity of point s1, in B.")
      .def_property_readonly("cm_velocity", [](PySimulation& s) { return Eigen::Vector3d(s.outputs().v_IB_B); },
                             "[m/s] (3,) velocity of the CM, in B.")
      .def_property_readonly("energy", [](PySimulation& s) {
            const sail::SailOutputs o = s.outputs();
            return py::make_tuple(o.rigidKinetic, o.modalKinetic, o.modalStrain);
          }, "[J] (rigid kinetic, modal kinetic, strain).")
      .def("set_vane_angles", [](PySimulation& s, const sail::VaneAngles& a) { s.setVaneAngles(a); },
           py::arg("alpha"), "Sets the 8 vane angles [rad] (|alpha| <= pi/2), held until changed "
           "(a built-in or Python controller overwrites them at its next update).")
      .def("set_lateral_forces", [](PySimulation& s, const sail::LateralForces& z) { return s.setLateralForces(z); },
           py::arg("z"), "Commands 8 lateral forces z [N]: the controllers' allocation (Eq. 4) "
           "picks the vane angles for the current Sun; returns the achieved forces [N].");

  m.def("_run", &runWithHooks, py::arg("scenario"), py::arg("controller"), py::arg("out"),
        py::arg("model") = py::none(), py::arg("plots") = py::none(),
        py::arg("states") = py::none(), py::arg("progress") = py::none(),
        py::arg("rate") = py::none(), py::arg("verbose") = false);
}

}  // namespace sailpy
