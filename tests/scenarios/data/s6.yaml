# A small sail for fault tests (fast to export): the paper sail with a coarse mesh.
membrane: {divisions: 6}
boom: {elements: 6}
