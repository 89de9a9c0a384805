// sailsim.Simulation: one run stepped from Python (sail::Simulation, scenarios/simulation.h),
// and the runs of sailsim.run() with a Python controller or a progress callback.
#include <cmath>

#include "py_controller.h"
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
               py::object rate, py::object name, py::object memory)
      : model_(model.model), config_(scenario.config) {
    const sail::RunController rc = simulationController(controller);
    const bool python = !py::isinstance<py::str>(controller);
    label_ = python ? pythonControllerName(controller, name) : sail::toString(rc);
    const Eigen::VectorXd initial =
        python ? pythonControllerMemory(memory, label_) : Eigen::VectorXd();
    translateErrors([&] {
      sim_ = std::make_unique<sail::Simulation>(
          config_, model_, rc, model.path.empty() ? model.model.source() : model.path);
      return 0;
    });
    if (python) {
      const double hz = rate.is_none() ? config_.controlRateHz : rate.cast<double>();
      if (!(hz > 0) || !std::isfinite(hz))
        throw py::value_error("Simulation: rate = " + sail::formatNumber(hz) + " Hz: must be > 0");
      pyController_ = new PythonController(
          sim_->getSail(), sail::ControlModel::fromModalModel(sim_->getSail().getModel()),
          sim_->getTargetQuaternion(), hz, allocationOptions(config_), controller, box_, initial,
          label_);
      sim_->addController(pyController_);  // Simbody owns it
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
    try {
      py::gil_scoped_release nogil;
      sim_->initialize();  // the Python controller's first update (t = 0)
    } catch (const std::exception&) {
      raisePythonError();  // its own exception, with its traceback
      translateErrors([&]() -> int { throw; });
    }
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
                            "time " +
                            sail::formatNumber(sim_->time()) + " s");
    if (!(t >= sim_->time()))
      throw py::value_error("advance_to: t = " + sail::formatNumber(t) +
                            " s is before the current time " + sail::formatNumber(sim_->time()) +
                            " s");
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
  long pythonCalls() const { return pyController_ ? pyController_->getNumUpdates(state()) : 0; }
  Eigen::VectorXd memory() const {
    return pyController_ ? pyController_->getUserMemory(state()) : Eigen::VectorXd();
  }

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

// The model file and model of a run: \p model's (a loaded Model with a file) or the scenario's
// (exported on demand into the model cache).
std::pair<std::string, sail::ModalModel> runModel(const sail::ScenarioConfig& c, py::object model) {
  if (!model.is_none()) {
    const PyModel& m = model.cast<const PyModel&>();
    if (m.path.empty())
      throw py::value_error("run: the model has no file (save it first with Model.save(path))");
    return {m.path, m.model};
  }
  std::string modelFile = translateErrors([&] {
    py::gil_scoped_release nogil;
    return sail::prepareModelFile(c);
  });
  sail::ModalModel mm = translateErrors([&] {
    py::gil_scoped_release nogil;
    return sail::readModalModel(modelFile);
  });
  return {modelFile, std::move(mm)};
}

// After every chunk: the progress callback, and Python's pending signals (Ctrl-C), which
// otherwise would wait for the end of the run. A raised exception interrupts the run (kept in
// \p error, re-raised by the caller).
std::function<void(double)> progressHook(py::object progress, double duration,
                                         std::shared_ptr<py::error_already_set>& error) {
  return [progress, duration, &error](double t) {
    py::gil_scoped_acquire gil;
    if (error) return;
    try {
      if (!progress.is_none()) progress(t, duration);
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    } catch (py::error_already_set& e) {
      error = std::make_shared<py::error_already_set>(std::move(e));
      sail::requestInterrupt();
    }
  };
}

// What sailsim.run() gets besides the scenario and the controller.
struct RunArgs {
  std::string outDir;
  py::object model, plots, writeStates, progress, rate, name, memory;
  bool verbose = false, resume = false;
};

// sailsim.run() for every controller kind: the runner's own single run (the files sail_run
// writes), with a Python controller and a progress callback hooked in; or, with resume, the
// continuation of the interrupted run in <out>/<name> from its checkpoint.
py::tuple runWithHooks(const PyScenario& s, py::object controller, const RunArgs& a) {
  const sail::RunController rc = simulationController(controller);
  const bool python = !py::isinstance<py::str>(controller);
  const std::string label = python ? pythonControllerName(controller, a.name) : sail::toString(rc);
  const Eigen::VectorXd initial =
      python ? pythonControllerMemory(a.memory, label) : Eigen::VectorXd();
  sail::ScenarioConfig c = s.config;
  if (!a.plots.is_none()) c.plots = a.plots.cast<bool>();
  if (!a.writeStates.is_none()) c.writeStates = a.writeStates.cast<bool>();
  const std::pair<std::string, sail::ModalModel> model = runModel(c, a.model);
  const std::string& modelFile = model.first;
  double hz = a.rate.is_none() ? c.controlRateHz : a.rate.cast<double>();
  if (python && (!(hz > 0) || !std::isfinite(hz)))
    throw py::value_error("run: rate = " + sail::formatNumber(hz) + " Hz: must be > 0");

  auto box = std::make_shared<ErrorBox>();
  box->signalsInterrupt = true;
  sail::RunHooks hooks;
  hooks.quiet = !a.verbose;
  if (python) {
    hooks.controllerLabel = label;
    hooks.configure = [&](sail::Simulation& sim) {
      py::gil_scoped_acquire gil;
      sim.addController(new PythonController(
          sim.getSail(), sail::ControlModel::fromModalModel(sim.getSail().getModel()),
          sim.getTargetQuaternion(), hz, allocationOptions(c), controller, box, initial, label));
    };
  }
  std::shared_ptr<py::error_already_set> progressError;
  hooks.progress = progressHook(a.progress, c.duration, progressError);
  const std::string runDir = a.outDir + "/" + label;
  sail::RunSummary r;
  bool published = true;
  if (a.resume) {
    r = translateErrors([&] {
      py::gil_scoped_release nogil;
      return sail::resumeRun(c, runDir, rc, hooks, modelFile, &published);
    });
  } else {
    py::gil_scoped_release nogil;
    r = sail::runSingle(c, model.second, modelFile, rc, runDir, hooks);
  }
  if (box->error) box->rethrow();  // the system is gone; the box kept the original exception
  for (auto* e : {&progressError, &box->signal}) {  // Ctrl-C: KeyboardInterrupt
    if (!*e) continue;
    sail::clearInterrupt();
    (*e)->restore();
    throw py::error_already_set();
  }
  if (!published)
    throw std::runtime_error("run(resume=True): the continued run " + sail::toString(r.status) +
                             " before its next checkpoint (" + r.reason + "); " + runDir +
                             " is unchanged");
  return py::make_tuple(sail::toString(r.status), r.reason, r.outDir);
}

}  // namespace

