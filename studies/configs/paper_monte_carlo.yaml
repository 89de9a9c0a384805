# Monte Carlo study of the paper's maneuver (docs/monte_carlo.md): do av1/av2 still damp the
# vibration better than `attitude` when the initial attitude, the target, the sensors, the Sun
# direction and the pre-tension are uncertain? 200 samples, each run with all three
# controllers on the same seed (paired), 600 runs.
#
# Reduced configuration (what docs/monte_carlo.md reports): 20 modes and a 1 Hz controller
# instead of 100 modes and 10 Hz (checked there: the nominal metrics move by < 0.5 %), the full
# 10 000 s. The full-fidelity study:
#   sail_sweep studies/configs/paper_monte_carlo.yaml --out out/paper_monte_carlo_full \
#     (after changing set: to model.export_modes: 100, model.modes: 100, control.rate_hz: 10)
name: paper_monte_carlo
scenario: ../../scenarios/configs/paper_maneuver.yaml
set:
  model.export_modes: 20
  model.modes: 20
  control.rate_hz: 1
  simulation.duration_s: 10000
grid:
  controllers: [attitude, av1, av2]
monte_carlo:
  runs: 200
  seed: 20190708
  paired: true                 # sample m uses the same draws (and noise seed) for every controller
  dispersions:
    attitude.initial_euler_deg: {dist: rotation, angle_deg: 5}     # initial attitude 5 deg off, random axis
    attitude.target_euler_deg: {dist: normal, std: 2}              # around (60, -60, -45) deg, each angle
    sun.direction_I: {dist: rotation, angle_deg: 2}                # Sun 2 deg off the nominal direction
    sensors.attitude_sigma_deg: {dist: uniform, low: 0, high: 0.01}
    sensors.attitude_bias_deg: {dist: normal, mean: 0, std: 0.005}
    sensors.rate_sigma_deg_s: {dist: uniform, low: 0, high: 1.0e-4}
    sensors.rate_bias_deg_s: {dist: normal, mean: 0, std: 2.0e-5}
    sensors.tip_velocity_sigma_m_s: {dist: uniform, low: 0, high: 2.0e-4}
    sensors.tip_velocity_bias_m_s: {dist: normal, mean: 0, std: 5.0e-5}
    sail.pretension.centroid_von_mises:                            # pre-tension +-10 %
      {dist: truncated_normal, relative: true, mean: 1.0, std: 0.05, low: 0.9, high: 1.1}
series_interval_s: 50
slurm:
  runs_per_task: 10
  time: "02:00:00"
  mem: 1G
