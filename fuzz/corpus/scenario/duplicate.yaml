name: x
model: {sail: s.yaml, export_modes: 20}
gains: {k: 4, k_prime: 2000}
attitude: {initial_euler_deg: [1, 2, 3]}
simulation: {duration_s: 10, duration_s: 20}
