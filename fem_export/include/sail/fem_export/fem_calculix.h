#pragma once
/// \file fem_calculix.h
/// CalculiX (ccx 2.20) as a second finite-element solver (docs/calculix.md):
/// - writeCalculixDeck: the built-in sail description as a ccx input deck (B32R booms,
///   M3D3 membranes at an equivalent thickness, hub and vane point masses, the two-step
///   pre-stress: a linear *STATIC step, then *STEP, PERTURBATION + *FREQUENCY). Straight
///   sails: self-equilibrated corner loads in the static step. Scalloped sails: the imposed
///   pre-stress as initial stresses (membranes, booms) and preloaded SPRINGA cords, which the
///   static step leaves unchanged;
/// - importCalculix: runs ccx on a deck in a private scratch folder (or reads the .dat/.frd of
///   a run already made) and fills the ModalModel contract, in SI.

#include <Eigen/Core>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "sail/common/choices.h"
#include "sail/fem_export/sail_fem.h"
#include "sail/modal_model/modal_model.h"

namespace sail {

/// Options of writeCalculixDeck.
struct CalculixDeckOptions {
  double time_unit = 100.0;         ///< [s] deck time unit (E, loads x time_unit^2)
  double membrane_thickness = 0.1;  ///< [m] equivalent thickness t' (E t and rho t kept)
  int frequencies = 106;            ///< [-] eigenvalues requested (elastic + 6 rigid)
  /// [-] stiffness of the axial corner springs along each corner force, as a fraction of the
  /// membrane's E t [N/m]; they take about this fraction of the corner force (pre-stress error)
  /// and keep the membrane's in-plane stiffening of the booms (docs/calculix.md).
  double corner_spring = 1e-4;
};

/// The deck text for \p fem (node numbering: the FeStructure's nodes are 1..n in order, then
/// the membrane corner nodes, boom mid-side nodes and hub spoke nodes). Throws InputError for
/// what the deck cannot represent (vane inertia, hub inertia violating the triangle
/// inequality, edge cords of a straight sail) and NumericalError for a scalloped sail whose
/// imposed pre-stress is out of equilibrium.
std::string writeCalculixDeck(const SailFem& fem, const CalculixDeckOptions& options);

/// Where importCalculix takes the mass, centre of mass and inertia from: ccx's mass matrix
/// through the participation factors of the 6 rigid modes (Matrix), the integrals over the
/// deck's elements (Elements), or Matrix when the .dat has them, else Elements (Auto).
enum class MassSource { Auto, Matrix, Elements };
/// The names "auto", "matrix", "elements" (fem_import --mass-source).
inline const ChoiceTable<MassSource>& massSources() {
  static const ChoiceTable<MassSource> t{{MassSource::Auto, "auto"},
                                         {MassSource::Matrix, "matrix"},
                                         {MassSource::Elements, "elements"}};
  return t;
}

/// Options of importCalculix.
struct CalculixImportOptions {
  double time_unit = 1.0;             ///< [s] the deck's time unit (frequencies / time_unit)
  double thickness_scale = 1.0;       ///< [-] t'/t of the deck's membranes (recorded only)
  double vane_area = kPaperVaneArea;  ///< [m^2] A_v written to the model
  int modes = 0;                      ///< elastic modes kept (0: all that ccx computed)
  double rigid_tol = 1e-3;  ///< the r <= 6 lowest |lambda| are rigid if <= rigid_tol x the next
  MassSource mass_source = MassSource::Auto;  ///< massSources() names
  std::string ccx = "ccx";                    ///< executable
  /// [s] wall-time limit of the ccx run: past it ccx is stopped and the import fails, naming
  /// the limit (a deck that makes ccx spin must not hang the caller).
  double ccx_time_limit = 3600;
  /// Parent of the private run folder ("": the working directory when keep_scratch, else
  /// TMPDIR or /tmp); created if missing, an IoError if it cannot be written.
  std::string scratch_parent;
  bool keep_scratch = false;  ///< keep the run folder
  std::string results_base;   ///< read BASE.dat / BASE.frd of an existing run instead of running
  std::vector<std::string> membrane_sets;  ///< element sets loaded by SRP (empty: all membranes)
  std::string sail_parameters;             ///< text for the model ("": the deck text)
  std::string software = "sailsim fem_import";
  std::string command_line;
};

/// What the import measured.
struct CalculixImportReport {
  int deck_nodes = 0, deck_elements = 0;
  int computed_modes = 0;         ///< eigenvalues ccx returned
  int rigid_modes = 0;            ///< of them near zero
  Eigen::VectorXd rigid_lambda;   ///< [rad^2/s^2] SI
  double max_rigid_coupling = 0;  ///< max over elastic k, rigid j of |phi_k^T M r_j| / |r_j|_M
  std::string mass_source;        ///< what mass/inertia came from
  double mass_matrix = 0;         ///< [kg] from ccx's mass matrix (rigid participation)
  Eigen::Matrix3d inertia_matrix = Eigen::Matrix3d::Zero();  ///< [kg m^2] about the CM
  double mass_elements = 0;  ///< [kg] from element masses (exact integrals + mass_ccx_other)
  /// [kg] of that, ccx's EMAS of the elements the importer does not integrate (solids,
  /// composite shells, other beam sections, ...), and their types.
  double mass_ccx_other = 0;
  std::string ccx_mass_types;
  Eigen::Matrix3d inertia_elements = Eigen::Matrix3d::Zero();
  /// The pre-stress step of a deck with *INITIAL CONDITIONS, TYPE=STRESS (docs/calculix.md):
  /// the integration points whose static-step stress (*EL PRINT S) was compared with the
  /// initial one, and the largest change |S - S0| / |S0| among them (Frobenius norms; ccx
  /// prints 7 digits, so ~1e-6 is "unchanged").
  int prestress_points = 0;
  double prestress_change = 0;
  /// [m] largest displacement of the static step's *NODE PRINT U (-1: none printed).
  double static_max_displacement = -1;
  double ccx_seconds = 0;  ///< [s] wall time of the ccx run
  std::string run_dir;     ///< scratch folder (empty if removed)
  std::vector<std::string> warnings;
};

struct CalculixImport {
  ModalModelData data;  ///< validated
  CalculixImportReport report;
};

/// The parent of importCalculix's private run folders: \p given, else the working directory
/// when the folder is kept (\p keep), else $TMPDIR or /tmp. Created if missing; an IoError
/// naming the folder and the reason if it cannot be created or written.
std::string calculixScratchParent(const std::string& given, bool keep);

/// Runs ccx on \p deck_path (unless options.results_base is set) and imports the results.
/// Errors (sail::InputError for the deck, sail::IoError for ccx and files) name
/// the file and line, the missing set or the step.
CalculixImport importCalculix(const std::string& deck_path, const CalculixImportOptions& options,
                              const std::function<void(const std::string&)>& log = {});

/// Writes the deck of \p fem, runs ccx and imports it with the matching scale factors.
CalculixImport exportSailWithCalculix(const SailFem& fem, int modes,
                                      const CalculixDeckOptions& deck_options,
                                      CalculixImportOptions import_options,
                                      const std::function<void(const std::string&)>& log = {});

}  // namespace sail
