#pragma once
/// \file synthetic_model.h
/// A small, deterministic, self-consistent modal model of a square sail made without any FEM,
/// for tests, benchmarks and examples of code that needs a ModalModel (no file, no fem_export).
///
/// The geometry (booms, tips, s1, quadrant mesh) and the rigid mass properties are those of
/// docs/theory.md section 4 by default. The "modes" are smooth cubic displacement fields u_k(p)
/// [m kg^-1/2] with pseudo-random coefficients; every modal matrix is evaluated from the same
/// fields, so the model is internally consistent: B_hat column (vane i, axis c) = R_BK_i^T
/// u_k(tip i), S_b1_tip = u_k(tip 1), S_s1 = u_k(s1), S_U = u_k(hub), Phi_nodes = u_k(nodes),
/// Q_hat = integral of u_k over the membranes. It is NOT the dynamics of a real sail.

#include <Eigen/Core>

#include "sail/modal_model/modal_model.h"

namespace sail {

/// Parameters of makeSyntheticSailModel (defaults: docs/theory.md section 4 rigid properties).
struct SyntheticSailParams {
  int numModes = 10;                                          ///< [-] N >= 1
  double boomLength = 106.06601717798213;                     ///< [m] L_b = 150/sqrt(2)
  double mass = 390.5376;                                     ///< [kg]
  Eigen::Vector3d inertiaDiag{196253.5, 196253.5, 390514.9};  ///< [kg m^2] J about the CM
  double vaneArea = kPaperVaneArea;                           ///< [m^2] A_v of one vane
  Eigen::Vector3d areaFirstMoment = Eigen::Vector3d::Zero();  ///< [m^3] membrane first moment
  double omegaMin = 0.06;                                     ///< [rad/s] lowest frequency
  double omegaMax = 0.6;     ///< [rad/s] highest frequency (geometric spacing)
  double zeta = 0.0;         ///< [-] damping ratio of every mode
  double shapeScale = 0.05;  ///< [m kg^-1/2] size of the mode-shape coefficients
  int meshDivisions = 4;     ///< [-] divisions per quadrant leg (>= 1)
  unsigned seed = 1;         ///< pseudo-random coefficients
};

/// Builds and validates the model (ModalModel::fromData, source "<synthetic>").
/// Throws sail::InputError for a parameter out of range (named, with the range).
ModalModel makeSyntheticSailModel(const SyntheticSailParams& params = {});

}  // namespace sail
