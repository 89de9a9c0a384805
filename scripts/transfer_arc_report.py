#!/usr/bin/env python3
"""The flexible sail on its transfer arc against the point-mass ideal (issue 26 item 4;
docs/mission.md, "The flexible sail on the transfer").

Reads the runs of scenarios/configs/transfer_arc.yaml (<out>/<controller>/timeseries.csv and
summary.json) and the optimal profile the scenario steers by (the point-mass sail's optimal
trajectory: r, theta and the cone angle over time), and prints a Markdown table per controller:
the orbit's deviation from the ideal at the end of the arc (radius and along-track, km), and
from a point mass driven by the run's own recorded SRP force (a check of the coupled orbit), the
pointing error against the command (mean, RMS, 95th percentile, maximum), the flown cone angle
against the profile's, and the vane travel and seam flips per day. With --png it draws the cone
angle, the pointing error and the radius deviation over the arc.

Usage: transfer_arc_report.py OUT_DIR PROFILE_CSV [--png FILE]
(e.g. out/transfer_arc scenarios/configs/profiles/earth_mars_paper_sail.csv).
Needs Debian's python3-pandas (and python3-matplotlib for --png).
"""
import argparse
import json
import math
import os
import sys

import numpy as np
import pandas as pd

AU_KM = 1.495978707e8


def load_run(folder):
    ts = pd.read_csv(os.path.join(folder, "timeseries.csv"))
    with open(os.path.join(folder, "summary.json")) as f:
        summary = json.load(f)
    for col in ("r_AU", "cone_deg", "cmd_error_deg", "argp_deg", "nu_deg", "raan_deg"):
        if col not in ts.columns:
            sys.exit(f"{folder}/timeseries.csv: no column {col} (not a heliocentric run?)")
    # The polar angle of an orbit in the ecliptic: raan + argp + nu, unwrapped over the arc.
    theta = np.unwrap(np.radians(ts["raan_deg"] + ts["argp_deg"] + ts["nu_deg"]))
    ts["theta_deg"] = np.degrees(theta - theta[0])
    return ts, summary


MU = 1.32712440018e20
AU_M = 1.495978707e11


def point_mass_own_thrust(ts, mass, dt=600.0):
    """Radius [AU] and polar angle [deg] at the end of the arc of a planar point mass that starts
    on the circular 1 AU orbit and feels the run's own recorded net SRP force (thrust_I1/2_N,
    linearly interpolated between the samples) over \p mass: a check of the coupled orbit
    (the same force, integrated outside Simbody). RK4, step dt."""
    tt = ts["time_s"].to_numpy()
    f1, f2 = ts["thrust_I1_N"].to_numpy(), ts["thrust_I2_N"].to_numpy()

    def deriv(t, s):
        x, y, vx, vy = s
        r = math.hypot(x, y)
        ax = -MU * x / r ** 3 + np.interp(t, tt, f1) / mass
        ay = -MU * y / r ** 3 + np.interp(t, tt, f2) / mass
        return np.array([vx, vy, ax, ay])
    s = np.array([AU_M, 0.0, 0.0, math.sqrt(MU / AU_M)])
    t, theta = 0.0, [0.0]
    while t < tt[-1] - 1e-9:
        h = min(dt, tt[-1] - t)
        k1 = deriv(t, s)
        k2 = deriv(t + h / 2, s + h / 2 * k1)
        k3 = deriv(t + h / 2, s + h / 2 * k2)
        k4 = deriv(t + h, s + h * k3)
        s = s + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        t += h
        theta.append(math.atan2(s[1], s[0]))
    return math.hypot(s[0], s[1]) / AU_M, math.degrees(np.unwrap(theta)[-1])


