# The paper's 150 m five-point connected square solar sail (section 8.1, Table 1) with the
# values of docs/theory.md section 4. SI units throughout; the unit of each key is in its comment.
name: paper_150m
description: 150 m square solar sail of the case study (section 8.1 of the paper)
sail:
  side: 150.0               # [m] square side; booms and quadrant legs are side/sqrt(2) = 106.07 m
boom:
  elements: 30              # [-] beam elements per boom (31 nodes)
  # thin-walled tube r = 0.229 m, wall 7.5 um: A = 2 pi r t, I = pi r^3 t (paper Table 1)
  area: 1.08e-5             # [m^2]
  second_moment: 2.83e-7    # [m^4] both bending axes
  torsion_constant: 5.66e-7 # [m^4] J = 2 I for a thin tube
  youngs_modulus: 124.0e9   # [Pa]
  poisson_ratio: 0.30       # [-]
  density: 1908.0           # [kg/m^3]
membrane:
  divisions: 30             # [-] per quadrant leg: 900 triangles, 496 nodes per quadrant
  thickness: 2.5e-6         # [m]
  youngs_modulus: 2.48e9    # [Pa]
  poisson_ratio: 0.34       # [-]
  density: 1572.0           # [kg/m^3]
pretension:
  centroid_von_mises: 6895.0  # [Pa] (1 psi) von Mises stress at each quadrant's centroid
  tension_field: false        # true: compressive principal stresses dropped in K_sigma
hub:
  mass: 291.05                        # [kg] bus, mast, payload
  inertia: [1014.35, 1014.35, 36.56]  # [kg m^2] about B x1, x2, x3
vanes:
  mass: 0.58                # [kg] point mass at each boom tip
  inertia: [0.0, 0.0, 0.0]  # [kg m^2] the paper treats the vanes as point masses
  leg: 15.0                 # [m] right isosceles triangle legs: A_v = 112.5 m^2
srp:
  pressure: 4.56e-6         # [N/m^2] P at 1 AU (weighs loads in mode selection only)
