# A coarse paper sail for fast CLI tests: only the mesh is given, every other key is a default.
boom: {elements: 4}
membrane: {divisions: 3}
