#!/usr/bin/python3
"""End-to-end test of the 3-D view on the real 150 m paper sail (docs/render.md, "glTF 2.0 and
the HTML viewer"):
1. the run: the main job's out/paper_maneuver/av1 (--main-run) when it is there with its model,
   else a short real run of the paper maneuver with sail_run (av1, --duration, the fixture's
   100-mode model);
2. the README's command as written, `sail_render --run out/paper_maneuver/av1 --gltf run.gltf
   --html run.html`, in a folder where out/paper_maneuver/av1 is that run;
3. both files under the documented 50 MB; the exaggeration is the documented one (largest nodal
   displacement of every saved state as 3 % of the sail side, computed here with h5py) and the
   one of the PNG frames sail_render draws of the same run (a few frames, --every 2000);
4. gltf_check.py (independent reader: structure, morph targets = scale x Phi eta, vanes, attitude
   and chase-camera keys);
5. headless Chromium (software WebGL): at #t=0 and #t=0.6 the membranes cover >= 10 % of the
   800 x 600 page (the chase camera sees the face; the old Ground-fixed camera drew a dot), the
   picture changes, the legend bar is drawn with viridis colours; the colour range is the run's
   largest |w| over every saved state, symmetric about 0 (h5py);
6. the mode glTF and its page: the legend's labels are its range, and with WebGL turned off the
   page shows its message (read with --dump-dom, on this small page: the DOM of the run's page
   holds the whole glTF); a usage error.

usage: viewer_test.py --sail-render BIN --sail-run BIN --model MODEL.h5 --scenario YAML
                      --main-run DIR --scratch DIR --checker gltf_check.py"""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

import h5py
import numpy as np
from PIL import Image

CHROMIUM = os.environ.get("SAIL_CHROMIUM", "/usr/bin/chromium")
LIMIT = 50e6
README_COMMAND = ["--run", "out/paper_maneuver/av1", "--gltf", "run.gltf", "--html", "run.html"]


def run(cmd, cwd=None):
    print("+", " ".join(cmd), flush=True)
    t0 = time.time()
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                       timeout=280, cwd=cwd)
    if r.returncode != 0:
        print(r.stdout)
        raise SystemExit(f"command failed with status {r.returncode}: {' '.join(cmd)}")
    print(f"  ({time.time() - t0:.1f} s)")
    return r.stdout


def chromium(args, profile):
    cmd = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
           "--no-first-run", "--disable-background-networking", "--disable-component-update",
           "--disable-sync", "--user-data-dir=" + profile, "--window-size=800,600",
           "--hide-scrollbars", "--virtual-time-budget=20000"] + args
    return subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                          timeout=200)


def screenshot(html, fragment, out, profile):
    if os.path.exists(out):
        os.remove(out)
    t0 = time.time()
    r = chromium(["--use-gl=swiftshader", "--enable-unsafe-swiftshader", "--screenshot=" + out,
                  "file://" + os.path.abspath(html) + "#" + fragment], profile)
    if not os.path.exists(out):
        print(r.stdout, r.stderr)
        raise SystemExit("chromium wrote no screenshot")
    print(f"  screenshot #{fragment}: {time.time() - t0:.1f} s")
    return np.asarray(Image.open(out).convert("RGB")).astype(int)


def colourful(img):
    """Viridis-coloured pixels (membranes, legend bar): not the background and not grey."""
    bg = np.array([7, 10, 22])
    not_bg = np.abs(img - bg).sum(axis=2) > 30
    chroma = img.max(axis=2) - img.min(axis=2)
    return not_bg & (chroma > 40)


