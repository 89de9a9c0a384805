#pragma once
/// \file sail_view.h
/// Rendering the flexible sail (docs/theory.md section 8): a FlexibleSail system rebuilt from a
/// model for rendering saved states (StateRecord of state_history.h) or mode shapes, its
/// default camera, caption (time, Euler angles, controller, exaggeration) and legend
/// (out-of-plane displacement, the plugin's colour map).

#include <Simbody.h>

#include <memory>
#include <string>

#include "sail/camera.h"
#include "sail/flexible_sail.h"
#include "sail/modal_model.h"
#include "sail/overlay.h"
#include "sail/state_history.h"

namespace sail {

/// The state of \p sail in \p s (Stage::Velocity for u) as a history row.
StateRecord captureStateRecord(const FlexibleSail& sail, const SimTK::State& s);
/// Puts \p record into \p s (Q, U, eta, eta_dot, vane angles, time). Throws
/// std::invalid_argument if its mode count is not the sail's.
void applyStateRecord(const FlexibleSail& sail, const StateRecord& record, SimTK::State& s);

/// Appends the sail's state to a states.h5 at a fixed interval of simulation time during a
/// run (add with system.addEventReporter(new StateHistoryReporter(...)); the system owns it).
/// The writer is owned by the reporter; call getWriter().close() at the end of the run to
/// see write errors (the destructor closes it too, silently).
class StateHistoryReporter : public SimTK::PeriodicEventReporter {
 public:
  /// \p interval [s] > 0. Creates \p path (see StateHistoryWriter); info.modes must be the
  /// sail's mode count.
  StateHistoryReporter(const FlexibleSail& sail, SimTK::Real interval, const std::string& path,
                       const StateHistoryInfo& info, int rowsPerFlush = 16);
  void handleEvent(const SimTK::State& state) const override;
  StateHistoryWriter& getWriter() const { return *writer_; }

 private:
  const FlexibleSail& sail_;
  // handleEvent is const in Simbody's interface; the file is output, not simulation state.
  std::unique_ptr<StateHistoryWriter> writer_;
};

/// Side of the square sail [m]: sqrt(2) * boom length, else the mesh's largest extent.
double calcSailSide(const ModalModel& model);
/// Largest nodal displacement norm [m] of \p eta over the mesh (0 without a mesh).
double calcMaxNodalDisplacement(const ModalModel& model, const Eigen::VectorXd& eta);

/// One free body carrying a FlexibleSail (Sun along +z of Ground), for rendering only: no
/// controller, nothing integrated.
class SailView {
 public:
  /// \p numModes as FlexibleSailOptions::numModes (-1: all). \p exaggeration [-] > 0
  /// multiplies the elastic displacements drawn.
  SailView(const ModalModel& model, int numModes, double exaggeration);
  ~SailView();
  SailView(const SailView&) = delete;
  SailView& operator=(const SailView&) = delete;

  SimTK::MultibodySystem& updSystem();
  const FlexibleSail& getSail() const;
  SimTK::State& updState();
  /// Sets the state from \p record and realizes it to Velocity.
  void setRecord(const StateRecord& record);
  double getExaggeration() const { return exaggeration_; }

  /// The default oblique camera on the sail (Camera::makeSailView) in \p mode.
  Camera makeCamera(Camera::Mode mode, int width, int height) const;
  /// Caption: time, body-fixed XYZ Euler angles [deg], controller (if not empty), the
  /// exaggeration factor; legend: out-of-plane elastic displacement [m] over the range the
  /// decorations use (none when the sail is flat).
  Overlay makeOverlay(const std::string& controller, const std::string& scenario = "") const;

 private:
  struct Parts;
  std::unique_ptr<Parts> parts_;
  double exaggeration_;
};

}  // namespace sail
