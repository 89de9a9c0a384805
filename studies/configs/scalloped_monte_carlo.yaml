# Monte Carlo study of the paper's maneuver on the scalloped sail (issue 22, docs/monte_carlo.md
# and docs/paper_reproduction.md): the shipped paper_monte_carlo study with the same 200 paired
# samples, dispersions and reduced configuration (20 modes, 1 Hz), run on
# scenarios/configs/scalloped_maneuver.yaml; the pre-tension dispersion is the scalloped sail's
# uniform membrane stress scallop.stress (+-10 %) instead of the paper sail's centroid stress.
name: scalloped_monte_carlo
scenario: ../../scenarios/configs/scalloped_maneuver.yaml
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
    sail.scallop.stress:                                           # membrane stress +-10 %
      {dist: truncated_normal, relative: true, mean: 1.0, std: 0.05, low: 0.9, high: 1.1}
series_interval_s: 50
slurm:
  runs_per_task: 10
  time: "02:00:00"
  mem: 1G
