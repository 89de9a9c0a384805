# The paper's attitude maneuver (section 8.2): the 150 m sail, initially undeformed and at rest,
# Sun along the initial sail normal, step command from Euler (0, 0, 0) to (60, -60, -45) deg,
# once with each of the three collocated controllers. See docs/scenarios.md.
name: paper_maneuver
model:
  sail: ../../fem_export/sails/paper_150m.yaml   # exported on demand, cached by content hash
  export_modes: 100
  modes: 100
controllers: [attitude, av1, av2]
gains:
  k: 5.0            # [N m]
  k_prime: 2500.0   # [N m s/rad] attitude law
  k_v: auto         # [N s/m] av laws: k'/(2 L_b^2) (docs/theory.md section 7, "Gains")
control:
  rate_hz: 10
allocation: {w1: 0.5, w2: 0.5}
sun:
  direction_I: [0, 0, 1]
  pressure_Pa: 4.56e-6
attitude:
  initial_euler_deg: [0, 0, 0]
  target_euler_deg: [60, -60, -45]
simulation:
  duration_s: 10000
  # integrator: not given, so each run controlled at 10 Hz uses rk3 (docs/scenarios.md)
  accuracy: 1.0e-6
output:
  interval_s: 2.0
