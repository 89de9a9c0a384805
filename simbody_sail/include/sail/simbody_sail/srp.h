#pragma once
/// \file srp.h
/// Solar radiation pressure: the Sun and flat-surface optical models (docs/theory.md section 6).
/// Pure functions of geometry; no Simbody dependency.
/// Used by simbody_sail and by the controllers (the allocation needs the vane force as a
/// function of the angles).

#include <Eigen/Core>

#include <functional>
#include <memory>

namespace sail {

/// Force per unit area on a flat surface of unit normal n, lit by the Sun at unit vector s
/// (pointing from the surface to the Sun), under pressure P [Pa]. All in one frame.
class OpticalModel {
public:
  virtual ~OpticalModel() = default;
  /// Traction [N/m^2] on the surface; double-sidedness is the model's business.
  virtual Eigen::Vector3d calcTraction(const Eigen::Vector3d& n, const Eigen::Vector3d& s,
                                       double P) const = 0;
};

/// Ideal double-sided reflector: t = -2 P (s.n)|s.n| n (vanes' default).
class IdealReflector final : public OpticalModel {
public:
  Eigen::Vector3d calcTraction(const Eigen::Vector3d& n, const Eigen::Vector3d& s,
                               double P) const override;
};

/// The paper's linear normal-pressure model: t = -P (s.n) n (membranes' default).
class LinearNormalPressure final : public OpticalModel {
public:
  Eigen::Vector3d calcTraction(const Eigen::Vector3d& n, const Eigen::Vector3d& s,
                               double P) const override;
};

/// General flat plate with specular rho_s, diffuse rho_d and absorbed fractions
/// (rho_s + rho_d + absorbed = 1), Lambertian diffuse coefficient B_f = 2/3 (McInnes).
class FlatPlate final : public OpticalModel {
public:
  /// Throws std::invalid_argument unless all fractions are in [0, 1] and sum to 1.
  FlatPlate(double specular, double diffuse, double absorbed, bool doubleSided = true);
  Eigen::Vector3d calcTraction(const Eigen::Vector3d& n, const Eigen::Vector3d& s,
                               double P) const override;
private:
  double specular_, diffuse_, absorbed_;
  bool doubleSided_;
};

/// Sun direction in Ground (I) and pressure, optionally time-dependent.
struct SolarPressure {
  double pressure = 4.56e-6;                               ///< [Pa] P at reference distance
  Eigen::Vector3d s_I = Eigen::Vector3d::UnitZ();          ///< Sun unit vector in I
  /// Optional: Sun unit vector in I as a function of time [s]; overrides s_I when set.
  std::function<Eigen::Vector3d(double)> s_I_of_t;
  /// Optional: Sun distance [AU] as a function of time for 1/r^2 scaling (1 AU = reference).
  std::function<double(double)> distanceAU_of_t;

  Eigen::Vector3d calcSunDirection_I(double t) const;      ///< normalised
  double calcPressure(double t) const;                     ///< [Pa]
};

/// Vane normal in its boom-tip frame K: n = R1(alpha1) R2(alpha2) e3 =
/// (sin a2, -sin a1 cos a2, cos a1 cos a2) (docs/theory.md section 6).
Eigen::Vector3d calcVaneNormal_K(double alpha1, double alpha2);

/// Rotation taking K_i components to B components, vane i = 1..4.
Eigen::Matrix3d calcR_BK(int vane);

}  // namespace sail
