# The paper sail on a coarse mesh with edge cords on the outer edges (CLI tests of the option).
name: edge_cord_small
boom: {elements: 4}
membrane: {divisions: 3}
edge_cord: {enabled: true, edges: outer, tension: 0.5}
