# An edge-cord section with a tension out of range (CLI error test).
boom: {elements: 4}
membrane: {divisions: 3}
edge_cord:
  enabled: true
  tension: -2.0
