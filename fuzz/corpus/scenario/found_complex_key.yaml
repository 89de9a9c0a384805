# The paper's single derivative gain k' = 2500 read literally as t the saturated s.
name: literal_gains
model:
  sail: ../../fem_export/sails/paper_150m.yaml
  export_modes: 100
  modes: 100
controllers: [av1, av2]
gains: {k: 5.0, k_prime: 2500.0, k_v: 2500.0}
attitude:
  target_euler_dug: [60, -60, -45]
simulation:
? duration_s: 4000
output:
  interval_s: 2.0