def the_run(a, scratch):
    """The main job's av1 run if it is there with its model, else a short real run."""
    states = os.path.join(a.main_run, "states.h5")
    if os.path.exists(states):
        with h5py.File(states, "r") as f:
            model = f.attrs["model_file"]
            model = model.decode() if isinstance(model, bytes) else str(model)
        if not os.path.isabs(model):
            model = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(
                os.path.abspath(a.main_run)))), model)
        if os.path.exists(model):
            print("the main job's run:", a.main_run)
            return os.path.abspath(a.main_run), model
        print("the main job's run names a model that is not there:", model)
    # The shipped scenario with the fixture's model file in place of its sail (a file of our own,
    # not --set: the meaning of model.* on the command line is the scenario layer's business).
    import yaml
    with open(a.scenario, encoding="utf-8") as f:
        config = yaml.safe_load(f)
    config["model"] = {"file": os.path.abspath(a.model), "modes": config["model"].get("modes", 100)}
    scenario = os.path.join(scratch, "paper_maneuver.yaml")
    with open(scenario, "w", encoding="utf-8") as f:
        yaml.safe_dump(config, f)
    out = os.path.join(scratch, "real")
    run([a.sail_run, scenario, "--out", out, "--duration", "600", "--set", "controllers=[av1]",
         "--set", "output.plots=false", "--no-render"])
    return os.path.join(out, "av1"), os.path.abspath(a.model)


def expected_scale_and_range(states, model):
    """The documented exaggeration (largest nodal |Phi eta| of every saved state as 3 % of the
    side sqrt(2) L) and the range of w over every saved state."""
    with h5py.File(model, "r") as f:
        phi = f["Phi_nodes"][:]
        boom = float(f["boom_length"][()])
    with h5py.File(states, "r") as f:
        eta = f["eta"][:]
    phi = phi[:, :, :eta.shape[1]].reshape(-1, eta.shape[1])  # row 3 i + k: node i, axis k
    peak, lo, hi = 0.0, 0.0, 0.0
    for i in range(0, len(eta), 500):
        d = (phi @ eta[i:i + 500].T).reshape(-1, 3, len(eta[i:i + 500]))
        peak = max(peak, np.linalg.norm(d, axis=1).max())
        lo, hi = min(lo, d[:, 2].min()), max(hi, d[:, 2].max())
    return 0.03 * np.sqrt(2) * boom / peak, (lo, hi)


def check_page_dom(html, extras, profile, fails):
    """The legend's labels and the no-WebGL message, read from the DOM (--dump-dom prints the
    whole page, the glTF too: done on the small page of a mode)."""
    dom = chromium(["--use-gl=swiftshader", "--enable-unsafe-swiftshader", "--dump-dom",
                    "file://" + os.path.abspath(html) + "#t=0"], profile + "d").stdout
    lo, hi = extras["wRange"]
    for label, v in (("legmax", hi), ("legmin", lo)):
        m = re.search(f'id="{label}"[^>]*>([^<]*)<', dom)
        if not m or abs(float(m.group(1)) - v) > 0.006 * abs(v):
            fails.append(f"legend label {label} is {m.group(1) if m else None}, expected {v:.3g}")
    nogl = chromium(["--disable-webgl", "--disable-3d-apis", "--dump-dom",
                     "file://" + os.path.abspath(html)], profile + "n").stdout
    if not re.search(r'id="nowebgl" style="display: block;?"', nogl) or \
            "sailsim viewer: no WebGL" not in nogl:
        fails.append("without WebGL the page does not show its message")
    else:
        print("browser: legend labels as the range; without WebGL the message is shown")


def check_browser(html, extras, scratch, fails):
    profile = os.path.join(scratch, "chromium-profile")
    imgs = [screenshot(html, f"t={t}", os.path.join(scratch, f"view_t{t}.png"), profile + str(k))
            for k, t in enumerate((0.0, 0.6))]
    h, w = imgs[0].shape[:2]
    for t, img in zip((0.0, 0.6), imgs):
        sail = colourful(img[: h - 50, : w - 140]).mean()   # without the legend and the bar
        legend = colourful(img[:, w - 140:]).sum()
        print(f"browser t = {t}: membranes {100 * sail:.1f} % of the page, legend "
              f"{legend} colour pixels")
        if sail < 0.10:
            fails.append(f"the sail covers {100 * sail:.2f} % of the page at t = {t} (< 10 %)")
        if legend < 2500:
            fails.append(f"no colour legend at t = {t} ({legend} colour pixels at the right)")
    changed = (np.abs(imgs[0] - imgs[1]).sum(axis=2) > 30).mean()
    print(f"browser: {100 * changed:.1f} % of the pixels changed from t = 0 to 0.6")
    if changed < 0.02:
        fails.append(f"moving the time changed only {100 * changed:.2f} % of the pixels")


