#pragma once
/// \file modal_model.h
/// The reduced modal model of a flexible square sail: the one data contract between the
/// offline FEM tool (fem_export) and the Simbody plugin (simbody_sail).
///
/// \par Theory
/// The free-free linear model M q'' + K q = Q + B z (paper Eq. 6) is reduced with the
/// unconstrained (mean-axis) modes S (Eq. 11-16): rigid translation U and rotation Theta of the
/// body frame B (origin at the centre of mass of the undeformed sail) and N elastic modal
/// coordinates eta with eta'' + 2 zeta omega eta' + omega^2 eta = Q_hat t + B_hat f (Eq. 15).
/// See docs/theory.md section 5 and docs/modal_model.md for the file schema.
///
/// All quantities are SI and expressed in B unless stated. Vane forces are ordered
/// (f1, f2, f3) per vane i = 1..4 in boom-tip frame K_i components (K_i x = outward along boom
/// i, K_i z = B z, K_i y = z x x), 12 columns in all.

#include <Eigen/Core>
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sail/common/errors.h"
#include "sail/geometry/constants.h"
#include "sail/geometry/lateral.h"

namespace sail {

/// Schema version written to and required from model files.
inline constexpr int kModalModelSchemaVersion = 1;

// kNumVanes, kNumVaneForces, kNumLateral, kLateralColumns (sail/geometry/constants.h) and
// Matrix3x12, Matrix3x8, selectLateralColumns, calcR (sail/geometry/lateral.h) come from the
// geometry core.

using Matrix4x3 = Eigen::Matrix<double, kNumVanes, 3, Eigen::RowMajor>;
using IndexMatrixX3 = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;
using IndexMatrixX2 = Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor>;

/// Where the file came from.
struct Provenance {
  std::string software;     ///< e.g. "sailsim fem_export 0.1.0"
  std::string created_utc;  ///< ISO 8601 time of export
  std::string source_file;  ///< sail description file name (as given)
  std::string options;      ///< exporter options, one line (modes, selection, ...)
};

/// The mesh-convergence verdict of each mode (fem_export --convergence --out; the optional group
/// `/convergence` of the file, docs/modal_model.md): the model's modes were compared with the
/// same sail on finer meshes, and each was judged converged or not. Per-mode vectors have N
/// entries (the model's modes, in order); L is the number of mesh levels (2 or 3), the model's
/// own mesh first. NaN in a per-mode value means "not measurable" (the mode had no partner on a
/// finer mesh, or no order could be observed).
struct ModeConvergence {
  std::string family;  ///< "straight" (membrane.divisions) or "scalloped" (element size)
  Eigen::VectorXd mesh_parameter;      ///< (L) divisions (straight) or element size [m] (scalloped)
  std::string criterion;               ///< the rule that decided `converged`, in words
  Eigen::VectorXi converged;           ///< (N) 1: converged, 0: not
  Eigen::VectorXd relative_change;     ///< (N) (f_L - f_{L-1}) / f_{L-1}, the last two levels
  Eigen::VectorXd extrapolated_error;  ///< (N) |f_L - f_extrapolated| / f_extrapolated (Richardson)
  Eigen::VectorXd observed_order;      ///< (N) order p fitted from three levels (NaN with two)
  Eigen::VectorXd subspace_mac;        ///< (N) of the mode's cluster against the finest mesh
  Eigen::MatrixXd frequency;           ///< [Hz] (N x L) the paired frequency on each level

  int levels() const { return static_cast<int>(mesh_parameter.size()); }
  /// The first \p n modes only (per-mode rows; the levels stay).
  ModeConvergence truncated(int n) const;
};

/// Plain data of a modal model. Build one, then hand it to ModalModel::fromData(), which
/// validates it; code that runs simulations only ever sees the immutable ModalModel.
struct ModalModelData {
  // --- rigid body ----------------------------------------------------------------------
  double mass = 0;                                    ///< [kg] total mass m
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  ///< [kg m^2] J about the CM, B axes

  // --- elastic modes (N of them) -------------------------------------------------------
  Eigen::VectorXd omega;                    ///< [rad/s] (N) natural frequencies, ascending, > 0
  Eigen::VectorXd zeta;                     ///< [-] (N) modal damping ratios (zeros: undamped)
  std::vector<std::string> mode_character;  ///< (N) e.g. "boom out-of-plane", "membrane",
                                            ///< "torsion", "static correction"

  // --- vane inputs (Eq. 9, 16) ---------------------------------------------------------
  Matrix3x12 B_U = Matrix3x12::Zero();      ///< [-] net force in B per unit vane force
  Matrix3x12 B_Theta = Matrix3x12::Zero();  ///< [m] torque about CM in B per unit vane force
  Eigen::MatrixXd B_hat;                    ///< [kg^-1/2] (N x 12) modal participation
  std::array<int, kNumLateral> lateral_columns = kLateralColumns;  ///< 0-based
  Matrix3x8 R = Matrix3x8::Zero();  ///< [1/m] (B_Theta_l B_Theta_l^T)^-1 B_Theta_l, Eq. 19

  // --- SRP on the membranes for unit traction along B axes ------------------------------
  Eigen::MatrixXd Q_hat;  ///< [m^2 kg^-1/2] (N x 3) modal load per Pa
  double area = 0;        ///< [m^2] total membrane area
  Eigen::Vector3d area_first_moment = Eigen::Vector3d::Zero();  ///< [m^3] integral of p_B dA

