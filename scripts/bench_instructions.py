#!/usr/bin/env python3
"""Instructions per control interval (issue 28 item 4), counted by valgrind's callgrind.

Runs build/bin/bench_control_interval (benchmarks/scenarios: the paper maneuver through
sail::Simulation) under `valgrind --tool=callgrind`, collecting only inside
sail::Simulation::advanceTo and dumping after each call, so that each case of the benchmark
(none, tick, hold, the controller) has its own count. Every case is run for a short and a long
duration; the difference divided by the intervals between them is the cost of one 0.1 s
control interval, without the start (initialisation, first allocations, warm-up). The
controller's interval is split, by callgrind's inclusive costs, into
  realizations   SimTK::System::realize (every derivative evaluation of the integrator)
  force element  of which the sail's force element (sail::FlexibleSail::Impl: calcForce,
                 realizeDynamics, calcPotentialEnergy)
  controller     sail::CollocatedController::handleEvent (sensors, law, allocation, State)
  integrator     the rest: Simbody's integrator step (vector arithmetic, error norm) and its
                 event machinery
Instruction counts are deterministic (unlike times on a shared machine): the same binary on
the same input gives the same count.

usage: scripts/bench_instructions.py [--modes 20,100] [--controller av1]
           [--check] [--write-baseline] [--baseline REV [--baseline-dir DIR]]
           [--model FILE] [--no-build] [--build-prefix 'CMD ...']
  --no-build        use build/ as it is (and a baseline build that has the benchmark)
  --check           compare with benchmarks/baseline.json: exit 1 when the instructions per
                    interval of any mode count grew by more than 10 %
  --write-baseline  write the counts into benchmarks/baseline.json
  --baseline REV    also build revision REV (git archive into --baseline-dir, default
                    $TMPDIR/sail-bench-<REV>; only bench_control_interval, through that
                    revision's scripts/build.sh) and print both counts and their ratio
  --build-prefix    a command the builds are run through (e.g. 'nice -n 10')
"""
import argparse
import datetime
import json
import os
import pathlib
import re
import shlex
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
BASELINE_FILE = ROOT / "benchmarks" / "baseline.json"
TOLERANCE = 0.10  # --check fails above +10 %
SHORT_S, LONG_S, RATE_HZ = 2.0, 7.0, 10.0  # simulated seconds; the paper's 10 Hz updates
INTERVALS = (LONG_S - SHORT_S) * RATE_HZ
ADVANCE = "sail::Simulation::advanceTo(double)"
PARTS = {  # part: function-name patterns whose inclusive costs are summed
    "realizations": [r"^SimTK::System::realize\(SimTK::State const&, SimTK::Stage\) const$"],
    "force_element": [r"^sail::FlexibleSail::Impl::(calcForce|realizeDynamics|calcPotentialEnergy)\("],
    "controller": [r"^sail::CollocatedController::handleEvent\("],
}


def build(src, build_dir, targets, prefix, extra=()):
    env = dict(os.environ, BUILD_DIR=str(build_dir), BUILD_TARGETS=" ".join(targets))
    argv = prefix + ["bash", str(src / "scripts" / "build.sh"), *extra]
    print("building:", " ".join(argv), f"(BUILD_DIR={build_dir}, targets {' '.join(targets)})",
          file=sys.stderr, flush=True)
    subprocess.run(argv, check=True, env=env, cwd=src, stdout=subprocess.DEVNULL)


def baseline_tree(rev, directory, prefix, no_build):
    """git archive of REV into DIR/src (reused when DIR/REV names the same commit), built
    (with no_build only when its benchmark is missing)."""
    commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", rev + "^{commit}"], check=True,
                            capture_output=True, text=True).stdout.strip()
    d = pathlib.Path(directory or pathlib.Path(tempfile.gettempdir()) / f"sail-bench-{commit[:12]}")
    src, stamp = d / "src", d / "REV"
    if not (stamp.exists() and stamp.read_text().strip() == commit and src.is_dir()):
        src.mkdir(parents=True, exist_ok=True)
        archive = subprocess.Popen(["git", "-C", str(ROOT), "archive", commit], stdout=subprocess.PIPE)
        subprocess.run(["tar", "-x", "-C", str(src)], stdin=archive.stdout, check=True)
        if archive.wait() != 0:
            sys.exit(f"bench_instructions: git archive {commit} failed")
        stamp.write_text(commit + "\n")
    binary = d / "build" / "bin" / "bench_control_interval"
    if not (no_build and binary.exists()):
        build(src, d / "build", ["bench_control_interval"], prefix,
              ["-DSAIL_BUILD_TESTS=OFF", "-DSAIL_BUILD_PYTHON=OFF"])
    return commit, binary


