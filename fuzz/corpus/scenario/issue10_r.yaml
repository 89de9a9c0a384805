name: r
model: {file: m.h5, modes: 10}
controllers: [av1]
simulation: {duration_s: 50}
output: {interval_s: 5, plots: false}
