#!/usr/bin/python3
"""End-to-end test of `sail_render --gltf/--html` on the real paper sail:
1. writes a states.h5 (with h5py, from the documented schema) of the paper model: the sail
   turning 100 deg about a tilted axis while three modes ring;
2. runs sail_render --run ... --gltf --html, and --model ... --mode 7 --gltf;
3. validates both glTF files with gltf_check.py (independent reader; the run's morph targets
   and rotations against states.h5 and the model);
4. loads the viewer page in headless Chromium (software WebGL, SwiftShader) at #t=0 and #t=0.9
   (the hash sets the animation time and pauses it), takes screenshots and checks that the sail
   is drawn (membrane pixels: neither background nor grey) and that the picture changed.

usage: viewer_test.py --sail-render BIN --model MODEL.h5 --scratch DIR --checker gltf_check.py"""
import argparse
import os
import shutil
import tempfile
import subprocess
import sys

import h5py
import numpy as np
from PIL import Image

CHROMIUM = os.environ.get("SAIL_CHROMIUM", "/usr/bin/chromium")


def write_states(path, model_path, modes, frames=30):
    t = np.linspace(0.0, 580.0, frames)
    axis = np.array([0.6, -0.3, 0.74])
    axis /= np.linalg.norm(axis)
    ang = np.radians(100.0) * t / t[-1]
    q = np.zeros((frames, 7))
    q[:, 0] = np.cos(ang / 2)
    q[:, 1:4] = np.sin(ang / 2)[:, None] * axis
    q[:, 4:7] = 0.0
    eta = np.zeros((frames, modes))
    for k, (amp, w) in enumerate([(0.8, 0.05), (0.5, 0.11), (0.3, 0.02)]):
        eta[:, k] = amp * np.sin(w * t)
    with h5py.File(path, "w") as f:
        for name, data in [("time", t), ("q", q), ("u", np.zeros((frames, 6))), ("eta", eta),
                           ("eta_dot", np.zeros((frames, modes))), ("alpha", np.zeros((frames, 8)))]:
            shape = (None,) + data.shape[1:]
            f.create_dataset(name, data=data, maxshape=shape, chunks=True)
        f.attrs["model_file"] = model_path
        f.attrs["modes"] = np.int32(modes)
        f.attrs["controller"] = "demo"
        f.attrs["scenario"] = "viewer_test"
        f.attrs["schema_version"] = np.int32(1)


def run(cmd):
    print("+", " ".join(cmd), flush=True)
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=240)
    if r.returncode != 0:
        print(r.stdout)
        raise SystemExit(f"command failed with status {r.returncode}: {' '.join(cmd)}")
    return r.stdout


def screenshot(html, fraction, out, profile):
    if os.path.exists(out):
        os.remove(out)
    cmd = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
           "--no-first-run", "--disable-background-networking", "--disable-component-update",
           "--disable-sync", "--user-data-dir=" + profile, "--use-gl=swiftshader",
           "--enable-unsafe-swiftshader", "--window-size=800,600", "--hide-scrollbars",
           "--virtual-time-budget=20000", "--screenshot=" + out,
           "file://" + os.path.abspath(html) + f"#t={fraction}"]
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=120)
    if not os.path.exists(out):
        print(r.stdout)
        raise SystemExit("chromium wrote no screenshot")
    return np.asarray(Image.open(out).convert("RGB")).astype(int)


def membrane_mask(img):
    """Pixels of the viridis-coloured membranes: not the background (7, 10, 22) and not grey."""
    bg = np.array([7, 10, 22])
    not_bg = np.abs(img - bg).sum(axis=2) > 30
    chroma = img.max(axis=2) - img.min(axis=2)
    return not_bg & (chroma > 40)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sail-render", required=True)
    ap.add_argument("--model", required=True)
    ap.add_argument("--scratch", required=True)
    ap.add_argument("--checker", required=True)
    a = ap.parse_args()
    # A fresh folder per run inside the test's scratch folder (two suites in one build tree, or
    # ctest --repeat, never share it); removed when the test passes.
    os.makedirs(a.scratch, exist_ok=True)
    a.scratch = tempfile.mkdtemp(prefix="run-", dir=a.scratch)
    run_dir = os.path.join(a.scratch, "run")
    os.makedirs(run_dir)
    modes = 10
    write_states(os.path.join(run_dir, "states.h5"), os.path.abspath(a.model), modes)
    gltf = os.path.join(a.scratch, "run.gltf")
    html = os.path.join(a.scratch, "run.html")
    run([a.sail_render, "--run", run_dir, "--gltf", gltf, "--html", html, "--every", "2"])
    print(run([sys.executable, a.checker, gltf, "--states", os.path.join(run_dir, "states.h5"),
               "--model", a.model, "--every", "2"]))
    mode_gltf = os.path.join(a.scratch, "mode7.gltf")
    run([a.sail_render, "--model", a.model, "--mode", "7", "--gltf", mode_gltf, "--steps", "12"])
    print(run([sys.executable, a.checker, mode_gltf]))
    # Bad input: --html without --gltf is a usage error, nothing written.
    bad = subprocess.run([a.sail_render, "--run", run_dir, "--html", os.path.join(a.scratch, "x.html")],
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    assert bad.returncode == 2 and "--html needs --gltf" in bad.stdout, bad.stdout
    assert not os.path.exists(os.path.join(a.scratch, "x.html"))

    profile = os.path.join(a.scratch, "chromium-profile")
    img0 = screenshot(html, 0.0, os.path.join(a.scratch, "view_t0.png"), profile + "0")
    img1 = screenshot(html, 0.9, os.path.join(a.scratch, "view_t09.png"), profile + "1")
    m0, m1 = membrane_mask(img0), membrane_mask(img1)
    cover0, cover1 = m0.mean(), m1.mean()
    changed = (np.abs(img0 - img1).sum(axis=2) > 30).mean()
    print(f"browser: membrane pixels {100 * cover0:.1f} % at t = 0, {100 * cover1:.1f} % at "
          f"t = 0.9; {100 * changed:.1f} % of the pixels changed")
    ok = True
    for name, c in [("t = 0", cover0), ("t = 0.9", cover1)]:
        if c < 0.05:
            print(f"FAIL: the sail covers {100 * c:.2f} % of the page at {name} (< 5 %)")
            ok = False
    if changed < 0.02:
        print(f"FAIL: moving the time changed only {100 * changed:.2f} % of the pixels")
        ok = False
    # The slider and the play button are on the page.
    text = open(html, encoding="utf-8").read()
    for needle in ('id="slider"', 'id="play"', "OrbitControls", "GLTFLoader"):
        if needle not in text:
            print("FAIL: the page lacks", needle)
            ok = False
    if "http://" in text.split('<script type="application/json"')[0] or "src=\"http" in text:
        print("FAIL: the page loads something from the network")
        ok = False
    if ok:
        shutil.rmtree(a.scratch, ignore_errors=True)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
