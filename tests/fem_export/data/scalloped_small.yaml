# The scalloped family on a coarse mesh (15 m triangles, 6 boom elements) for the CalculiX CLI
# test; everything else as fem_export/sails/scalloped_150m.yaml.
name: scalloped_small
boom:
  elements: 6
membrane:
  edges: scalloped
  element_size: 15.0
