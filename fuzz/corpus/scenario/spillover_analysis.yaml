# Linear closed-loop (spillover) analysis of the three controllers on the paper sail
# (paper Eq. 22, 26-28, 32; docs/theory.md section 7): eigenvalues and the definiteness of the
# controllers' damping and stiffness, with 20 modes and with model.modes.
name: spillover_analysis
model:
  sail: ../../fem_export/sails/paper_150m.yaml
  export_modes: 100
  modes: 100
controllers: [attitude, av1, av2]
gains: {k: 5.0, k_prime: 2500.0, k_v: auto}
