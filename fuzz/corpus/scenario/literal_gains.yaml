# The paper's single derivative gain k' = 2500 read literally as the av laws' tip-velocity gain
# k_v = 2500 N s/m (docs/theory.md section 7, "Gains"): the rigid rotation is damped 45 000 times
# more than by the attitude law and the saturated sail creeps; the maneuver stalls.
name: literal_gains
model:
  sail: ../../fem_export/sails/paper_150m.yaml
  export_modes: 100
  modes: 100
controllers: [av1, av2]
gains: {k: 5.0, k_prime: 2500.0, k_v: 2500.0}
attitude:
  target_euler_deg: [60, -60, -45]
simulation:
  duration_s: 4000
output:
  interval_s: 2.0
