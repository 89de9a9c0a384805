#!/usr/bin/env python3
"""RK3 against RK-Merson on the paper maneuver (issue 28 item 1).

Runs scenarios/configs/paper_maneuver.yaml (the three controllers, 10 000 s) with
simulation.integrator = rk_merson and = rk3 at 20 and 100 modes, through build/bin/sail_run,
and prints, per controller and mode count, the final attitude error, settling time, b1-tip and
s1 elastic velocity RMS of both and their relative difference. Exit status 1 when a difference
exceeds --tolerance (default 0.1 %), 0 otherwise.

usage: scripts/compare_integrators.py [--modes 20,100] [--duration 10000] [--jobs 2]
                                      [--out out/compare_integrators] [--tolerance 1e-3]
                                      [--scenario scenarios/configs/paper_maneuver.yaml]
                                      [--set key=value ...]
Any --set is passed to every run (e.g. --set model.file=cache/models/paper_150m-<hash>.h5).
"""
import argparse
import json
import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
METRICS = [  # summary.json key, label, scale to the printed unit
    (("final_attitude_error_deg",), "final error [deg]", 1.0),
    (("settling_time_s",), "settling time [s]", 1.0),
    (("residual_vibration", "b1_tip_velocity_rms_m_s"), "b1 RMS [mm/s]", 1e3),
    (("residual_vibration", "s1_velocity_rms_m_s"), "s1 RMS [mm/s]", 1e3),
]
INTEGRATORS = ["rk_merson", "rk3"]


def run(args, modes, integrator):
    """One sail_run of the three controllers; returns {controller: summary}."""
    out = pathlib.Path(args.out) / f"{modes}modes_{integrator}"
    argv = [str(ROOT / "build" / "bin" / "sail_run"), args.scenario,
            "--out", str(out), "--modes", str(modes), "--duration", str(args.duration),
            "--jobs", str(args.jobs), "--no-render",
            "--set", "simulation.integrator=" + integrator,
            "--set", "output.plots=false", "--set", "output.states=false"]
    for s in args.set:
        argv += ["--set", s]
    print("running:", " ".join(argv), flush=True)
    subprocess.run(argv, check=True, stdout=subprocess.DEVNULL)
    result = {}
    for c in ("attitude", "av1", "av2"):
        with open(out / c / "summary.json") as f:
            result[c] = json.load(f)
        if result[c]["status"] != "completed" or result[c]["integrator"] != integrator:
            sys.exit(f"compare_integrators: {out / c} did not complete with {integrator}")
    return result


def value(summary, keys):
    """The metric, NaN when it is null (settling_time_s of a run that never settled)."""
    for k in keys:
        summary = summary[k]
    return float("nan") if summary is None else float(summary)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--modes", default="20,100")
    p.add_argument("--duration", default="10000")
    p.add_argument("--jobs", default="2")
    p.add_argument("--out", default=str(ROOT / "out" / "compare_integrators"))
    p.add_argument("--tolerance", type=float, default=1e-3)
    p.add_argument("--set", action="append", default=[])
    p.add_argument("--scenario", default=str(ROOT / "scenarios" / "configs" / "paper_maneuver.yaml"))
    args = p.parse_args()

    worst, rows = 0.0, []
    for modes in args.modes.split(","):
        res = {i: run(args, modes, i) for i in INTEGRATORS}
        for c in ("attitude", "av1", "av2"):
            for keys, label, scale in METRICS:
                a, b = (value(res[i][c], keys) for i in INTEGRATORS)
                rel = abs(b - a) / abs(a) if a != 0 else (0.0 if b == 0 else float("inf"))
                worst = max(worst, rel)
                rows.append((modes, c, label, a * scale, b * scale, rel))
            speed = [res[i][c]["sim_seconds_per_wall_second"] for i in INTEGRATORS]
            rows.append((modes, c, "sim-s per wall-s", speed[0], speed[1], None))
    print(f"\n{'modes':>5} {'controller':<10} {'metric':<18} {'rk_merson':>12} {'rk3':>12} {'rel. diff':>10}")
    for modes, c, label, a, b, rel in rows:
        r = "" if rel is None else f"{rel:10.2e}" + ("  > tolerance" if rel > args.tolerance else "")
        print(f"{modes:>5} {c:<10} {label:<18} {a:12.6g} {b:12.6g} {r}")
    ok = worst <= args.tolerance
    print(f"\nlargest relative difference {worst:.2e} ({'within' if ok else 'ABOVE'} {args.tolerance:g})")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
