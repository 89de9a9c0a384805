# Vane and sensor faults on the paper's maneuver (issue 25 item 2; docs/controllers.md, "Faults"):
# does each law still reach the target (final principal error < 0.1 deg) and damp the
# vibration (b1-tip elastic speed RMS over the last fifth after the fault below half its RMS over
# the first fifth) when a vane sticks, loses an axis or is lost, or a sensor fails?
# Every vane (1-4) and every fault kind, at three times of the maneuver: 1000 s (early in the
# slew), 3000 s (mid-slew) and 6000 s (final approach); plus the healthy run: 55 cases x 3
# controllers = 165 runs. stuck_at holds the vane at (alpha1, alpha2) = (30, -30) deg;
# axis_stuck freezes alpha1 of vanes 1 and 3 and alpha2 of vanes 2 and 4; attitude_bias is a
# 0.87 deg rotation vector (0.5, -0.5, 0.5) deg in body axes.
#
# Reduced configuration as paper_monte_carlo.yaml: 20 modes and a 1 Hz controller (the nominal
# metrics move by < 0.5 % against 100 modes and 10 Hz, docs/monte_carlo.md), the full 10 000 s.
#   build/bin/sail_sweep studies/configs/vane_faults.yaml --jobs 2 --out out/vane_faults
name: vane_faults
scenario: ../../scenarios/configs/paper_maneuver.yaml
set:
  model.export_modes: 20
  model.modes: 20
  control.rate_hz: 1
  simulation.duration_s: 10000
grid:
  faults:
    - []                                                    # healthy reference
    - [{kind: stuck, vane: 1, time_s: 1000}]
    - [{kind: stuck_at, vane: 1, time_s: 1000, angles_deg: [30, -30]}]
    - [{kind: axis_stuck, vane: 1, time_s: 1000, axis: 1}]
    - [{kind: lost, vane: 1, time_s: 1000}]
    - [{kind: stuck, vane: 2, time_s: 1000}]
    - [{kind: stuck_at, vane: 2, time_s: 1000, angles_deg: [30, -30]}]
    - [{kind: axis_stuck, vane: 2, time_s: 1000, axis: 2}]
    - [{kind: lost, vane: 2, time_s: 1000}]
    - [{kind: stuck, vane: 3, time_s: 1000}]
    - [{kind: stuck_at, vane: 3, time_s: 1000, angles_deg: [30, -30]}]
    - [{kind: axis_stuck, vane: 3, time_s: 1000, axis: 1}]
    - [{kind: lost, vane: 3, time_s: 1000}]
    - [{kind: stuck, vane: 4, time_s: 1000}]
    - [{kind: stuck_at, vane: 4, time_s: 1000, angles_deg: [30, -30]}]
    - [{kind: axis_stuck, vane: 4, time_s: 1000, axis: 2}]
    - [{kind: lost, vane: 4, time_s: 1000}]
    - [{kind: rate_dropout, time_s: 1000}]
    - [{kind: attitude_bias, time_s: 1000, bias_deg: [0.5, -0.5, 0.5]}]
    - [{kind: stuck, vane: 1, time_s: 3000}]
    - [{kind: stuck_at, vane: 1, time_s: 3000, angles_deg: [30, -30]}]
    - [{kind: axis_stuck, vane: 1, time_s: 3000, axis: 1}]
    - [{kind: lost, vane: 1, time_s: 3000}]
    - [{kind: stuck, vane: 2, time_s: 3000}]
    - [{kind: stuck_at, vane: 2, time_s: 3000, angles_deg: [30, -30]}]
    - [{kind: axis_stuck, vane: 2, time_s: 3000, axis: 2}]
    - [{kind: lost, vane: 2, time_s: 3000}]
    - [{kind: stuck, vane: 3, time_s: 3000}]
    - [{kind: stuck_at, vane: 3, time_s: 3000, angles_deg: [30, -30]}]
    - [{kind: axis_stuck, vane: 3, time_s: 3000, axis: 1}]
    - [{kind: lost, vane: 3, time_s: 3000}]
    - [{kind: stuck, vane: 4, time_s: 3000}]
    - [{kind: stuck_at, vane: 4, time_s: 3000, angles_deg: [30, -30]}]
    - [{kind: axis_stuck, vane: 4, time_s: 3000, axis: 2}]
    - [{kind: lost, vane: 4, time_s: 3000}]
    - [{kind: rate_dropout, time_s: 3000}]
    - [{kind: attitude_bias, time_s: 3000, bias_deg: [0.5, -0.5, 0.5]}]
    - [{kind: stuck, vane: 1, time_s: 6000}]
    - [{kind: stuck_at, vane: 1, time_s: 6000, angles_deg: [30, -30]}]
    - [{kind: axis_stuck, vane: 1, time_s: 6000, axis: 1}]
    - [{kind: lost, vane: 1, time_s: 6000}]
    - [{kind: stuck, vane: 2, time_s: 6000}]
    - [{kind: stuck_at, vane: 2, time_s: 6000, angles_deg: [30, -30]}]
    - [{kind: axis_stuck, vane: 2, time_s: 6000, axis: 2}]
    - [{kind: lost, vane: 2, time_s: 6000}]
    - [{kind: stuck, vane: 3, time_s: 6000}]
    - [{kind: stuck_at, vane: 3, time_s: 6000, angles_deg: [30, -30]}]
    - [{kind: axis_stuck, vane: 3, time_s: 6000, axis: 1}]
    - [{kind: lost, vane: 3, time_s: 6000}]
    - [{kind: stuck, vane: 4, time_s: 6000}]
    - [{kind: stuck_at, vane: 4, time_s: 6000, angles_deg: [30, -30]}]
    - [{kind: axis_stuck, vane: 4, time_s: 6000, axis: 2}]
    - [{kind: lost, vane: 4, time_s: 6000}]
    - [{kind: rate_dropout, time_s: 6000}]
    - [{kind: attitude_bias, time_s: 6000, bias_deg: [0.5, -0.5, 0.5]}]
series_interval_s: 50
