# A 20 m ground-test sail (plausible laboratory demonstrator, not a flight design). Choices:
# - side 20 m (booms 14.14 m), the size of the 20 m square sail ground tests at NASA Plum
#   Brook (2005);
# - booms: CFRP tape-spring-like tube idealised as a thin circular tube r = 0.04 m,
#   wall 0.25 mm: A = 2 pi r t = 6.283e-5 m^2, I = pi r^3 t = 5.027e-8 m^4, J = 2 I;
#   E = 100 GPa, nu = 0.3, rho = 1600 kg/m^3 (quasi-isotropic CFRP);
# - membrane: 2.5 um aluminised polyimide (Kapton-like): E = 2.5 GPa, nu = 0.34,
#   rho = 1420 kg/m^3, pre-stressed to the same 1 psi (6895 Pa) at the quadrant centroids;
#   18 divisions per leg (a multiple of 3, so a node sits at each centroid; even, so s1 is a node);
# - hub: 10 kg deployer with a 0.4 m x 0.4 m x 0.3 m box inertia about its centre
#   (m (b^2 + c^2) / 12 = 0.208, 0.208, 0.267 kg m^2);
# - vanes: 50 g point masses with 1.5 m legs (A_v = 1.125 m^2);
# - SRP: 1 AU value (only weighs the loads in participation-based mode selection).
name: ground_20m
description: 20 m ground-test-size square sail (see comments for the choices)
sail:
  side: 20.0                # [m]
boom:
  elements: 20              # [-]
  area: 6.283e-5            # [m^2]
  second_moment: 5.027e-8   # [m^4]
  torsion_constant: 1.005e-7  # [m^4]
  youngs_modulus: 100.0e9   # [Pa]
  poisson_ratio: 0.30       # [-]
  density: 1600.0           # [kg/m^3]
membrane:
  divisions: 18             # [-]
  thickness: 2.5e-6         # [m]
  youngs_modulus: 2.5e9     # [Pa]
  poisson_ratio: 0.34       # [-]
  density: 1420.0           # [kg/m^3]
pretension:
  centroid_von_mises: 6895.0  # [Pa]
  tension_field: false
hub:
  mass: 10.0                      # [kg]
  inertia: [0.208, 0.208, 0.267]  # [kg m^2]
vanes:
  mass: 0.05                # [kg]
  inertia: [0.0, 0.0, 0.0]  # [kg m^2]
  leg: 1.5                  # [m]
srp:
  pressure: 4.56e-6         # [N/m^2]
