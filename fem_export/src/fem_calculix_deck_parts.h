#pragma once
// Internal: the parts of the CalculiX deck that both sail families write (docs/calculix.md,
// "The deck that fem_export --solver calculix writes"): numbering, numbers, membranes, booms,
// hub, vanes, node sets. The straight family's writer is fem_calculix_deck.cpp, the scalloped
// family's fem_calculix_deck_scalloped.cpp.
#include <Eigen/Core>
#include <array>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "sail/fem_export/fem_calculix.h"

namespace sail::ccxdeck {

/// How a number is written into the deck.
using NumFormat = std::string (*)(double);

/// 17 significant digits, a '.' added to integers (ccx reads integers as int). The straight
/// family's deck uses it (kept as it was, so that its decks stay byte for byte the same).
std::string num(double x);
/// As num, but never longer than 20 characters: ccx reads real fields with the Fortran format
/// f20.0 from the first 20 characters (a 22-character node coordinate such as
/// "2.4492935982947065E-15" is refused). Drops digits until the text fits.
std::string num20(double x);

/// Numbering and bookkeeping of the deck.
struct DeckLayout {
  int n_fe = 0;                                ///< FeStructure nodes: ids 1..n_fe
  std::array<std::array<int, 3>, 4> corner{};  ///< per quadrant: membrane copies of hub, tip j, j+1
  std::array<std::array<int, 3>, 4> corner_of{};  ///< the structure node of each copy (0-based)
  std::vector<int> boom_mid;                      ///< per beam element: mid-side node id
  int next_node = 0;
  int next_elem = 0;
};

/// The quadrant's corners: hub, tip j, tip j+1 (structure node indices, 0-based).
std::array<int, 3> quadrantCorners(const SailFem& fem, int j);

/// Membrane node of a triangle (or cord) vertex of quadrant \p quadrant (0..3): the
/// quadrant's corner copy, or the node itself (deck id).
int membraneNode(const DeckLayout& L, int quadrant, int n);

/// One "*NODE" data line.
void writeNodeLine(std::ostream& os, int id, const Eigen::Vector3d& p, NumFormat f);

/// M3D3 elements (sets Q1..Q4, MEMBRANE) at the equivalent thickness, material FILM. Returns
/// per triangle of fem.triangles its deck element id.
std::vector<int> writeMembranes(std::ostream& os, const SailFem& fem, const DeckLayout& L,
                                double fs, const CalculixDeckOptions& o, int& elem, NumFormat f);

/// Thin tube with the boom's A and I: outer radius and wall thickness.
std::pair<double, double> pipeOf(double A, double I);

/// B32R booms (set BOOMS), SECTION=PIPE, engineering constants with zero Poisson ratios.
/// Returns per beam element of fem.structure.beams() its deck element id.
std::vector<int> writeBooms(std::ostream& os, const SailFem& fem, const DeckLayout& L, double fs,
                            int& elem, NumFormat f);

/// Hub: a point mass at the hub node plus six point masses on stiff spokes that give the
/// hub inertia (ccx 2.20 has no rotary inertia card). Returns the spoke end nodes.
std::vector<int> writeHub(std::ostream& os, const SailFem& fem, DeckLayout& L, double fs, int& elem,
                          NumFormat f);

/// Vane point masses at the tips (sets MVANE1..4). Throws InputError for vane inertia.
void writeVaneMasses(std::ostream& os, const SailFem& fem, int& elem, NumFormat f);

/// Node sets HUB (hub node and spoke ends), TIP1..TIP4, S1, MEMBINNER (membrane nodes of the
/// structure, held out of plane in the pre-stress step).
void writeSets(std::ostream& os, const SailFem& fem, const DeckLayout& L,
               const std::vector<int>& spoke_ends);

/// The scalloped family's deck (fem_calculix_deck_scalloped.cpp): imposed pre-stress.
std::string writeScallopedDeck(const SailFem& fem, const CalculixDeckOptions& o);

}  // namespace sail::ccxdeck
