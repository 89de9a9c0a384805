# The scalloped 150 m sail on a coarse gmsh mesh (16 m triangles) for fast convergence tests:
# only the family and the element size are given, every other key is a default.
name: scalloped_coarse
membrane: {edges: scalloped, element_size: 16.0}
