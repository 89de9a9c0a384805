#pragma once
/// \file vtk_export.h
/// The sail as VTK XML files for ParaView (docs/render.md, "ParaView"): a run as a collection
/// (.pvd) of unstructured grids (.vtu), one per saved state, or one mode shape as a .vtu.
///
/// \par What a .vtu piece holds (all in the body frame B, SI units, Float64, inline base64 of zlib)
/// - Points: the model's nodes (undeformed, [m]), then three points per vane (the vane as the
///   plugin draws it at the frame's angles, calcVaneTriangle_B, at the undeformed boom tip).
/// - Cells: the membrane triangles (VTK_TRIANGLE), the boom elements (VTK_LINE), the four vanes
///   (VTK_TRIANGLE), in that order.
/// - Point data `displacement` [m] = Phi eta (true size: ParaView's Warp By Vector draws it,
///   scaled by the field `exaggeration` to match the run's PNG frames) and `velocity` [m/s] =
///   Phi eta_dot (elastic, relative to B); the vane points carry their boom tip's values.
/// - Cell data `srp_pressure` [Pa]: the normal pressure -t.n of the SRP traction t the simulation
///   applies (membranes: the paper's linear model t = -P (s.n) n with the undeformed normal, so
///   one value for all membranes per frame; vanes: the ideal reflector -2 P (s.n)|s.n| n at
///   their angles; booms 0), `srp_traction` [Pa] the traction vector t in B, and `part` (0
///   membrane, 1 boom, 2 vane).
/// - Field data: `time` [s], `quaternion_IB` (w, x, y, z), `cm_position_I` [m], `vane_angles`
///   [rad] (a1_v1, a2_v1, ..., a2_v4), `exaggeration` [-]; for a mode `mode` and `frequency_hz`.

#include <string>
#include <vector>

#include "sail/geometry/optics.h"
#include "sail/modal_model/modal_model.h"
#include "sail/render/state_history.h"

namespace sail {

struct VtkOptions {
  double exaggeration = 1;  ///< [-] > 0, recorded (field `exaggeration`) for Warp By Vector
  SolarPressure sun;        ///< Sun direction in Ground and pressure of the SRP cell data
};

/// Writes \p frames (states of a sail of \p model with \p modes modes) as `outDir/name.pvd`
/// and its pieces `outDir/name/name_NNNNNN.vtu` (NNNNNN = 0, 1, ...; timestep = simulation
/// time). The pieces are written into a temporary folder published whole, then the .pvd
/// (atomically): a failed export leaves an earlier one as it was. Returns the .pvd's path.
/// sail::InputError for bad input (no mesh, sizes, name), sail::IoError naming a file.
std::string writeSailVtkSeries(const ModalModel& model, int modes,
                               const std::vector<StateRecord>& frames, const VtkOptions& options,
                               const std::string& outDir, const std::string& name);

/// Writes elastic mode \p mode (1 = lowest) of \p model with eta = 1 (velocity zero, no SRP
/// data) as `outDir/name.vtu`, atomically. Returns its path.
std::string writeModeVtk(const ModalModel& model, int mode, const VtkOptions& options,
                         const std::string& outDir, const std::string& name);

}  // namespace sail
