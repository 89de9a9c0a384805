#pragma once
// Internal: the subset of the CalculiX input format the importer reads (nodes, elements,
// sets, materials' densities, sections, point masses, steps) and the ccx result files
// (.dat eigenvalues and participation factors, .frd displacement blocks).
#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

namespace sail::ccx {

using Vector6 = Eigen::Matrix<double, 6, 1>;

struct Element {
  int id = 0;
  std::string type;  ///< upper case, e.g. M3D3, B32R, MASS, SPRING2
  std::vector<int> nodes;
};

struct Section {
  std::string kind;  ///< MEMBRANE, SHELL, BEAM, MASS, SOLID (with a data line: trusses' area)
  std::string elset, material, shape;  ///< shape: PIPE, RECT, CIRC (beams)
  std::vector<double> values;          ///< first data line
  int line = 0;
};

struct Deck {
  std::string path;
  std::map<int, Eigen::Vector3d> nodes;
  std::vector<Element> elements;
  std::map<int, size_t> element_index;             ///< id -> index in elements
  std::map<std::string, std::vector<int>> nsets;   ///< upper-case name -> node ids (as written)
  std::map<std::string, std::vector<int>> elsets;  ///< upper-case name -> element ids
  std::map<std::string, double> density;           ///< material -> density
  std::vector<Section> sections;
  int first_step_line = 0;                   ///< line of the first *STEP (0: none)
  std::vector<int> step_lines;               ///< line of each *STEP card
  std::vector<int> step_end_lines;           ///< line of each step's *END STEP
  std::vector<std::string> step_procedures;  ///< each step's last procedure card read
  int frequency_step = -1;                   ///< index of the (last) *FREQUENCY step
  int static_step = -1;                      ///< index of the last *STATIC step before it
  int frequency_step_line = 0;               ///< line of *FREQUENCY (0: none)
  bool frequency_perturbation = false;
  int static_step_line = 0;  ///< line of a *STATIC before the *FREQUENCY step
  int frequency_count = 0;   ///< number of eigenvalues requested
  /// *INITIAL CONDITIONS, TYPE=STRESS: (element, integration point) -> xx, yy, zz, xy, xz, yz.
  std::map<std::pair<int, int>, Vector6> initial_stress;
};

/// Where a line of an expanded deck came from.
struct LineOrigin {
  std::string file;
  int line = 0;
};

/// \p text (file \p path) with every *INCLUDE, INPUT=<file> replaced by that file's lines
/// (relative names against the including file's folder, nested up to 10 deep); origin[k] is
/// the file and line of line k + 1. Throws sail::InputError "<path>:<line>: *INCLUDE: ...".
std::string expandIncludes(const std::string& text, const std::string& path,
                           std::vector<LineOrigin>& origin);

/// \p message with a leading "<path>:<line>:" of the expanded deck replaced by the line's
/// origin (unchanged if it has none).
std::string relocateMessage(const std::string& message, const std::string& path,
                            const std::vector<LineOrigin>& origin);

/// Parses \p text (file \p path). Throws sail::InputError "<path>:<line>: ...".
Deck parseDeck(const std::string& text, const std::string& path);

/// ccx's *EL PRINT, TOTALS=ONLY / EMAS of one element set (its first mode's output).
struct SetMass {
  bool present = false;
  double m = 0;
  Eigen::Vector3d cg = Eigen::Vector3d::Zero();
  Eigen::Matrix3d P = Eigen::Matrix3d::Zero();  ///< integral of p p^T dm about the origin
};

struct DatResults {
  std::vector<double> lambda;                              ///< eigenvalues (deck units)
  std::vector<Eigen::Matrix<double, 6, 1>> participation;  ///< per mode (empty if absent)
  /// *NODE PRINT U output of the frequency step per mode (all printed sets merged):
  /// node id -> (u1, u2, u3); modes that printed none have an empty map.
  std::vector<std::map<int, Eigen::Vector3d>> displacements;
  SetMass set_mass;  ///< the EMAS totals of the set named in readDat's call
  /// Before the eigenvalue output (the pre-stress step): the largest |u| of its *NODE PRINT U
  /// blocks (-1: none) and its *EL PRINT S values, (element, integration point) -> stress.
  double static_max_displacement = -1;  ///< -1: the static step printed no U
  std::map<std::pair<int, int>, Vector6> static_stress;
};
/// Reads \p path; \p mass_set: the element set whose EMAS totals go into set_mass.
DatResults readDat(const std::string& path, const std::string& mass_set = "");

/// Displacement blocks of modal steps, in order: node id -> (u1, u2, u3).
std::vector<std::map<int, Eigen::Vector3d>> readFrdModes(const std::string& path);

bool isMembraneType(const std::string& type);
/// Corner nodes (listed first) of a membrane or shell element: 3 or 4.
inline int cornersOf(const std::string& type) {
  const std::string t =
      !type.empty() && type.back() == 'R' ? type.substr(0, type.size() - 1) : type;
  return !t.empty() && (t.back() == '3' || t.back() == '6') ? 3 : 4;
}
bool isBeamType(const std::string& type);
bool isTrussType(const std::string& type);
/// Nodes of an element of ccx type \p type (0: a type the importer does not know).
int nodesOfType(const std::string& type);

}  // namespace sail::ccx
