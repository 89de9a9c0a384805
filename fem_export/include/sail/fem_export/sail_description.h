#pragma once
/// \file sail_description.h
/// The sail description file (YAML) of fem_export: geometry, materials, sections, mesh,
/// pre-tension target, lumped masses, vane size. Schema and defaults: docs/theory.md section 4
/// (the defaults are the paper's 150 m sail, section 8.1); see docs/fem_model.md.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "sail/common/choices.h"
#include "sail/geometry/constants.h"

namespace sail {

/// Boom: thin-walled tube modelled as a 3-D Euler-Bernoulli beam (docs/theory.md section 5).
struct BoomDescription {
  int elements = 30;                  ///< [-] beam elements per boom (>= 1)
  double area = 1.08e-5;              ///< [m^2] cross-section area A
  double second_moment = 2.83e-7;     ///< [m^4] second moment of area I (both bending axes)
  double torsion_constant = 5.66e-7;  ///< [m^4] torsion constant J (thin tube: 2 I)
  double youngs_modulus = 124e9;      ///< [Pa] E
  double poisson_ratio = 0.30;        ///< [-] nu, 0 < nu < 0.5
  double density = 1908.0;            ///< [kg/m^3] rho
};

/// Shape of the membrane quadrants' edges (docs/fem_model.md, "Two sail families").
enum class MembraneEdges {
  Straight,   ///< the paper's family: straight free edges, structured mesh, corner-force pre-stress
  Scalloped,  ///< circular-arc edges with edge cords, gmsh mesh, uniform imposed pre-stress
};

/// The names "straight", "scalloped" (key membrane.edges).
const ChoiceTable<MembraneEdges>& membraneEdgesNames();
/// "straight" or "scalloped".
const char* toString(MembraneEdges e);

/// Which membrane edges carry edge cords (key edge_cord.edges): the tip-to-tip edge of each
/// quadrant (Outer, "outer"), or also the two quadrant edges beside the booms (All, "all"; not
/// joined to the booms).
enum class CordEdges { Outer, All };
const ChoiceTable<CordEdges>& cordEdgesNames();

/// How an edge cord is held (key edge_cord.attachment). Bonded ("bonded"): sewn to every edge
/// node, so it stretches with the membrane edge and shares the corner loads (its tension varies
/// along it; T is its mean). Sliding ("sliding"): runs in a sleeve and is tensioned by a
/// constant-force spring at a corner, so it has tension T everywhere, no axial stiffness, and
/// pulls the edge only sideways (out of plane and in-plane normal).
enum class CordAttachment { Bonded, Sliding };
const ChoiceTable<CordAttachment>& cordAttachmentNames();

/// Membrane quadrants: constant-strain triangles (docs/theory.md section 5).
struct MembraneDescription {
  MembraneEdges edges = MembraneEdges::Straight;  ///< key membrane.edges
  int divisions = 30;              ///< [-] mesh divisions per quadrant leg (>= 1; straight only)
  double element_size = 4.0;       ///< [m] target triangle size h of the gmsh mesh (scalloped only)
  double thickness = 2.5e-6;       ///< [m] t
  double youngs_modulus = 2.48e9;  ///< [Pa] E
  double poisson_ratio = 0.34;     ///< [-] nu, 0 < nu < 0.5
  double density = 1572.0;         ///< [kg/m^3] rho
};

/// Edge cords (docs/fem_validation.md, "Edge cords"): pre-tensioned cables sewn along the free
/// edges of each membrane quadrant and anchored at its corners (boom tips, hub), modelled as
/// truss elements on the membrane edge nodes (axial stiffness E A / L, geometric stiffness of
/// the cord tension, consistent mass). The booms carry the cord tension into the hub. Off by
/// default; when off, nothing of the model changes and the resolved description omits the
/// section (so existing model files and cache keys stay as they were).
struct EdgeCordDescription {
  bool enabled = false;                                ///< add the cords
  CordEdges edges = CordEdges::Outer;                  ///< key edge_cord.edges
  CordAttachment attachment = CordAttachment::Bonded;  ///< key edge_cord.attachment
  double tension = 0.5;          ///< [N] cord tension T (bonded: mean tension in the pre-stress)
  double area = 7.854e-7;        ///< [m^2] cord cross-section (1 mm diameter)
  double youngs_modulus = 65e9;  ///< [Pa] E (liquid-crystal polymer fibre such as Vectran)
  double density = 1400.0;       ///< [kg/m^3] rho
  bool allEdges() const { return edges == CordEdges::All; }
  bool sliding() const { return attachment == CordAttachment::Sliding; }
};

/// Scalloped edges (section `scallop`, with membrane.edges: scalloped; docs/fem_model.md): each
/// edge of a quadrant is a circular arc through its two corners, sagging into the membrane by
/// sag_ratio x chord, and carries an edge cord. Under a uniform isotropic membrane stress sigma
/// a cord of radius R has tension T = sigma t R (exact equilibrium); the corners take the two
/// cord tensions that meet there, and the booms carry them.
struct ScallopDescription {
  double boom_sag_ratio = 0.03;   ///< [-] sag / chord of the two edges beside the booms
  double outer_sag_ratio = 0.05;  ///< [-] sag / chord of the outer (tip-to-tip) edge
  double stress = 1000.0;         ///< [Pa] uniform membrane stress sigma (unless cord_tension)
  double cord_tension = 0.0;      ///< [N] if > 0: the outer cords' tension, sigma = T / (t R_outer)
  double cord_area = 1.963e-7;    ///< [m^2] cord cross-section (0.5 mm diameter)
  double cord_youngs_modulus = 65e9;  ///< [Pa] E (liquid-crystal polymer fibre such as Vectran)
  double cord_density = 1400.0;       ///< [kg/m^3] rho
};

/// Complete, validated sail description.
struct SailDescription {
  std::string name = "paper_150m";  ///< short name used in provenance
  double side = 150.0;              ///< [m] square side; boom length L_b = side / sqrt(2)
  BoomDescription boom;
  MembraneDescription membrane;
  double centroid_von_mises = 6895.0;  ///< [Pa] pre-stress target at the quadrant centroid
  /// [N/m] if > 0, the corner-force scale c used directly instead of the centroid target
  /// (mesh-convergence studies at a fixed load); 0: scale to centroid_von_mises.
  double corner_force_scale = 0.0;
  bool tension_field = false;     ///< drop compressive principal stresses in K_sigma
  EdgeCordDescription edge_cord;  ///< section `edge_cord` (off by default)
  ScallopDescription scallop;     ///< section `scallop` (membrane.edges: scalloped only)
  double hub_mass = 291.05;       ///< [kg] hub point mass
  Eigen::Vector3d hub_inertia{1014.35, 1014.35, 36.56};  ///< [kg m^2] diag about B axes
  double vane_mass = 0.58;                               ///< [kg] point mass at each boom tip
  Eigen::Vector3d vane_inertia{0.0, 0.0, 0.0};           ///< [kg m^2] diag about B axes, at the tip
  double vane_leg = 15.0;  ///< [m] legs of the right isosceles vane; A_v = leg^2 / 2
  double srp_pressure = kSolarPressure1AU;  ///< [N/m^2] P, used to weigh loads in mode selection