def annotate(path):
    """{function: inclusive instructions} of one callgrind dump."""
    out = subprocess.run(["callgrind_annotate", "--inclusive=yes", "--threshold=100", str(path)],
                         check=True, capture_output=True, text=True).stdout
    costs = {}
    for line in out.splitlines():
        m = re.match(r"^\s*([\d,]+)\s+(?:\(\s*[\d.]+%\)\s+)?(?:\S*?:)?(.+?)(?: \[[^\]]*\])?$", line)
        if m and ":" in line:
            name = m.group(2)
            costs[name] = costs.get(name, 0) + int(m.group(1).replace(",", ""))
    return costs


def callgrind(binary, model, modes, duration, controller, workdir):
    """[(case, {function: inclusive})] for the cases of one benchmark run, in run order."""
    out = workdir / f"cg.{modes}.{duration:g}"
    argv = ["valgrind", "--tool=callgrind", "--callgrind-out-file=" + str(out),
            "--toggle-collect=" + ADVANCE, "--dump-after=" + ADVANCE, str(binary), str(model),
            "--modes", str(modes), "--duration", f"{duration:g}", "--controllers", controller,
            "--repeat", "1"]
    subprocess.run(argv, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    dumps = sorted(workdir.glob(out.name + ".*"), key=lambda p: int(p.suffix[1:]))
    cases = ["none", "tick", "hold", controller]
    if len(dumps) < len(cases):
        sys.exit(f"bench_instructions: {binary}: {len(dumps)} callgrind dumps, expected {len(cases)}")
    return list(zip(cases, (annotate(p) for p in dumps[: len(cases)])))


def part(costs, patterns):
    return sum(v for k, v in costs.items() if any(re.search(p, k) for p in patterns))


def per_interval(binary, model, modes, controller, workdir):
    """{case: instructions per interval} and the controller case's split."""
    short = dict(callgrind(binary, model, modes, SHORT_S, controller, workdir))
    long_ = dict(callgrind(binary, model, modes, LONG_S, controller, workdir))
    res = {}
    for case in long_:
        total = (part(long_[case], ["^" + re.escape(ADVANCE) + "$"]) -
                 part(short[case], ["^" + re.escape(ADVANCE) + "$"])) / INTERVALS
        res[case] = {"total": round(total)}
    split = {k: (part(long_[controller], p) - part(short[controller], p)) / INTERVALS
             for k, p in PARTS.items()}
    c = res[controller]
    c.update({k: round(v) for k, v in split.items()})
    c["integrator"] = round(c["total"] - split["realizations"] - split["controller"])
    return res


def measure(binary, model, modes_list, controller):
    if not pathlib.Path(binary).exists():
        sys.exit(f"bench_instructions: {binary} is missing (build bench_control_interval)")
    with tempfile.TemporaryDirectory(prefix="sail-callgrind-") as tmp:
        return {m: per_interval(binary, model, m, controller, pathlib.Path(tmp)) for m in modes_list}


def model_file(args, prefix):
    if args.model:
        return pathlib.Path(args.model)
    m = ROOT / "build" / "bench" / "paper_150m_100modes.h5"
    if not m.exists():
        if not args.no_build:
            build(ROOT, ROOT / "build", ["fem_export"], prefix)
        m.parent.mkdir(parents=True, exist_ok=True)
        r = subprocess.run([str(ROOT / "build" / "bin" / "fem_export"), "--sail",
                            str(ROOT / "fem_export" / "sails" / "paper_150m.yaml"), "--modes", "100",
                            "--out", str(m)], capture_output=True, text=True)
        if r.returncode != 0:
            sys.exit(f"bench_instructions: fem_export failed:\n{r.stderr}")
    return m


def print_table(title, res, controller):
    print(f"\n{title}: instructions per 0.1 s control interval (callgrind, "
          f"({LONG_S:g} s - {SHORT_S:g} s) / {INTERVALS:g} intervals)")
    print(f"  {'modes':>5} {'case':<9} {'total':>11} {'integrator':>11} {'realizations':>13} "
          f"{'(force el.)':>12} {'controller':>11}")
    for m, cases in res.items():
        for case, v in cases.items():
            cols = [f"{v[k]:>{w},}" if k in v else " " * w for k, w in
                    (("integrator", 11), ("realizations", 13), ("force_element", 12), ("controller", 11))]
            print(f"  {m:>5} {case:<9} {v['total']:>11,} " + " ".join(cols))
    print("  (none: per 0.1 s of simulated time, the integrator choosing its own steps; "
          "tick/hold: a no-op 10 Hz event / one rewriting the vane angles)")


def check(res, controller):
    base = json.loads(BASELINE_FILE.read_text())
    if base.get("controller") != controller:
        sys.exit(f"bench_instructions: {BASELINE_FILE} holds controller {base.get('controller')}")
    failed = False
    print(f"\ncheck against {BASELINE_FILE.relative_to(ROOT)} (commit {base.get('commit', '?')[:12]}):")
    for m, cases in res.items():
        b = base["instructions_per_interval"].get(m, {}).get("total")
        if b is None:
            sys.exit(f"bench_instructions: {BASELINE_FILE} has no count for {m} modes")
        ratio = cases[controller]["total"] / b
        verdict = "FAIL: more than +10 %" if ratio > 1 + TOLERANCE else "ok"
        if ratio < 1 - TOLERANCE:
            verdict += " (more than 10 % below: update the baseline with --write-baseline)"
        failed |= ratio > 1 + TOLERANCE
        print(f"  {m:>5} modes: {cases[controller]['total']:,} / {b:,} = {ratio:.3f}  {verdict}")
    return 1 if failed else 0


def write_baseline(res, controller):
    commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "HEAD"], capture_output=True,
                            text=True).stdout.strip()
    doc = {
        "what": "instructions per 0.1 s control interval of the paper maneuver (callgrind; "
                "scripts/bench_instructions.py; docs/performance.md); CI fails above +10 %",
        "controller": controller, "short_s": SHORT_S, "long_s": LONG_S, "commit": commit,
        "date": datetime.date.today().isoformat(),
        "instructions_per_interval": {m: cases[controller] for m, cases in res.items()},
    }
    BASELINE_FILE.write_text(json.dumps(doc, indent=2) + "\n")
    print(f"wrote {BASELINE_FILE.relative_to(ROOT)}")