void bindSimulation(py::module_& m) {
  py::class_<PySimulation>(m, "Simulation", R"(One simulation stepped from Python.

Simulation(model, scenario, controller='none', rate=None): the flexible sail of `model` (a
Model) with the scenario's environment, initial conditions, integrator and gains, and a
controller: 'attitude', 'av1', 'av2', 'none' (the vanes hold what you set) or a Python
callable f(sensors) -> 8 lateral forces z [N] (or {'z': ...} / {'alpha': 8 angles [rad]}, with
'memory': ... when it declared memory=), named name= (default docs/python.md), called every
1/rate s (default: the scenario's control.rate_hz) with a Sensors object. The
simulation starts initialised at t = 0 (the controller has run once). advance_to(t) integrates
with the GIL released. Frames: B body (mean axes at the CM), I inertial; SI units.)")
      .def(py::init<const PyModel&, const PyScenario&, py::object, py::object, py::object,
                    py::object>(),
           py::arg("model"), py::arg("scenario"), py::arg("controller") = "none",
           py::arg("rate") = py::none(), py::kw_only(), py::arg("name") = py::none(),
           py::arg("memory") = py::none())
      .def("advance_to", &PySimulation::advanceTo, py::arg("t"),
           "Integrates to t [s] (finite, >= time; else ValueError); returns 'completed' or "
           "'interrupted'. Ctrl-C stops it within milliseconds with KeyboardInterrupt (the "
           "simulation stays where the integrator was and can be advanced again). A Python "
           "controller's exception is re-raised with its traceback; non-finite states raise "
           "RuntimeError.")
      .def_property_readonly(
          "time", [](PySimulation& s) { return s.sim().time(); }, "[s] simulated time.")
      .def_property_readonly("controller", &PySimulation::label)
      .def_property_readonly("python_calls", &PySimulation::pythonCalls,
                             "Number of Python controller calls so far (from the State).")
      .def_property_readonly("memory", &PySimulation::memory,
                             "The Python controller's own memory (memory=) as the State holds it "
                             "now: what it returned at its last update (empty without memory=).")
      .def_property_readonly(
          "quaternion", [](PySimulation& s) { return Eigen::Vector4d(s.outputs().q_IB); },
          "(4,) attitude quaternion (w, x, y, z) taking B to I.")
      .def_property_readonly(
          "angular_velocity", [](PySimulation& s) { return Eigen::Vector3d(s.outputs().w_IB_B); },
          "[rad/s] (3,) angular velocity of B in I, B components.")
      .def_property_readonly(
          "euler_deg", [](PySimulation& s) { return Eigen::Vector3d(s.outputs().euler123 * kDeg); },
          "[deg] (3,) body-fixed x1-x2-x3 Euler angles.")
      .def_property_readonly(
          "attitude_error_deg",
          [](PySimulation& s) {
            const Eigen::Vector4d qe =
                sail::calcErrorQuaternion(s.sim().getTargetQuaternion(), s.outputs().q_IB);
            return 2.0 * std::acos(std::min(1.0, std::abs(qe[0]))) * kDeg;
          },
          "[deg] principal angle of the error quaternion q_d^-1 q.")
      .def_property_readonly(
          "eta", [](PySimulation& s) { return s.sim().getSail().getEta(s.state()); },
          "[kg^1/2 m] (N,) modal coordinates.")
      .def_property_readonly(
          "eta_dot", [](PySimulation& s) { return s.sim().getSail().getEtaDot(s.state()); },
          "[kg^1/2 m/s] (N,) modal rates.")
      .def_property_readonly(
          "vane_angles",
          [](PySimulation& s) {
            return sail::VaneAngles(s.sim().getSail().getVaneAngles(s.state()));
          },
          "[rad] (8,) (alpha1, alpha2) of vanes 1..4.")
      .def_property_readonly(
          "commanded_forces",
          [](PySimulation& s) {
            return sail::LateralForces(s.sim().getSail().getCommandedForces(s.state()));
          },
          "[N] (8,) last commanded lateral forces z.")
      .def_property_readonly(
          "tip_velocity", [](PySimulation& s) { return Eigen::Vector3d(s.outputs().ud_b1_B); },
          "[m/s] (3,) elastic velocity of the boom-1 tip, in B.")
      .def_property_readonly(
          "s1_velocity", [](PySimulation& s) { return Eigen::Vector3d(s.outputs().ud_s1_B); },
          "[m/s] (3,) elastic velocity of point s1, in B.")
      .def_property_readonly(
          "cm_velocity", [](PySimulation& s) { return Eigen::Vector3d(s.outputs().v_IB_B); },
          "[m/s] (3,) velocity of the CM, in B.")
      .def_property_readonly(
          "energy",
          [](PySimulation& s) {
            const sail::SailOutputs o = s.outputs();
            return py::make_tuple(o.rigidKinetic, o.modalKinetic, o.modalStrain);
          },
          "[J] (rigid kinetic, modal kinetic, strain).")
      .def(
          "set_vane_angles", [](PySimulation& s, const sail::VaneAngles& a) { s.setVaneAngles(a); },
          py::arg("alpha"),
          "Sets the 8 vane angles [rad] (|alpha| <= pi/2), held until changed "
          "(a built-in or Python controller overwrites them at its next update).")
      .def(
          "set_lateral_forces",
          [](PySimulation& s, const sail::LateralForces& z) { return s.setLateralForces(z); },
          py::arg("z"),
          "Commands 8 lateral forces z [N]: the controllers' allocation (Eq. 4) "
          "picks the vane angles for the current Sun; returns the achieved forces [N].");

  m.def(
      "_run",
      [](const PyScenario& s, py::object controller, const std::string& out, py::object model,
         py::object plots, py::object states, py::object progress, py::object rate, bool verbose,
         py::object name, py::object memory, bool resume) {
        RunArgs a{out, model, plots, states, progress, rate, name, memory, verbose, resume};
        return runWithHooks(s, std::move(controller), a);
      },
      py::arg("scenario"), py::arg("controller"), py::arg("out"), py::arg("model") = py::none(),
      py::arg("plots") = py::none(), py::arg("states") = py::none(),
      py::arg("progress") = py::none(), py::arg("rate") = py::none(), py::arg("verbose") = false,
      py::arg("name") = py::none(), py::arg("memory") = py::none(), py::arg("resume") = false);
  m.def(
      "_controller_name",
      [](py::object controller, py::object name) {
        if (py::isinstance<py::str>(controller)) return controller.cast<std::string>();
        return pythonControllerName(controller, name);
      },
      py::arg("controller"), py::arg("name") = py::none(),
      "The run folder name of a controller: a built-in one's name, or a Python controller's "
      "(name=, its 'name' attribute, or derived from its class; docs/python.md).");
}

}  // namespace sailpy
