#!/usr/bin/env python3
"""Worked example of docs/python.md: tune the attitude gain k for the fastest settling.

Short runs of a smaller maneuver than the paper's (to Euler (20, -20, -15) deg, 4 modes,
3000 s, attitude law), scipy.optimize.minimize_scalar over k, then a matplotlib figure.

    PYTHONPATH=build/python /usr/bin/python3 python/examples/tune_k.py \
        --model build/tests/scenario_paper_30.h5 --png docs/images/python_tune_k.png
"""
import argparse
import os

import matplotlib
matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt
import numpy as np
from scipy.optimize import minimize_scalar

import sailsim

HERE = os.path.dirname(os.path.abspath(__file__))
PAPER = os.path.join(HERE, "..", "..", "scenarios", "configs", "paper_maneuver.yaml")


def settling_time(result, threshold_deg=1.0):
    """[s] time after which the attitude error stays below threshold_deg (interpolated between
    samples); if it never does, the duration plus a penalty growing with the final error, so
    that the optimiser still sees which way is better."""
    t, e = result.time, result["att_error_deg"]
    above = np.nonzero(e > threshold_deg)[0]
    if len(above) == 0:
        return t[0]
    i = above[-1]
    if i == len(e) - 1:
        return t[-1] + 100.0 * (e[-1] - threshold_deg)
    # linear interpolation of the last downward crossing between samples i and i + 1
    return t[i] + (e[i] - threshold_deg) / (e[i] - e[i + 1]) * (t[i + 1] - t[i])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", required=True, help="modal model file (.h5), e.g. 30 modes of the paper sail")
    ap.add_argument("--png", default="tune_k.png")
    ap.add_argument("--bounds", type=float, nargs=2, default=(2.0, 10.0), help="[N m] k range")
    a = ap.parse_args()

    # model.sail cannot be removed by an override: build the scenario from the file's dict.
    import yaml
    with open(PAPER) as f:
        d = yaml.safe_load(f)
    d["model"] = {"file": os.path.abspath(a.model), "modes": 4}
    d["controllers"] = ["attitude"]
    d["attitude"]["target_euler_deg"] = [20, -20, -15]
    d["simulation"]["duration_s"] = 3000.0
    d["output"] = {"interval_s": 5.0, "plots": False, "states": False}
    base = sailsim.Scenario.from_dict(d)
    model = sailsim.Model.load(a.model)

    runs = {}

    def objective(k):
        r = sailsim.run(base.with_overrides({"gains.k": float(k)}), controller="attitude", model=model)
        runs[float(k)] = r
        ts = settling_time(r)
        print("k = %7.4f N m  ->  settling %8.1f s" % (k, ts), flush=True)
        return ts

    opt = minimize_scalar(objective, bounds=tuple(a.bounds), method="bounded",
                          options={"xatol": 0.1})
    k_best = float(opt.x)
    print("best k = %.3f N m, settling time %.1f s (%d runs)" % (k_best, opt.fun, opt.nfev))
    ref = runs.get(5.0) or sailsim.run(base.with_overrides({"gains.k": 5.0}), "attitude", model=model)
    best = runs[min(runs, key=lambda k: abs(k - k_best))]

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(9, 3.4), dpi=80)
    ax1.semilogy(ref.time, ref["att_error_deg"], label="k = 5 N m (paper)")
    ax1.semilogy(best.time, best["att_error_deg"], label="k = %.2f N m (tuned)" % k_best)
    ax1.axhline(1.0, color="grey", lw=0.8, ls="--")
    ax1.set_xlabel("time [s]")
    ax1.set_ylabel("attitude error [deg]")
    ax1.legend()
    ks = sorted(runs)
    ax2.plot(ks, [settling_time(runs[k]) for k in ks], "o-")
    ax2.axvline(k_best, color="grey", lw=0.8, ls="--")
    ax2.set_xlabel("k [N m]")
    ax2.set_ylabel("settling time to 1 deg [s]")
    ax2.set_title("minimize_scalar evaluations", fontsize=9)
    fig.tight_layout()
    fig.savefig(a.png)
    print("wrote", a.png)


if __name__ == "__main__":
    main()
