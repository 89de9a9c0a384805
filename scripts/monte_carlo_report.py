#!/usr/bin/env python3
"""Markdown tables of a collected study (study.json) for docs/monte_carlo.md.

usage: python3 scripts/monte_carlo_report.py out/paper_monte_carlo
Per grid point: completed/failed runs and median [5 %, 95 %] of each metric; then the paired
comparison of every grid point with the first (only samples where both runs completed).
"""
import json
import sys

METRICS = [
    ("final_attitude_error_deg", "final error [deg]", 1.0, "{:.4f}"),
    ("settling_time_s", "settling time [s] (runs that settled)", 1.0, "{:.0f}"),
    ("b1_tip_velocity_rms_m_s", "b1-tip RMS [mm/s]", 1e3, "{:.3f}"),
    ("s1_velocity_rms_m_s", "s1 RMS [mm/s]", 1e3, "{:.2f}"),
    ("mean_vane_rate_deg_s", "mean vane rate [deg/s]", 1.0, "{:.3g}"),
    ("peak_vane_rate_deg_s", "peak vane rate [deg/s]", 1.0, "{:.3g}"),
]


def cell(s, scale, fmt, completed=None):
    """median [p5, p95]; a metric that only some runs have (settling_time_s is null for a run
    that never settled) says of how many."""
    if s["n"] == 0:
        return "-" if not completed else "none of %d" % completed
    text = (fmt.format(s["p50"] * scale) + " [" + fmt.format(s["p5"] * scale) + ", " +
            fmt.format(s["p95"] * scale) + "]")
    if completed is not None and s["n"] < completed:
        text += " (%d of %d runs)" % (s["n"], completed)
    return text


def main():
    j = json.load(open(sys.argv[1].rstrip("/") + "/study.json"))
    print(f"{j['runs']} runs: {j['completed']} completed, {j['failed']} failed, "
          f"{j['missing']} not run.\n")
    print("| metric, median [5 %, 95 %] | " + " | ".join(
        f"`{g['label']}` ({g['completed']} runs)" for g in j["grid"]) + " |")
    print("|---|" + "---|" * len(j["grid"]))
    for key, label, scale, fmt in METRICS:
        print(f"| {label} | " + " | ".join(cell(g["metrics"][key], scale, fmt, g["completed"])
                                         for g in j["grid"]) + " |")
    print()
    print("Paired comparison (same samples, same seeds):\n")
    print("| metric | comparison | pairs | other smaller in | ratio other/ref, median [5 %, 95 %] | sign test p |")
    print("|---|---|---|---|---|---|")
    for p in j.get("paired", []):
        for key, label, scale, fmt in METRICS:
            m = p["metrics"][key]
            if m["pairs"] == 0:
                continue
            r = m["ratio_other_over_reference"]
            ratio = "-" if r["n"] == 0 else f"{r['p50']:.3f} [{r['p5']:.3f}, {r['p95']:.3f}]"
            frac = m["fraction_other_smaller"]
            print(f"| {label} | `{p['other']}` vs `{p['reference']}` | {m['pairs']} | "
                  f"{100 * frac:.1f} % | {ratio} | {m['sign_test_p_two_sided']:.2g} |")


if __name__ == "__main__":
    main()