def main():
    ap = argparse.ArgumentParser()
    for k in ("--sail-render", "--sail-run", "--model", "--scenario", "--main-run", "--scratch",
              "--checker"):
        ap.add_argument(k, required=True)
    a = ap.parse_args()
    a.sail_render, a.sail_run = os.path.abspath(a.sail_render), os.path.abspath(a.sail_run)
    os.makedirs(a.scratch, exist_ok=True)
    scratch = tempfile.mkdtemp(prefix="run-", dir=a.scratch)
    run_dir, model = the_run(a, scratch)
    work = os.path.join(scratch, "work")
    os.makedirs(os.path.join(work, "out", "paper_maneuver"))
    os.symlink(run_dir, os.path.join(work, "out", "paper_maneuver", "av1"))
    fails = []
    log = run([a.sail_render] + README_COMMAND, cwd=work)
    gltf, html = os.path.join(work, "run.gltf"), os.path.join(work, "run.html")
    for p in (gltf, html):
        size = os.path.getsize(p)
        print(f"{os.path.basename(p)}: {size / 1e6:.1f} MB")
        if size > LIMIT:
            fails.append(f"{p} is {size / 1e6:.1f} MB, over the {LIMIT / 1e6:.0f} MB limit")
    with open(gltf, encoding="utf-8") as f:
        extras = json.load(f)["asset"]["extras"]
    states = os.path.join(run_dir, "states.h5")
    want, w_range = expected_scale_and_range(states, model)
    w_range = (-max(abs(w_range[0]), abs(w_range[1])), max(abs(w_range[0]), abs(w_range[1])))
    if not np.allclose(extras["wRange"], w_range, rtol=1e-6, atol=0):
        fails.append(f"colour range {extras['wRange']} is not the run's w range {w_range}")
    frames_log = run([a.sail_render, "--run", run_dir, "--frames", os.path.join(scratch, "frames"),
                      "--every", "2000", "--no-mp4", "--width", "320", "--height", "180"])
    frames_scale = float(re.search(r"exaggeration x([0-9.eE+-]+)", frames_log).group(1))
    print(f"exaggeration: glTF {extras['exaggeration']:.6g}, PNG frames {frames_scale:.6g}, "
          f"expected {want:.6g}")
    if abs(extras["exaggeration"] / want - 1) > 1e-6 or abs(frames_scale / want - 1) > 1e-5:
        fails.append("the glTF's or the frames' exaggeration is not the run's")
    print(run([sys.executable, a.checker, gltf, "--states", states, "--model", model,
               "--every", str(extras["every"])]))
    check_browser(html, extras, scratch, fails)
    mode_gltf, mode_html = os.path.join(scratch, "mode7.gltf"), os.path.join(scratch, "mode7.html")
    run([a.sail_render, "--model", model, "--mode", "7", "--gltf", mode_gltf, "--html", mode_html,
         "--steps", "12"])
    print(run([sys.executable, a.checker, mode_gltf]))
    with open(mode_gltf, encoding="utf-8") as f:
        check_page_dom(mode_html, json.load(f)["asset"]["extras"],
                       os.path.join(scratch, "chromium-profile"), fails)
    bad = subprocess.run([a.sail_render, "--run", run_dir, "--html", os.path.join(scratch, "x.html")],
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if bad.returncode != 2 or "--html needs --gltf" not in bad.stdout or \
            os.path.exists(os.path.join(scratch, "x.html")):
        fails.append("--html without --gltf: " + bad.stdout)
    text = open(html, encoding="utf-8").read()
    if "src=\"http" in text or "OrbitControls" not in text:
        fails.append("the page loads from the network or lacks its controls")
    for f in fails:
        print("FAIL:", f)
    if not fails:
        shutil.rmtree(scratch, ignore_errors=True)
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
