#pragma once
// A controller written in Python: a Simbody PeriodicEventHandler that, at the control rate,
// samples the collocated sensors the built-in laws see (control.h calcMeasurements) and calls a
// Python callable, then hands the lateral forces it returns to the existing allocation (the
// same Allocator and pressure scaling as controllers/src/controller_handler.cpp) or takes the
// vane angles it returns directly. The GIL is taken only inside the callback.
//
// Everything an update depends on lives in the Simbody State (one discrete variable,
// PythonMemoryLayout), as for the built-in controllers (controllers.h ControllerMemoryLayout):
// the last update time, the update count, the rate, and the memory the Python controller
// declared (memory=) and returns; so a Python-controlled run checkpoints and resumes bit for bit
// (docs/checkpoints.md, docs/python.md). The handler keeps no memory across updates.
#include <Simbody.h>

#include <memory>
#include <optional>

#include "common.h"
#include "sail/controllers/control.h"
#include "sail/controllers/vane_allocation.h"
#include "sail/scenarios/simulation.h"
#include "sail/simbody_sail/flexible_sail.h"

namespace sailpy {

/// What the Python callable receives (attributes copied into NumPy arrays on access). A
/// Sensors object may be kept by Python beyond its simulation: it owns everything it reads
/// (the lateral model is shared with the controller that made it, so it stays alive as long
/// as either does).
struct Sensors {
  double t = 0;                                        ///< [s]
  sail::Measurements m;                                ///< Ry, Ry_dot, y_dot, v_hub_B
  Eigen::Vector3d v_traj_B = Eigen::Vector3d::Zero();  ///< [m/s] exact trajectory velocity
  Eigen::Vector4d q_IB = Eigen::Vector4d(1, 0, 0, 0);
  Eigen::Vector4d q_d = Eigen::Vector4d(1, 0, 0, 0);
  Eigen::Vector3d w_IB_B = Eigen::Vector3d::Zero();
  Eigen::Vector3d s_B = Eigen::Vector3d::UnitZ();
  Eigen::VectorXd eta, etaDot;
  sail::VaneAngles alpha = sail::VaneAngles::Zero();  ///< [rad] current (held) vane angles
  std::shared_ptr<const sail::ControlModel> model;    ///< R, B_U, boom length (shared)
  long index = 0;                                     ///< update number, 0 at the first
  Eigen::VectorXd memory;  ///< the controller's own memory (memory=), as returned last time
};

/// The Python controller's memory in its discrete variable of the State (a SimTK::Vector):
///   [kLastTime]  [s] time of the last update (NaN before the first)
///   [kUpdates]   number of updates so far (an integer, exact in a double)
///   [kRate]      [Hz] the rate it was made with (a resume with another rate is refused)
///   [kUser ...]  the memory the Python controller declared (memory=) and returns
struct PythonMemoryLayout {
  static constexpr int kLastTime = 0, kUpdates = 1, kRate = 2, kUser = 3;
};

/// Lateral forces -> vane angles with the controller's allocation (pressure scaled to P(t)).
class VaneCommand {
 public:
  VaneCommand(const sail::FlexibleSail& sail, const sail::VaneAllocationOptions& options);
  /// Allocates \p z [N] at the State's time, Sun and current angles, writes the angles and the
  /// commanded forces into \p s; returns the achieved forces [N]. \p dt: time since the last
  /// command (slew limit / lag only).
  sail::LateralForces apply(SimTK::State& s, const sail::LateralForces& z, double dt);

 private:
  const sail::FlexibleSail& sail_;
  sail::Allocator allocator_;
};

/// Where a Python controller keeps the exception its callback raised; shared with the caller so
/// that it outlives the handler (which the Simbody system owns and deletes).
struct ErrorBox {
  std::shared_ptr<py::error_already_set> error;
  /// When true (sailsim.run), a KeyboardInterrupt (Ctrl-C) raised in a call or noticed right
  /// after it interrupts the run before that update (sail::requestInterrupt, status
  /// interrupted, a checkpoint written) and is kept in \p signal for the caller to re-raise;
  /// when false (Simulation) it stops the run like any exception of the controller.
  bool signalsInterrupt = false;
  std::shared_ptr<py::error_already_set> signal;
  /// Restores the stored Python exception and throws error_already_set (GIL held).
  [[noreturn]] void rethrow();
};

/// The name of a Python controller's run (summary.json "controller", the folder <out>/<name>):
/// \p name when given (a str of letters, digits, '_', '-', '.', not starting with '.'), else
/// derived from the controller's class: a plain function,
/// lambda or method (a class of the builtins or functools module) gives "python" (as before
/// names existed), an instance of a class of the user's gives the class name in snake_case
/// (`PiLaw` -> "pi_law"). A built-in controller's name (attitude, av1, av2, none) is refused
/// when given, and prefixed with "python_" when derived. ValueError for a bad name.
std::string pythonControllerName(py::handle controller, py::handle name);

/// The initial value of a Python controller's own memory (memory=): None = no memory, an int
/// n = n zeros, else a 1-D sequence of finite numbers. ValueError (naming \p name) otherwise.
Eigen::VectorXd pythonControllerMemory(py::handle memory, const std::string& name);

class PythonMemoryElement;

class PythonController : public sail::ExternalController {
 public:
  /// \p callback(sensors) returns 8 lateral forces z [N] (a sequence or {"z": ...}) or
  /// {"alpha": 8 vane angles [rad]}, and with a declared memory optionally {"memory": ...}.
  /// \p memory: the initial value of the controller's own memory (its size is the memory's
  /// size; empty: none). \p name: the run's name, for messages. The sail's System must not be
  /// realized yet (the memory element is added to its force subsystem).
  PythonController(const sail::FlexibleSail& sail, const sail::ControlModel& model,
                   const Eigen::Vector4d& q_d, double rateHz,
                   const sail::VaneAllocationOptions& allocation, py::object callback,
                   std::shared_ptr<ErrorBox> box, const Eigen::VectorXd& memory, std::string name);
  ~PythonController() override;
  void handleEvent(SimTK::State& s, SimTK::Real accuracy, bool& terminate) const override;

  /// Updates so far and the controller's own memory, read from \p s (Stage::Topology).
  long getNumUpdates(const SimTK::State& s) const;
  Eigen::VectorXd getUserMemory(const SimTK::State& s) const;

 private:
  struct Reply;
  Sensors sense(SimTK::State& s) const;
  Reply call(const Sensors& sn) const;  // takes the GIL
  void checkRate(const SimTK::Vector& memory, double t) const;

  const sail::FlexibleSail& sail_;
  std::shared_ptr<const sail::ControlModel> model_;  // shared with the Sensors it hands out
  Eigen::Vector4d q_d_;
  double rateHz_;
  int userSize_;
  std::string name_;
  mutable VaneCommand command_;  // no memory: the allocator's warm start is the State's angles
  py::object* callback_;         // deleted with the GIL held
  std::shared_ptr<ErrorBox> box_;
  const PythonMemoryElement* memory_ = nullptr;  // owned by the sail's force subsystem
};

}  // namespace sailpy
