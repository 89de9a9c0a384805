# Monte Carlo dispersion of the steady solar torque (issue 25 item 4, docs/controllers.md
# "Actuation cost"): the attitude hold of scenarios/configs/hold_10day.yaml, shortened to
# 20 000 s, with the centre-of-mass offset in the sail plane and the membranes' billow
# dispersed; per controller the pointing error (study.csv pointing_error_rms_deg, _max_deg) and
# what the vanes do about it (vane_travel_deg, seam_flips). 20 samples, paired, 60 runs.
name: cm_offset_dispersion
scenario: ../../scenarios/configs/hold_10day.yaml
set:
  simulation.duration_s: 20000
  output.plots: false
grid:
  controllers: [attitude, av1, av2]
monte_carlo:
  runs: 20
  seed: 25042
  paired: true
  dispersions:
    cm_offset.b1_m: {dist: normal, std: 0.05}               # [m] around 0.10
    cm_offset.b2_m: {dist: normal, std: 0.05}               # [m] around 0.05
    cm_offset.billow_m: {dist: uniform, low: 0.0, high: 1.0} # [m]
series_interval_s: 200
