#pragma once
/// \file fem_convergence.h
/// Mesh-convergence study of the built-in model (fem_export --convergence;
/// docs/fem_validation.md): exports at n, 2n (and 3n) membrane divisions at a fixed corner-force
/// scale c, pairs the modes of every mesh with those of the coarsest by MAC, and extrapolates
/// each paired frequency (Richardson).

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "sail/fem_export/fem_modal.h"
#include "sail/fem_export/sail_description.h"

namespace sail {

struct ConvergenceStudy {
  double c = 0;                          ///< [N/m] corner-force scale held fixed
  std::vector<int> divisions;            ///< n, 2n[, 3n]
  std::vector<Eigen::VectorXd> f;        ///< [Hz] per mesh: frequency of the mode paired with
                                         ///< base mode k (NaN if unpaired)
  std::vector<Eigen::VectorXd> mac;      ///< per mesh: MAC of that pairing (1 for the base)
  Eigen::VectorXd f_extrapolated;        ///< [Hz] Richardson limit per base mode
  Eigen::VectorXd order;                 ///< fitted order p per base mode (2 if two meshes)
  std::vector<int> unconverged;          ///< base modes whose last change exceeds tol
  double tol = 0.01;
};

/// Runs the study for the lowest \p modes elastic modes of \p sail (its membrane.divisions is
/// n) on \p levels meshes (2 or 3), with ExportOptions \p base (modes overridden). A mode is
/// "unconverged" when its frequency changes by more than \p tol between the last two meshes.
ConvergenceStudy runConvergenceStudy(SailDescription sail, int modes, int levels,
                                     const ExportOptions& base, double tol = 0.01,
                                     const std::function<void(const std::string&)>& log = {});

/// The study as a table (one line per mode) followed by the warning, if any.
std::string formatConvergenceStudy(const ConvergenceStudy& s);

}  // namespace sail