def main():
    p = argparse.ArgumentParser(usage=__doc__.split("usage: ")[1])
    p.add_argument("--modes", default="20,100")
    p.add_argument("--controller", default="av1")
    p.add_argument("--check", action="store_true")
    p.add_argument("--write-baseline", action="store_true")
    p.add_argument("--baseline")
    p.add_argument("--baseline-dir")
    p.add_argument("--model")
    p.add_argument("--no-build", action="store_true")
    p.add_argument("--build-prefix", default="")
    args = p.parse_args()
    prefix = shlex.split(args.build_prefix)
    modes = args.modes.split(",")
    if not args.no_build:
        build(ROOT, ROOT / "build", ["bench_control_interval", "fem_export"], prefix)
    model = model_file(args, prefix)
    binary = ROOT / "build" / "bin" / "bench_control_interval"
    res = measure(binary, model, modes, args.controller)
    print_table("this tree", res, args.controller)
    if args.baseline:
        commit, old_binary = baseline_tree(args.baseline, args.baseline_dir, prefix, args.no_build)
        old = measure(old_binary, model, modes, args.controller)
        print_table(f"baseline {commit[:12]}", old, args.controller)
        print(f"\nratio this tree / {commit[:12]} ({args.controller}, instructions per interval):")
        for m in modes:
            n, o = res[m][args.controller], old[m][args.controller]
            print(f"  {m:>5} modes: " + ", ".join(
                f"{k} {n[k] / o[k]:.3f}" for k in ("total", "integrator", "realizations",
                                                    "force_element", "controller") if o.get(k)))
    if args.write_baseline:
        write_baseline(res, args.controller)
    return check(res, args.controller) if args.check else 0


if __name__ == "__main__":
    sys.exit(main())
