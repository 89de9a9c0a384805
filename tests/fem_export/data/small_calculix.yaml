# Paper sail on a coarse mesh (6 divisions, 6 boom elements) for the CalculiX CLI test.
name: small_calculix
boom:
  elements: 6
membrane:
  divisions: 6
