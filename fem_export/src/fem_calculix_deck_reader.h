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
  int frequency_step_line = 0;  ///< line of *FREQUENCY (0: none)
  bool frequency_perturbation = false;
  int static_step_line = 0;  ///< line of a *STATIC before the *FREQUENCY step
  int frequency_count = 0;   ///< number of eigenvalues requested
  /// *INITIAL CONDITIONS, TYPE=STRESS: (element, integration point) -> xx, yy, zz, xy, xz, yz.
  std::map<std::pair<int, int>, Vector6> initial_stress;
};

/// Parses \p text (file \p path). Throws sail::InputError "<path>:<line>: ...".
Deck parseDeck(const std::string& text, const std::string& path);

struct DatResults {
  std::vector<double> lambda;                              ///< eigenvalues (deck units)
  std::vector<Eigen::Matrix<double, 6, 1>> participation;  ///< per mode (empty if absent)
  /// *NODE PRINT U blocks of the frequency step, in order: node id -> (u1, u2, u3).
  std::vector<std::map<int, Eigen::Vector3d>> displacements;
  /// Before the eigenvalue output (the pre-stress step): the largest |u| of its *NODE PRINT U
  /// blocks (-1: none) and its *EL PRINT S values, (element, integration point) -> stress.
  double static_max_displacement = -1;
  std::map<std::pair<int, int>, Vector6> static_stress;
};
DatResults readDat(const std::string& path);

/// Displacement blocks of modal steps, in order: node id -> (u1, u2, u3).
std::vector<std::map<int, Eigen::Vector3d>> readFrdModes(const std::string& path);

bool isMembraneType(const std::string& type);
bool isBeamType(const std::string& type);
bool isTrussType(const std::string& type);

}  // namespace sail::ccx
