#pragma once
/// \file fem_modal.h
/// Free-free modal analysis of the sail model and its reduction to the ModalModel contract
/// (docs/theory.md section 5: rigid modes about the CM swapped in for the six near-zero ones,
/// elastic modes M-orthonormalised against them; mode selection by count, frequency cut-off
/// or input participation; optional static-correction vectors; all ModalModel datasets).

#include <Eigen/Core>
#include <array>
#include <functional>
#include <string>
#include <vector>

#include "sail/common/choices.h"
#include "sail/fem_export/fem_structure.h"
#include "sail/fem_export/sail_fem.h"
#include "sail/modal_model/modal_model.h"

namespace sail {

/// Rigid-body properties of a structure, computed from its mass matrix and exact rigid modes.
struct RigidBodyProperties {
  double mass = 0;                                    ///< [kg]
  Eigen::Vector3d p_cm_B = Eigen::Vector3d::Zero();   ///< [m] centre of mass
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  ///< [kg m^2] about the CM, B axes
  Eigen::MatrixXd rigid_modes;  ///< (n x 6) exact rigid modes about the CM, M-orthonormal
};

/// Mass, CM, inertia about the CM and the M-orthonormal rigid modes of \p s with mass \p M.
RigidBodyProperties calcRigidBodyProperties(const FeStructure& s, const SparseMatrixd& M);

/// Elastic free-free modes.
struct FreeFreeModes {
  RigidBodyProperties rigid;
  Eigen::VectorXd lambda;     ///< [rad^2/s^2] omega^2 of the elastic modes, ascending
  Eigen::MatrixXd phi;        ///< (n x N) elastic modes, M-orthonormal, M-orthogonal to rigid
  Eigen::VectorXd near_zero;  ///< [rad^2/s^2] the six near-zero eigenvalues the solver found
  double eigen_seconds = 0;   ///< [s] sparse eigen-solve time
  double shift = 0;           ///< [rad^2/s^2] shift used
};

/// Lowest \p num_elastic elastic modes of K phi = omega^2 M phi (free-free). \p shift < 0, or 0
/// for automatic. Throws sail::NumericalError unless exactly six near-zero modes are found
/// (|lambda| <= 1e-6 of the largest computed). \p relaxed_rigid accepts instead six lowest
/// eigenvalues a factor 100 below the seventh: the tension-field K_sigma is no longer in
/// equilibrium with the boom compression, so rigid rotations keep a small energy.
FreeFreeModes calcFreeFreeModes(const FeStructure& s, const SparseMatrixd& K,
                                const SparseMatrixd& M, int num_elastic, double shift = 0,
                                bool relaxed_rigid = false);

/// Rayleigh-Ritz on the span of \p basis: returns M-orthonormal vectors with diagonal
/// projected K, eigenvalues ascending in \p lambda. Drops directions whose M-norm is below
/// \p drop_tol relative to the largest (dependent vectors).
Eigen::MatrixXd rayleighRitz(const SparseMatrixd& K, const SparseMatrixd& M,
                             const Eigen::MatrixXd& basis, Eigen::VectorXd& lambda,
                             double drop_tol = 1e-8);

/// Kinetic-energy fractions of a mode over (membrane, boom in-plane, boom out-of-plane,
/// torsion, boom axial), computed as phi_g . (M phi)_g per DOF group g (hub DOFs count with
/// the boom groups by their direction). Sums to phi^T M phi.
std::array<double, 5> calcEnergyFractions(const SailFem& fem, const SparseMatrixd& M,
                                          const Eigen::VectorXd& phi);
/// Names of the five groups of calcEnergyFractions.
const std::array<std::string, 5>& modeCharacterNames();

/// Kinetic-energy fraction of a boom group above which a mode is called a boom mode.
inline constexpr double kBoomModeFraction = 0.05;

/// Dominant character of a mode from its energy fractions: the largest boom group (in-plane,
/// out-of-plane, torsion, axial) if it holds at least kBoomModeFraction of the kinetic
/// energy, else "membrane" (docs/fem_model.md explains the threshold).
std::string classifyMode(const std::array<double, 5>& fractions);

/// Version of the FEM and modal export as a whole: bump it with any change that alters the
/// exported models, so that caches keyed on it (sail_run's model cache) export again.
inline constexpr int kFemModelVersion = 1;

/// How the retained modes are chosen (docs/theory.md section 5, "Mode density").
enum class ModeSelection {
  Count,          ///< the lowest N elastic modes
  Fmax,           ///< every elastic mode up to fmax
  Participation,  ///< the N modes with the largest input participation ||B_hat_k|| / omega_k^2
};

/// The names of the selections: "count", "fmax", "participation" (fem_export --select).
inline const ChoiceTable<ModeSelection>& modeSelections() {
  static const ChoiceTable<ModeSelection> t{{ModeSelection::Count, "count"},
                                            {ModeSelection::Fmax, "fmax"},
                                            {ModeSelection::Participation, "participation"}};
  return t;
}

/// The finite-element solver of fem_export (--solver): the built-in one (Builtin, "builtin")
/// or CalculiX (Calculix, "calculix"; docs/calculix.md).
enum class FemSolver { Builtin, Calculix };
inline const ChoiceTable<FemSolver>& femSolvers() {
  static const ChoiceTable<FemSolver> t{{FemSolver::Builtin, "builtin"},
                                        {FemSolver::Calculix, "calculix"}};
  return t;
}

/// Options of exportSailModalModel.
struct ExportOptions {
  int modes = 100;  ///< [-] N for Count and Participation
  double fmax = 0;  ///< [Hz] cut-off for Fmax
  ModeSelection selection = ModeSelection::Count;
  bool static_correction = false;  ///< append inertia-relief attachment vectors
  bool tension_field = false;      ///< tension-field K_sigma (also on if the sail file says so)
  int pool = 0;                    ///< candidate modes for Participation (0: max(3 N, N + 60))
  double shift = 0;                ///< [rad^2/s^2] eigen-solve shift (0: automatic)
  bool membrane_one_point_mass = false;  ///< M3D3-like membrane mass (validation only)
  std::string source_file;               ///< for provenance
  std::string command_line;              ///< for provenance
};

/// What the export measured, for the console and the tests.
struct ExportReport {
  int dofs = 0;
  int nodes = 0;
  double assembly_seconds = 0;    ///< [s] mesh, pre-stress and K, M assembly
  double eigen_seconds = 0;       ///< [s] sparse eigen-solve(s)
  double total_seconds = 0;       ///< [s]
  double max_rigid_residual = 0;  ///< max_k ||K r_k|| / (||K||_1 ||r_k||) over rigid modes
  Eigen::VectorXd near_zero;      ///< [rad^2/s^2] the six near-zero eigenvalues
  double shift = 0;               ///< [rad^2/s^2] eigen-solve shift used (automatic or given)
  std::vector<std::array<double, 5>> energy_fractions;  ///< per retained mode
  std::vector<bool> is_static_correction;               ///< per retained mode
  std::array<std::vector<int>, 4> vane_top_modes;       ///< per vane, 0-based, strongest first
  std::array<std::vector<double>, 4> vane_top_scores;   ///< ||B_hat_k,vane|| / omega_k^2 [m/N]
};

/// Everything the export produced.
struct SailModalExport {
  ModalModelData data;  ///< validated by ModalModel::fromData before return
  ExportReport report;
  SparseMatrixd K;  ///< full stiffness used
  SparseMatrixd M;  ///< full mass used
};

/// Builds K and M of \p fem, solves the free-free modes, selects them and fills every
/// dataset of the ModalModel contract. \p log receives progress lines (may be empty).
SailModalExport exportSailModalModel(const SailFem& fem, const ExportOptions& options,
                                     const std::function<void(const std::string&)>& log = {});

/// Canonical YAML text of a sail description (used when it came from defaults).
std::string toYaml(const SailDescription& sail);

}  // namespace sail
