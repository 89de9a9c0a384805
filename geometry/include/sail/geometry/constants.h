#pragma once
/// \file constants.h
/// Numbers written once for the whole project (docs/theory.md sections 3, 5 and 6): pi, the
/// paper's solar pressure and vane area, and the vane-force layout (4 vanes, 12 force
/// components, 8 of them lateral). No dependency at all.

#include <array>

namespace sail {

/// pi (the double nearest to it; equal to M_PI and SimTK::Pi).
inline constexpr double kPi = 3.14159265358979323846;
/// Degrees to radians and back: x_rad = x_deg * kDegToRad.
inline constexpr double kDegToRad = kPi / 180.0;
inline constexpr double kRadToDeg = 180.0 / kPi;

/// [Pa] solar radiation pressure P at 1 AU used by the paper (Hassanpour & Damaren 2019); the
/// default of every layer's pressure (SolarPressure, the allocation, the scenarios, the FEM's
/// load weighting).
inline constexpr double kSolarPressure1AU = 4.56e-6;

/// [m] the astronomical unit (IAU 2012 Resolution B2, exact): the distance at which a
/// pressure is given (kSolarPressure1AU) and the length unit of the mission layer.
inline constexpr double kAstronomicalUnit = 1.495978707e11;

/// [m^2] the paper's vane area A_v (a right isosceles triangle of 15 m legs); the default of
/// the layers that need one without a model file (the allocation, the synthetic model, the
/// CalculiX importer, ControlModel::fromConventions). A model file carries its own vane_area.
inline constexpr double kPaperVaneArea = 112.5;

/// Number of vanes, vane force components (f1, f2, f3 per vane, in K_i) and lateral
/// (control) components (f2, f3 per vane).
inline constexpr int kNumVanes = 4;
inline constexpr int kNumVaneForces = 3 * kNumVanes;
inline constexpr int kNumLateral = 2 * kNumVanes;

/// The 0-based columns of the 12 vane-force columns that are lateral: (f2, f3) of each vane,
/// z = [f2_v1 f3_v1 ... f2_v4 f3_v4] (paper Eq. 5, docs/theory.md section 5). The default of
/// ModalModelData::lateral_columns; code that has a model uses the model's.
inline constexpr std::array<int, kNumLateral> kLateralColumns{{1, 2, 4, 5, 7, 8, 10, 11}};

}  // namespace sail
