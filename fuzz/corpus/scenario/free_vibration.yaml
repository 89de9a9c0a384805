# Free vibration of the unforced sail (no Sun, no control) from an initial spin and an initial
# rate of every mode: checks that total energy stays constant (summary.json energy_drift_rel)
# and shows the undamped modes ringing (plots/).
name: free_vibration
model:
  sail: ../../fem_export/sails/paper_150m.yaml
  export_modes: 100
  modes: 100
controllers: [none]
sun: {pressure_Pa: 0.0}
dynamics: {initial_modal_rate: 0.01}   # [kg^1/2 m/s] eta_dot of every mode at t = 0
attitude:
  initial_rate_deg_s: [0.01, -0.02, 0.005]
simulation:
  duration_s: 2000
  accuracy: 1.0e-9
output:
  interval_s: 2.0
