#pragma once
/// \file sail_view.h
/// Rendering the flexible sail (docs/theory.md section 8): a FlexibleSail system rebuilt from a
/// model for rendering saved states (StateRecord of state_history.h) or mode shapes, its
/// default camera, caption (time, Euler angles, controller, exaggeration) and legend
/// (out-of-plane displacement, the plugin's colour map).

#include <Simbody.h>

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sail/modal_model/modal_model.h"
#include "sail/render/camera.h"
#include "sail/render/overlay.h"
#include "sail/render/renderer.h"
#include "sail/render/state_history.h"
#include "sail/simbody_sail/flexible_sail.h"

namespace sail {

/// The state of \p sail in \p s (Stage::Velocity for u) as a history row.
StateRecord captureStateRecord(const FlexibleSail& sail, const SimTK::State& s);
/// Puts \p record into \p s (Q, U, eta, eta_dot, vane angles, time). Throws
/// sail::InputError if its mode count is not the sail's.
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

/// The deformation of a whole run, over every saved state (not only the frames drawn), so that
/// every output of one run (PNG frames at any --every, glTF, VTK) shares one scale.
struct RunDeformation {
  double maxDisplacement = 0;  ///< [m] largest nodal displacement norm |Phi eta| over the run
  double wMin = 0, wMax = 0;   ///< [m] smallest and largest out-of-plane (B z) nodal w
};
/// calcRunDeformation over the rows of \p eta (T x N, N <= the model's modes) [m].
RunDeformation calcRunDeformation(
    const ModalModel& model,
    const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>& eta);
/// The run's default exaggeration: its largest nodal displacement drawn as 3 % of the sail side
/// (1 for a run that never deforms).
double calcRunExaggeration(const ModalModel& model, const RunDeformation& deformation);

/// Vane \p vane (0..3) as the plugin draws it (FlexibleSail decorations): a right isosceles
/// triangle of the model's vane area, right angle at the undeformed boom tip p_tip_B, legs at
/// +-45 deg from the vane x axis, orientation R_BV = R_BK R1(alpha1) R2(alpha2); vertices in B [m].
std::array<Eigen::Vector3d, 3> calcVaneTriangle_B(const ModalModel& model, int vane, double alpha1,
                                                  double alpha2);
/// The mesh node at the tip of boom \p vane (0..3) (the one the plugin moves the vane with), or
/// -1 when the model has none there.
int findTipNode(const ModalModel& model, int vane);

/// How the membranes are coloured by out-of-plane elastic displacement w.
enum class MembraneColoring {
  Smooth,  ///< per-vertex continuous viridis (calcSmoothColor), interpolated across triangles
  Bands    ///< the plugin's 12 flat bands (one DecorativeMesh per band)
};
/// "smooth" or "bands" -> MembraneColoring; sail::InputError naming the value otherwise (with
/// "did you mean" for a near miss).
MembraneColoring parseMembraneColoring(const std::string& name);

/// True for the plugin's banded membrane meshes of \p sail (DecorativeMesh on the sail body
/// with index on body in [0, kDisplacementColorBands), as FlexibleSail draws them): the
/// RenderOptions::skipGeometry that makeSmoothMembrane replaces.
bool isBandedMembraneMesh(const FlexibleSail& sail, const SimTK::DecorativeGeometry& g);
/// The membranes of \p sail for \p s (Stage::Position) as one per-vertex coloured mesh in
/// Ground: nodes + decorationScale * Phi eta placed by the body transform, each vertex
/// coloured calcSmoothColor(w) over calcOutOfPlaneRange (the same drawn positions as the
/// plugin's bands), or over \p range [m] if given (e.g. one range for several sails). Empty
/// for a model without mesh.
ColoredMesh makeSmoothMembrane(const FlexibleSail& sail, const SimTK::State& s,
                               const std::optional<Eigen::Vector2d>& range = std::nullopt);
/// The legend of the membrane colours (none for a flat sail): w elastic [m], smooth or banded.
std::optional<Legend> makeDisplacementLegend(const FlexibleSail& sail, const SimTK::State& s,
                                             MembraneColoring coloring);
/// Inertial axes X (red), Y (green), Z (blue) and the Sun direction (yellow) for the gizmo.
std::vector<TriadAxis> makeInertialTriad(const FlexibleSail& sail, const SimTK::State& s);
/// Render options for a sail frame: \p base with skipGeometry dropping the banded membranes
/// when \p coloring is Smooth.
RenderOptions makeSailRenderOptions(const FlexibleSail& sail, MembraneColoring coloring,
                                    RenderOptions base = {});
/// The extra meshes of a sail frame (the smooth membrane, or nothing for bands).
std::vector<ColoredMesh> makeSailExtras(const FlexibleSail& sail, const SimTK::State& s,
                                        MembraneColoring coloring,
                                        const std::optional<Eigen::Vector2d>& range = std::nullopt);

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
  /// decorations use (none when the sail is flat), in the view's colouring; the inertial
  /// triad with the Sun.
  Overlay makeOverlay(const std::string& controller, const std::string& scenario = "") const;

  /// One colour range [m] of the out-of-plane elastic displacement for every frame (e.g. of a
  /// whole run, calcRunColorRange), used by render() and the legend of makeOverlay() with the
  /// Smooth colouring; std::nullopt (the default): each frame's own range. The Bands colouring
  /// is the plugin's decoration and keeps each frame's range.
  void setColorRange(const std::optional<Eigen::Vector2d>& range) { colorRange_ = range; }
  /// Membrane colouring of render() and the legend (default Smooth).
  void setColoring(MembraneColoring coloring) { coloring_ = coloring; }
  MembraneColoring getColoring() const { return coloring_; }
  /// Renders the current state with \p renderer (made with makeSailRenderOptions for this
  /// view's colouring), adding the smooth membrane when the colouring is Smooth.
  Image render(Renderer& renderer, const Camera& camera, const Overlay& overlay);

 private:
  struct Parts;
  std::unique_ptr<Parts> parts_;
  double exaggeration_;
  MembraneColoring coloring_ = MembraneColoring::Smooth;
  std::optional<Eigen::Vector2d> colorRange_;
};

/// The symmetric colour range (-m, m) [m], m = the largest |out-of-plane elastic displacement|
/// of any node in the rows 0, every, 2 every, ... of \p history (its first \p modes modes);
/// (-1e-12, 1e-12) for a run that stays flat.
Eigen::Vector2d calcRunColorRange(const ModalModel& model, int modes, const StateHistory& history,
                                  int every = 1);

}  // namespace sail