  // --- output rows ---------------------------------------------------------------------
  // Modal coordinates eta are in [kg^1/2 m] (mass-normalised modes, phi^T M phi = 1), so a
  // translation per unit eta is in [kg^-1/2] and a rotation per unit eta in [rad m^-1 kg^-1/2].
  Eigen::MatrixXd S_U;       ///< [kg^-1/2] (3 x N) hub translation per mode
  Eigen::MatrixXd S_Theta;   ///< [rad m^-1 kg^-1/2] (3 x N) hub rotation per mode
  Eigen::MatrixXd S_b1_tip;  ///< [kg^-1/2] (3 x N) boom-1 tip elastic translation
  Eigen::MatrixXd S_s1;      ///< [kg^-1/2] (3 x N) s1 elastic translation

  // --- geometry (undeformed, in B) -----------------------------------------------------
  Matrix4x3 p_tip_B = Matrix4x3::Zero();  ///< [m] boom tip (vane) positions, row i = vane i+1
  Eigen::Vector3d p_s1_B = Eigen::Vector3d::Zero();  ///< [m] point s1
  double boom_length = 0;                            ///< [m] L_b
  double vane_area = 0;                              ///< [m^2] A_v of one vane

  // --- mesh, for output and rendering ---------------------------------------------------
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> nodes;  ///< [m] (nodes x 3)
  Eigen::MatrixXd Phi_nodes;          ///< [kg^-1/2] (3*nodes x N); row 3*i+k = node i, axis k
                                      ///< (the file's (nodes x 3 x N) array in C order)
  IndexMatrixX3 triangles;            ///< (T x 3) 0-based node indices of membrane triangles
  Eigen::VectorXi triangle_quadrant;  ///< (T) quadrant 1..4 of each triangle
  IndexMatrixX2 boom_segments;        ///< (S x 2) 0-based node indices of boom elements

  // --- provenance ----------------------------------------------------------------------
  std::string sail_parameters;  ///< the sail description used (YAML text, as read)
  /// The complete resolved sail description (every key, defaults included, YAML), so a model
  /// always says what it is even when its file left keys out. Empty in files written before
  /// it existed.
  std::string sail_resolved;
  Provenance provenance;

  // --- optional: mesh-convergence verdict (fem_export --convergence --out) --------------
  std::optional<ModeConvergence> convergence;  ///< absent in files written without it
};

/// Immutable, validated modal model. Cheap to copy (shared data).
class ModalModel {
 public:
  /// Validates \p data (see validateModalModel) and takes it. An empty zeta becomes zeros
  /// (undamped) and an empty mode_character becomes "unknown" for every mode. Throws
  /// sail::InputError naming \p source and the offending dataset.
  static ModalModel fromData(ModalModelData data, const std::string& source = "<memory>");

  const ModalModelData& data() const { return *data_; }
  const ModalModelData* operator->() const { return data_.get(); }

  /// Number of elastic modes N.
  int numModes() const { return static_cast<int>(data_->omega.size()); }
  /// Number of mesh nodes.
  int numNodes() const { return static_cast<int>(data_->nodes.rows()); }

  /// The first \p n modes only (0 <= n <= numModes(); 0: rigid body only); everything else
  /// unchanged.
  ModalModel truncated(int n) const;

  /// B_hat restricted to the 8 lateral columns (N x 8), the paper's B_u-hat.
  Eigen::MatrixXd lateralBhat() const;
  /// B_U, B_Theta restricted to the 8 lateral columns (3 x 8).
  Matrix3x8 lateralBU() const;
  Matrix3x8 lateralBTheta() const;

  /// Where it came from ("<memory>" or the file name).
  const std::string& source() const { return source_; }

 private:
  ModalModel(std::shared_ptr<const ModalModelData> d, std::string source)
      : data_(std::move(d)), source_(std::move(source)) {}
  std::shared_ptr<const ModalModelData> data_;
  std::string source_;
};

/// Checks every invariant of the contract (shapes against N and the node count, finite
/// values, mass > 0, inertia symmetric (relative 1e-9) positive definite, omega > 0 and
/// non-decreasing, zeta >= 0, index ranges, boom_length, vane_area, area > 0, R equal to
/// calcR(lateral B_Theta) to 1e-9 relative); the full list is in docs/modal_model.md. An empty
/// zeta or mode_character is accepted (fromData fills them). Throws sail::InputError
/// "<source>: dataset '<name>': <what>, got <value>, expected <range>".
void validateModalModel(const ModalModelData& data, const std::string& source);

/// Writes \p model to an HDF5 file (schema in docs/modal_model.md). The file is built in
/// memory, written to a temporary name beside \p path, flushed and renamed, so no reader ever
/// sees a partial file. Throws sail::IoError (a std::runtime_error) naming \p path and the
/// reason (e.g. "No space left on device"); then neither \p path nor a temporary is changed.
void writeModalModel(const ModalModel& model, const std::string& path);

/// Reads and validates a model file. Throws sail::IoError (a std::runtime_error) for I/O
/// problems (missing, empty, not HDF5, corrupt) and sail::InputError (a std::invalid_argument)
/// for content problems, always naming the file and, for content, the dataset.
ModalModel readModalModel(const std::string& path);

/// readModalModel on the bytes of a model file held in memory (HDF5's core driver); \p name
/// stands for the file in messages. Same checks and exceptions.
ModalModel readModalModelFromMemory(const std::string& bytes, const std::string& name);

}  // namespace sail