def row_for(name, ts, summary, prof, mass):
    t = ts["time_s"].to_numpy()
    days = t[-1] / 86400.0
    r_ideal = np.interp(t, prof["time_s"], prof["r_AU"])
    th_ideal = np.interp(t, prof["time_s"], prof["theta_deg"])
    cone_ideal = np.interp(t, prof["time_s"], prof["cone_deg"])
    dr_km = (ts["r_AU"].to_numpy() - r_ideal) * AU_KM
    along_km = np.radians(ts["theta_deg"].to_numpy() - th_ideal) * r_ideal * AU_KM
    rc, thc = point_mass_own_thrust(ts, mass)
    dr_cos_km = (ts["r_AU"].to_numpy()[-1] - rc) * AU_KM
    along_cos_km = math.radians(ts["theta_deg"].to_numpy()[-1] - thc) * rc * AU_KM
    err = ts["cmd_error_deg"].to_numpy()
    act = summary.get("actuation", {}).get("total", {})
    travel = act.get("travel_deg", float("nan"))
    flips = act.get("seam_flips", float("nan"))
    return {
        "controller": name,
        "days": days,
        "dr_km": dr_km[-1],
        "along_km": along_km[-1],
        "dr_cos_km": dr_cos_km,
        "along_cos_km": along_cos_km,
        "err_mean": err.mean(),
        "err_rms": math.sqrt((err ** 2).mean()),
        "err_p95": np.percentile(err, 95),
        "err_max": err.max(),
        "cone_diff_max": np.abs(ts["cone_deg"].to_numpy() - cone_ideal).max(),
        "travel_per_day": travel / days,
        "flips_per_day": flips / days,
        "status": summary.get("status", "?"),
    }, (t, ts["cone_deg"].to_numpy(), cone_ideal, err, dr_km)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out_dir")
    ap.add_argument("profile")
    ap.add_argument("--png")
    ap.add_argument("--mass", type=float, default=390.537555,
                    help="the sail's mass [kg] (default: the paper sail's)")
    a = ap.parse_args()
    prof = pd.read_csv(a.profile)
    rows, series = [], {}
    for name in ("attitude", "av1", "av2"):
        folder = os.path.join(a.out_dir, name)
        if not os.path.exists(os.path.join(folder, "timeseries.csv")):
            continue
        ts, summary = load_run(folder)
        r, s = row_for(name, ts, summary, prof, a.mass)
        rows.append(r)
        series[name] = s
    if not rows:
        sys.exit(f"{a.out_dir}: no run of attitude, av1 or av2 with a timeseries.csv")
    print("| controller | days | Δr, along-track vs the ideal (cos²) [km] | vs a point mass with "
          "the run's own thrust [km] | pointing error mean / RMS / p95 / max [deg] | max cone vs "
          "profile [deg] | vane travel [deg/day] | seam flips [1/day] |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['controller']} | {r['days']:.1f} | {r['dr_km']:.0f}, {r['along_km']:.0f} | "
              f"{r['dr_cos_km']:.1f}, {r['along_cos_km']:.1f} | "
              f"{r['err_mean']:.4f} / {r['err_rms']:.4f} / {r['err_p95']:.4f} / "
              f"{r['err_max']:.4f} | {r['cone_diff_max']:.3f} | {r['travel_per_day']:.0f} | "
              f"{r['flips_per_day']:.2f} |")
    if a.png:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(3, 1, figsize=(9, 9), sharex=True)
        for name, (t, cone, cone_ideal, err, dr) in series.items():
            d = t / 86400.0
            ax[0].plot(d, cone, label=f"{name}: flown (normal -b3)")
            day = np.floor(d).astype(int)  # the largest error of each day (hourly steps)
            full = day < int(d[-1])  # whole days only (the last sample opens a new day)
            dmax = pd.Series(err[full]).groupby(day[full]).max()
            ax[1].semilogy(dmax.index + 0.5, np.maximum(dmax.values, 1e-6), "o-", ms=3,
                           label=f"{name}: daily max")
            ax[2].plot(d, dr, label=name)
        ax[0].plot(d, cone_ideal, "k--", label="optimal profile (point mass)")
        ax[0].set_ylabel("cone angle [deg]")
        ax[0].set_title("Paper sail on its minimum-time Earth-Mars transfer: the first days")
        ax[1].set_ylabel("normal vs command [deg]\n(largest of each day)")
        ax[2].set_ylabel("r − r_ideal [km]")
        ax[2].set_xlabel("time since departure [days]")
        for x in ax:
            x.grid(True, alpha=0.3)
            x.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=8)
        fig.tight_layout()
        fig.savefig(a.png + ".tmp.png", dpi=90)
        os.replace(a.png + ".tmp.png", a.png)
        print(f"figure: {a.png}")


if __name__ == "__main__":
    main()
