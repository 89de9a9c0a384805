# The SciPy peer's case (benchmarks/peer/modal_sail_peer.py; docs/performance.md, "The SciPy
# peer"): the paper's 150 m sail with no controller, the vanes held at 0, the Sun along I x3,
# an initial tumble and an initial rate of every mode (the free_vibration scenario with the Sun on).
name: peer_sun_spin
model:
  sail: ../../fem_export/sails/paper_150m.yaml
  export_modes: 100
  modes: 100
controllers: [none]
sun: {direction_I: [0, 0, 1], pressure_Pa: 4.56e-6}
dynamics: {initial_modal_rate: 0.01}   # [kg^1/2 m/s] eta_dot of every mode at t = 0
attitude:
  initial_euler_deg: [0, 0, 0]
  initial_rate_deg_s: [0.5, -1.0, 0.25]   # [deg/s] the sail tumbles: the Sun sweeps over both faces
simulation:
  duration_s: 2000
  accuracy: 1.0e-6
output:
  interval_s: 2.0
