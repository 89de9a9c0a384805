#pragma once
/// \file optics.h
/// Solar radiation pressure: the Sun and flat-surface optical models (docs/theory.md section 6).
/// Pure functions of geometry; no Simbody. The plugin (FlexibleSail) applies them to the
/// membranes and vanes; the controllers' allocation inverts the ideal vane force.

#include <Eigen/Core>
#include <functional>

#include "sail/geometry/constants.h"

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
  /// Throws sail::InputError (a std::invalid_argument) unless all fractions are in [0, 1] and
  /// sum to 1.
  FlatPlate(double specular, double diffuse, double absorbed, bool doubleSided = true);
  Eigen::Vector3d calcTraction(const Eigen::Vector3d& n, const Eigen::Vector3d& s,
                               double P) const override;

 private:
  double specular_, diffuse_, absorbed_;
  bool doubleSided_;
};

/// Sun direction in Ground (I) and pressure, optionally time-dependent.
struct SolarPressure {
  double pressure = kSolarPressure1AU;             ///< [Pa] P at reference distance
  Eigen::Vector3d s_I = Eigen::Vector3d::UnitZ();  ///< Sun unit vector in I
  /// Optional: Sun unit vector in I as a function of time [s]; overrides s_I when set.
  std::function<Eigen::Vector3d(double)> s_I_of_t;
  /// Optional: Sun distance [AU] as a function of time for 1/r^2 scaling (1 AU = reference).
  std::function<double(double)> distanceAU_of_t;

  /// Optional (heliocentric runs, docs/mission.md): the Sun sits at the origin of I, so the
  /// Sun vector and the distance follow from the sail's CM position p_I:
  /// s_I = -p_I / |p_I| and P = pressure (1 AU / |p_I|)^2; s_I, s_I_of_t and distanceAU_of_t
  /// are then not used.
  bool sunAtOrigin = false;

  /// Normalised Sun vector at time \p t. Throws std::logic_error when sunAtOrigin is set (the
  /// position is needed: use the two-argument form).
  Eigen::Vector3d calcSunDirection_I(double t) const;
  double calcPressure(double t) const;  ///< [Pa]; std::logic_error when sunAtOrigin is set
  /// The same for a sail whose CM is at \p p_I [m] in I (the position is used only when
  /// sunAtOrigin is set). Throws sail::InputError for |p_I| = 0 or non-finite.
  Eigen::Vector3d calcSunDirection_I(double t, const Eigen::Vector3d& p_I) const;
  double calcPressure(double t, const Eigen::Vector3d& p_I) const;  ///< [Pa]
};

/// Force [N] in its K frame of an ideal double-sided reflector vane of area \p vaneArea [m^2]
/// at angles (\p alpha1, \p alpha2) [rad], lit from the unit Sun vector \p s_K under pressure
/// \p pressure [Pa]: f_K = -2 P A_v (s_K.n)|s_K.n| n with n = calcVaneNormal_K(alpha1, alpha2)
/// (docs/theory.md section 6). The vane allocation's model.
Eigen::Vector3d calcIdealVaneForce_K(const Eigen::Vector3d& s_K, double alpha1, double alpha2,
                                     double pressure, double vaneArea);

}  // namespace sail
