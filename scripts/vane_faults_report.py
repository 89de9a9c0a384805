#!/usr/bin/env python3
"""Table and figure of a vane-fault study (studies/configs/vane_faults.yaml, docs/controllers.md
"Faults"): reads <study>/plan.json and every runs/*/result.json, prints a Markdown table (per
fault kind and time: how many of the 4 vanes' runs reach the target and damp, per controller,
and the worst final error) and draws <png> with gnuplot (final attitude error per case and
controller, log scale). Usage: vane_faults_report.py out/vane_faults docs/images/vane_faults.png
For studies/configs/vane_faults_monte_carlo.yaml: vane_faults_report.py --monte-carlo
out/vane_faults_monte_carlo (a table by controller and fault time).
"""
import json
import math
import os
import re
import subprocess
import sys
import tempfile


def load(study):
    plan = json.load(open(os.path.join(study, "plan.json")))
    keys = plan["value_keys"] if "value_keys" in plan else plan["grid_keys"]
    rows = []
    for r in plan["runs"]:
        vals = dict(zip(keys, r["values"]))
        path = os.path.join(study, r["dir"], "result.json")
        if not os.path.exists(path):
            continue
        res = json.load(open(path))
        m = res.get("metrics", {})
        f = vals.get("faults", "[]")
        kind = re.search(r"kind: (\w+)", f)
        vane = re.search(r"vane: (\d)", f)
        t = re.search(r"time_s: ([\d.]+)", f)
        rows.append({
            "controller": vals["controllers"],
            "kind": kind.group(1) if kind else "none",
            "vane": int(vane.group(1)) if vane else 0,
            "time": float(t.group(1)) if t else 0.0,
            "status": res.get("status"),
            "final": m.get("final_attitude_error_deg"),
            "reaches": m.get("fault_reaches_target"),
            "damps": m.get("fault_damps"),
            "ratio": m.get("fault_vibration_ratio"),
            "b1": m.get("b1_tip_velocity_rms_m_s"),
        })
    return rows


def table(rows):
    ctrls = ["attitude", "av1", "av2"]
    out = ["| fault | time [s] | " + " | ".join(
        f"{c}: target / damps / worst err [deg]" for c in ctrls) + " |",
           "|---|---|" + "---|" * len(ctrls)]
    none = {r["controller"]: r for r in rows if r["kind"] == "none"}
    out.append("| none (healthy) | - | " + " | ".join(
        f"final {none[c]['final']:.3f} deg, b1 RMS {1e3 * none[c]['b1']:.2f} mm/s"
        if c in none else "?" for c in ctrls) + " |")
    kinds = ["stuck", "stuck_at", "axis_stuck", "lost", "rate_dropout", "attitude_bias"]
    for k in kinds:
        for t in sorted({r["time"] for r in rows if r["kind"] == k}):
            cells = []
            for c in ctrls:
                sel = [r for r in rows if r["kind"] == k and r["time"] == t and r["controller"] == c]
                done = [r for r in sel if r["status"] == "completed"]
                n = len(sel)
                reach = sum(1 for r in done if r["reaches"] == 1.0)
                damp = sum(1 for r in done if r["damps"] == 1.0)
                worst = max((r["final"] for r in done if r["final"] is not None), default=math.nan)
                failed = n - len(done)
                cells.append(f"{reach}/{n} / {damp}/{n} / {worst:.3g}" +
                             (f" ({failed} failed)" if failed else ""))
            out.append(f"| {k} | {t:.0f} | " + " | ".join(cells) + " |")
    return "\n".join(out)


def figure(rows, png):
    ctrls = ["attitude", "av1", "av2"]
    cases = sorted({(r["kind"], r["time"], r["vane"]) for r in rows},
                   key=lambda x: (["none", "stuck", "stuck_at", "axis_stuck", "lost",
                                   "rate_dropout", "attitude_bias"].index(x[0]), x[1], x[2]))
    with tempfile.TemporaryDirectory() as d:
        data = os.path.join(d, "cases.dat")
        with open(data, "w") as f:
            for i, case in enumerate(cases):
                vals = []
                for c in ctrls:
                    sel = [r for r in rows if (r["kind"], r["time"], r["vane"]) == case
                           and r["controller"] == c and r["final"] is not None]
                    vals.append(max(sel[0]["final"], 1e-4) if sel else math.nan)
                label = case[0] if case[0] == "none" else \
                    f"{case[0]} {'v%d ' % case[2] if case[2] else ''}{case[1]:.0f}s"
                f.write(f"{i} \"{label}\" " + " ".join(f"{v:.6g}" for v in vals) + "\n")
        script = f"""set terminal pngcairo noenhanced size 1800,700 font 'Sans,9'
set output '{png}'
set title 'Vane and sensor faults on the paper maneuver (studies/configs/vane_faults.yaml, 20 modes, 1 Hz): final principal attitude error'
set logscale y
set ylabel 'final attitude error [deg]'
set grid ytics
set xtics rotate by 90 right font 'Sans,7'
set key top left
set arrow from graph 0, first 0.1 to graph 1, first 0.1 nohead dashtype 2 linecolor rgb '#444444'
set label 'target tolerance 0.1 deg' at graph 0.005, first 0.13 font 'Sans,8'
plot '{data}' using 1:3:xtic(2) with points pt 7 ps 1.2 title 'attitude', \\
     '' using 1:4 with points pt 5 ps 1.0 title 'av1', \\
     '' using 1:5 with points pt 9 ps 1.2 title 'av2'
"""
        subprocess.run(["gnuplot"], input=script.encode(), check=True)


def monte_carlo(study):
    """Per controller: how many dispersed stuck_at samples reach the target and damp, split by
    the fault time (before / after 5000 s), and the median final error."""
    plan = json.load(open(os.path.join(study, "plan.json")))
    keys = plan["value_keys"]
    out = ["| controller | fault before 5000 s: target / damps | after 5000 s: target / damps "
           "| median final error [deg] |", "|---|---|---|---|"]
    by = {}
    for r in plan["runs"]:
        vals = dict(zip(keys, r["values"]))
        path = os.path.join(study, r["dir"], "result.json")
        if not os.path.exists(path):
            continue
        res = json.load(open(path))
        if res.get("status") != "completed":
            continue
        m = res["metrics"]
        t = float(vals["faults.0.time_s"])
        by.setdefault(vals["controllers"], []).append((t, m))
    for c in ["attitude", "av1", "av2"]:
        runs = by.get(c, [])
        early = [m for t, m in runs if t < 5000]
        late = [m for t, m in runs if t >= 5000]
        cnt = lambda ms, k: sum(1 for m in ms if m.get(k) == 1.0)
        finals = sorted(m["final_attitude_error_deg"] for _, m in runs)
        med = finals[len(finals) // 2] if finals else math.nan
        out.append(f"| {c} | {cnt(early, 'fault_reaches_target')}/{len(early)} / "
                   f"{cnt(early, 'fault_damps')}/{len(early)} | "
                   f"{cnt(late, 'fault_reaches_target')}/{len(late)} / "
                   f"{cnt(late, 'fault_damps')}/{len(late)} | {med:.3g} |")
    return "\n".join(out)


def main():
    if len(sys.argv) == 3 and sys.argv[1] == "--monte-carlo":
        print(monte_carlo(sys.argv[2]))
        return
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    rows = load(sys.argv[1])
    print(table(rows))
    figure(rows, sys.argv[2])


if __name__ == "__main__":
    main()
