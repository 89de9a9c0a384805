# The paper's attitude maneuver (section 8.2) on the scalloped sail (issue 22): the same booms,
# film, hub, vanes, controllers, gains and command as paper_maneuver.yaml, but the membrane has
# scalloped, corded edges and a uniform pre-stress, so its modes are mesh-converged
# (docs/fem_validation.md, "The scalloped sail"). Compare with out/paper_maneuver/:
#   build/bin/sail_run scenarios/configs/scalloped_maneuver.yaml --out out
name: scalloped_maneuver
model:
  sail: ../../fem_export/sails/scalloped_150m.yaml   # exported on demand, cached by content hash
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
