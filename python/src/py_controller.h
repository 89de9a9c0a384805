#pragma once
// A controller written in Python: a Simbody PeriodicEventHandler that, at the control rate,
// samples the collocated sensors the built-in laws see (control.h calcMeasurements) and calls a
// Python callable, then hands the lateral forces it returns to the existing allocation (the
// same Allocator and pressure scaling as controllers/src/controller_handler.cpp) or takes the
// vane angles it returns directly. The GIL is taken only inside the callback.
#include "common.h"

#include <Simbody.h>

#include <memory>
#include <optional>

#include "sail/controllers/control.h"
#include "sail/simbody_sail/flexible_sail.h"
#include "sail/controllers/vane_allocation.h"

namespace sailpy {

/// What the Python callable receives (attributes copied into NumPy arrays on access). A
/// Sensors object may be kept by Python beyond its simulation: it owns everything it reads
/// (the lateral model is shared with the controller that made it, so it stays alive as long
/// as either does).
struct Sensors {
  double t = 0;                                      ///< [s]
  sail::Measurements m;                              ///< Ry, Ry_dot, y_dot, v_hub_B
  Eigen::Vector3d v_traj_B = Eigen::Vector3d::Zero();  ///< [m/s] exact trajectory velocity
  Eigen::Vector4d q_IB = Eigen::Vector4d(1, 0, 0, 0);
  Eigen::Vector4d q_d = Eigen::Vector4d(1, 0, 0, 0);
  Eigen::Vector3d w_IB_B = Eigen::Vector3d::Zero();
  Eigen::Vector3d s_B = Eigen::Vector3d::UnitZ();
  Eigen::VectorXd eta, etaDot;
  sail::VaneAngles alpha = sail::VaneAngles::Zero();  ///< [rad] current (held) vane angles
  std::shared_ptr<const sail::ControlModel> model;  ///< R, B_U, boom length (shared)
  long index = 0;  ///< update number, 0 at the first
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
  long calls = 0;
  /// Restores the stored Python exception and throws error_already_set (GIL held).
  [[noreturn]] void rethrow();
};

class PythonController : public SimTK::PeriodicEventHandler {
public:
  /// \p callback(sensors) returns 8 lateral forces z [N] (a sequence or {"z": ...}) or
  /// {"alpha": 8 vane angles [rad]}.
  PythonController(const sail::FlexibleSail& sail, const sail::ControlModel& model,
                   const Eigen::Vector4d& q_d, double rateHz,
                   const sail::VaneAllocationOptions& allocation, py::object callback,
                   std::shared_ptr<ErrorBox> box);
  ~PythonController() override;
  void handleEvent(SimTK::State& s, SimTK::Real accuracy, bool& terminate) const override;


private:
  const sail::FlexibleSail& sail_;
  std::shared_ptr<const sail::ControlModel> model_;  // shared with the Sensors it hands out
  Eigen::Vector4d q_d_;
  double period_;
  mutable VaneCommand command_;
  py::object* callback_;  // deleted with the GIL held
  std::shared_ptr<ErrorBox> box_;
  mutable double lastTime_ = -1;
};



}  // namespace sailpy
