# A 10-day attitude hold under a steady solar torque (issue 25 item 4, docs/controllers.md
# "Actuation cost"): the 150 m sail starts at rest at the paper maneuver's target attitude
# (60, -60, -45) deg and holds it for 864 000 s with each of the three controllers while the
# centre of mass sits 0.10 m / 0.05 m off the sail's centre in the sail plane (a payload or
# ballast offset) and the membranes' centre of pressure 0.5 m downstream (billow). The vanes
# must cancel the torque -r x F_srp for ten days; summary.json gives the pointing error
# statistics and each vane's travel, seam flips and saturated time.
#
# Reduced configuration, as the shipped Monte Carlo study (docs/monte_carlo.md): 20 modes and a
# 1 Hz controller instead of 100 modes and 10 Hz (about 2 min per controller instead of 17-26;
# docs/controllers.md gives the measured cost and results).
name: hold_10day
model:
  sail: ../../fem_export/sails/paper_150m.yaml
  export_modes: 20
  modes: 20
controllers: [attitude, av1, av2]
gains:
  k: 5.0
  k_prime: 2500.0
  k_v: auto
control:
  rate_hz: 1
allocation: {w1: 0.5, w2: 0.5}
sun:
  direction_I: [0, 0, 1]
  pressure_Pa: 4.56e-6
attitude:
  initial_euler_deg: [60, -60, -45]
  target_euler_deg: [60, -60, -45]
cm_offset:
  b1_m: 0.10                 # [m] centre of mass along b1 from the sail's centre
  b2_m: 0.05                 # [m] and along b2 (in the sail plane)
  billow_m: 0.5              # [m] membrane centre of pressure along the normal b3
simulation:
  duration_s: 864000
  accuracy: 1.0e-6
output:
  interval_s: 60
  states: false
