#!/usr/bin/env python3
"""Per-call cost of a controller written in Python, against the built-in law.

Runs the paper maneuver (short, few modes) with the built-in `attitude` law and with the same
law as a Python callback, interleaved A/B/A/B (the machine may be loaded: only the back-to-back
difference is meaningful), and prints the extra wall time per 10 Hz callback and the ratio.

    PYTHONPATH=build/python /usr/bin/python3 python/examples/controller_overhead.py \
        --model build/tests/scenario_paper_30.h5 [--modes 8] [--duration 500] [--repeats 4]
"""
import argparse
import os
import statistics
import sys
import time

import sailsim


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", required=True, help="modal model file (.h5)")
    ap.add_argument("--modes", type=int, default=8)
    ap.add_argument("--duration", type=float, default=500.0, help="[s] simulated per run")
    ap.add_argument("--repeats", type=int, default=4)
    a = ap.parse_args()

    here = os.path.dirname(os.path.abspath(__file__))
    scen = os.path.join(here, "..", "..", "scenarios", "configs", "paper_maneuver.yaml")
    import yaml
    with open(scen) as f:
        d = yaml.safe_load(f)
    d["model"] = {"file": os.path.abspath(a.model), "modes": a.modes}
    d["simulation"]["duration_s"] = a.duration
    d["output"] = {"interval_s": 10.0, "plots": False, "states": False}
    s = sailsim.Scenario.from_dict(d)
    model = sailsim.Model.load(a.model)
    k, kp = s.k, s.k_prime
    calls = [0]

    def attitude(sensors):
        calls[0] += 1
        return sensors.R.T @ (-k * sensors.Ry - kp * sensors.Ry_dot)

    def timed(controller):
        # CPU time of this process (the run is single-threaded): far less sensitive to the other
        # processes on a loaded machine than wall time.
        t0 = time.process_time()
        r = sailsim.run(s, controller=controller, model=model)
        assert r.status == "completed", r.summary
        return time.process_time() - t0

    timed("attitude")  # warm-up (page cache, allocator)
    builtin, python = [], []
    for _ in range(a.repeats):
        builtin.append(timed("attitude"))
        calls[0] = 0
        python.append(timed(attitude))
    n = calls[0]
    diffs = [(p - b) / n * 1e6 for b, p in zip(builtin, python)]
    print("machine: %s load average %s (shared: only back-to-back differences count)"
          % (os.uname().nodename, " ".join("%.1f" % x for x in os.getloadavg())))
    print("runs: %d x (built-in, Python), %g s simulated, %d modes, %d callbacks per run"
          % (a.repeats, a.duration, a.modes, n))
    print("CPU time: built-in attitude median %.3f s, Python attitude median %.3f s, ratio %.3f"
          % (statistics.median(builtin), statistics.median(python),
             statistics.median(python) / statistics.median(builtin)))
    print("overhead per callback: median %.1f us (pairs: %s us)"
          % (statistics.median(diffs), ", ".join("%.1f" % x for x in diffs)))
    print("=> a 10 000 s maneuver at 10 Hz (100 000 callbacks) costs %.2f s more (target <= 2 s)"
          % (statistics.median(diffs) * 1e-6 * 1e5))
    # the pure Python cost of the law alone, for comparison
    sens = None

    def grab(x):
        nonlocal sens
        sens = x
        return [0.0] * 8
    sim = sailsim.Simulation(model, s, grab)
    sim.advance_to(0.05)   # the first update (t = 0) runs
    t0 = time.process_time()
    for _ in range(20000):
        attitude(sens)
    print("of which the law itself (attribute reads + NumPy) in Python: %.1f us per call"
          % ((time.process_time() - t0) / 20000 * 1e6))
    return 0


if __name__ == "__main__":
    sys.exit(main())
