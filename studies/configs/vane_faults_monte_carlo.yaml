# Dispersed vane jams on the paper's maneuver (issue 25 item 2; docs/controllers.md, "Faults"):
# one vane sticks at random angles at a random time. Which vane (1-4, equally likely), when
# (uniform over 500-9000 s of the 10 000 s maneuver) and at which angles (alpha1, alpha2 each
# uniform in [-60, 60] deg) are drawn per sample; paired, so the three laws see the same fault.
# 30 samples x 3 controllers = 90 runs. Reduced configuration as vane_faults.yaml.
#   build/bin/sail_sweep studies/configs/vane_faults_monte_carlo.yaml --jobs 2
# A dispersion of faults.<i>.<field> needs entry i in the faults list (here from set:).
name: vane_faults_monte_carlo
scenario: ../../scenarios/configs/paper_maneuver.yaml
set:
  model.export_modes: 20
  model.modes: 20
  control.rate_hz: 1
  simulation.duration_s: 10000
  faults: [{kind: stuck_at, vane: 1, time_s: 3000, angles_deg: [0, 0]}]
monte_carlo:
  runs: 30
  seed: 20251225
  paired: true
  dispersions:
    faults.0.vane: {dist: choice, values: [1, 2, 3, 4]}
    faults.0.time_s: {dist: uniform, low: 500, high: 9000}
    faults.0.angles_deg: {dist: uniform, low: -60, high: 60}
series_interval_s: 50