  std::string source_file = "<defaults>";  ///< file the description came from
  std::string source_text;                 ///< the YAML text as read
  /// Keys (dotted, e.g. "boom.area") that the file did not give, so their defaults were used.
  std::vector<std::string> defaults_used;

  /// [m] boom length L_b = side / sqrt(2) (docs/theory.md section 3).
  double boomLength() const;
  /// [m^2] area of one vane, leg^2 / 2.
  double vaneArea() const;
  /// True for the scalloped family (membrane.edges: scalloped).
  bool scalloped() const { return membrane.edges == MembraneEdges::Scalloped; }
};

/// Parses and validates a sail description from YAML text. Missing keys keep the defaults of
/// SailDescription (listed in defaults_used); unknown keys, duplicate keys and out-of-range
/// values throw InputError (a std::invalid_argument, sail/common/errors.h) naming \p source, the
/// key, the value, its unit and the valid range. Empty, comment-only and non-mapping text is
/// refused.
SailDescription parseSailDescription(const std::string& yaml_text, const std::string& source);

/// Reads \p path and parses it (parseSailDescription). Throws IoError (a std::runtime_error) if
/// the file cannot be read, InputError if \p path is a directory.
SailDescription loadSailDescription(const std::string& path);

/// One resolved key of a sail description: dotted key, value as YAML text, unit ("-": none).
struct SailEntry {
  std::string key;
  std::string value;
  std::string unit;
};

/// Every key of the description with its value (given or default), in schema order. Numbers
/// are written so that they read back exactly.
std::vector<SailEntry> sailDescriptionEntries(const SailDescription& sail);

/// The complete resolved description as a YAML document (every key, defaults included): what
/// the model file records as `sail_resolved`, parseable by parseSailDescription.
std::string resolvedSailYaml(const SailDescription& sail);

/// "boom.area = 1.08e-05 m^2, ..." for the keys in sail.defaults_used; empty if none.
std::string describeDefaultsUsed(const SailDescription& sail);

/// [bytes] peak memory of fem_export per finite-element node (assembly, factorisation and
/// eigenvectors, 100 modes): the slope of the peak RSS over divisions 30, 60, 90 measured with
/// /usr/bin/time (docs/reliability.md).
constexpr double kFemBytesPerNode = 1.8e4;

/// Approximate number of finite-element nodes of the mesh of \p sail.
double estimateFemNodes(const SailDescription& sail);

/// [bytes] approximate peak memory building and solving the FEM of \p sail needs.
double estimateFemMemoryBytes(const SailDescription& sail);

/// Throws InputError naming membrane.divisions (or boom.elements), the node count and the
/// memory it would need when that exceeds \p available_bytes.
void checkFemFitsInMemory(const SailDescription& sail, double available_bytes);

/// [bytes] physical memory of this machine (infinity if unknown).
double physicalMemoryBytes();

/// Checks every value of \p sail (the same checks as parsing); throws sail::InputError.
void validateSailDescription(const SailDescription& sail);

}  // namespace sail
