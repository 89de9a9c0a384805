# The paper's 150 m sail (booms, film, hub, vanes, side as fem_export/sails/paper_150m.yaml) with
# scalloped edges: every edge of each quadrant is a circular arc that sags into the membrane and
# carries an edge cord, so the membrane is under the uniform biaxial stress scallop.stress
# (docs/fem_model.md, "Two sail families"; why these values: docs/fem_validation.md, "The
# scalloped sail"). SI units; the unit of each key is in its comment.
name: scalloped_150m
description: 150 m square solar sail of the paper with scalloped, corded edges
sail:
  side: 150.0               # [m] the outer chords; booms side/sqrt(2) = 106.07 m
boom:
  elements: 30              # [-] beam elements per boom (31 nodes)
  area: 1.08e-5             # [m^2] thin-walled tube r = 0.229 m, wall 7.5 um (paper Table 1)
  second_moment: 2.83e-7    # [m^4] both bending axes
  torsion_constant: 5.66e-7 # [m^4] J = 2 I for a thin tube
  youngs_modulus: 124.0e9   # [Pa]
  poisson_ratio: 0.30       # [-]
  density: 1908.0           # [kg/m^3]
membrane:
  edges: scalloped          # circular-arc edges with cords, gmsh mesh, uniform pre-stress
  element_size: 4.0         # [m] target triangle size h of the gmsh mesh
  thickness: 2.5e-6         # [m]
  youngs_modulus: 2.48e9    # [Pa]
  poisson_ratio: 0.34       # [-]
  density: 1572.0           # [kg/m^3]
scallop:
  boom_sag_ratio: 0.03      # [-] sag / chord of the edges beside the booms (3.2 m on 106 m)
  outer_sag_ratio: 0.05     # [-] sag / chord of the outer edges (7.5 m on 150 m)
  stress: 1000.0            # [Pa] uniform membrane stress: the booms then carry half their free-tip Euler load
  cord_area: 1.963e-7       # [m^2] 0.5 mm diameter cord
  cord_youngs_modulus: 65.0e9  # [Pa] liquid-crystal polymer fibre (Vectran)
  cord_density: 1400.0      # [kg/m^3]
hub:
  mass: 291.05                        # [kg] bus, mast, payload
  inertia: [1014.35, 1014.35, 36.56]  # [kg m^2] about B x1, x2, x3
vanes:
  mass: 0.58                # [kg] point mass at each boom tip
  inertia: [0.0, 0.0, 0.0]  # [kg m^2]
  leg: 15.0                 # [m] right isosceles triangle legs: A_v = 112.5 m^2
srp:
  pressure: 4.56e-6         # [N/m^2] P at 1 AU (weighs loads in mode selection only)
