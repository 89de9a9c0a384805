# 100000 divisions per quadrant leg: about 2e10 nodes, far beyond any machine's memory.
membrane: {divisions: 100000}
