#!/usr/bin/python3
"""`sail_render --vtk` on the real 150 m paper sail, read back with meshio (Debian
python3-meshio) and, with --paraview, with ParaView's pvbatch (paraview_check.py):
1. writes a states.h5 of the paper model (h5py, the documented schema): the sail turning 70 deg
   about a tilted axis, three modes ringing, the vanes at varying angles;
2. sail_render --run DIR --vtk OUT --every 4 and --model M --mode 7 --vtk OUT;
3. the .pvd (xml.etree): one DataSet per 4th state, timestep = simulation time, files present;
4. each piece (meshio): the nodes, 3600 membrane triangles + 4 vanes, 120 boom lines; point data
   displacement = Phi eta and velocity = Phi eta_dot (h5py, numpy), the vane points at the
   plugin's triangles; cell data srp_pressure = P (s_B.z) on the membranes, 2 P (s.n)|s.n| on
   the vanes, 0 on the booms, with s_B = R_IB^T z from the saved quaternion;
5. the mode piece: displacement = column 7 of Phi.

usage: vtk_test.py --sail-render BIN --model MODEL.h5 --scratch DIR [--paraview CHECK.py]"""
import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET

import h5py
import meshio
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from gltf_check import rot, vane_triangles  # noqa: E402  (the independent vane geometry)

P = 4.56e-6


def write_states(path, model_path, modes, frames=13):
    t = np.linspace(0.0, 600.0, frames)
    axis = np.array([0.5, -0.4, 0.77])
    axis /= np.linalg.norm(axis)
    ang = np.radians(70.0) * t / t[-1]
    q = np.zeros((frames, 7))
    q[:, 0] = np.cos(ang / 2)
    q[:, 1:4] = np.sin(ang / 2)[:, None] * axis
    q[:, 4] = 0.01 * t
    eta = np.zeros((frames, modes))
    eta_dot = np.zeros((frames, modes))
    for k, (amp, w) in enumerate([(0.8, 0.05), (0.5, 0.11), (0.3, 0.02)]):
        eta[:, k] = amp * np.sin(w * t)
        eta_dot[:, k] = amp * w * np.cos(w * t)
    alpha = 0.6 * np.sin(np.outer(t / 300.0, np.arange(1, 9)))
    with h5py.File(path, "w") as f:
        for name, data in [("time", t), ("q", q), ("u", np.zeros((frames, 6))), ("eta", eta),
                           ("eta_dot", eta_dot), ("alpha", alpha)]:
            f.create_dataset(name, data=data, maxshape=(None,) + data.shape[1:], chunks=True)
        f.attrs["model_file"] = model_path
        f.attrs["modes"] = np.int32(modes)
        f.attrs["controller"] = "demo"
        f.attrs["scenario"] = "vtk_test"
        f.attrs["schema_version"] = np.int32(1)
    return t, q, eta, eta_dot, alpha


def quat_matrix(q):
    w, x, y, z = q / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def check_piece(path, k, model, states, fails):
    nodes, phi, tips, area = model
    t, q, eta, eta_dot, alpha = states
    m = meshio.read(path)
    n = len(nodes)
    # meshio splits the cells into blocks of one type: membranes, booms, vanes.
    blocks = [(c.type, len(c.data)) for c in m.cells]
    if blocks != [("triangle", 3600), ("line", 120), ("triangle", 4)]:
        fails.append(f"{path}: cells {blocks}")
        return None
    if not np.allclose(m.points[:n], nodes, rtol=0, atol=1e-12):
        fails.append(f"{path}: points are not the model's nodes")
    want_d = (phi @ eta[k]).reshape(-1, 3)
    want_v = (phi @ eta_dot[k]).reshape(-1, 3)
    got_d, got_v = m.point_data["displacement"], m.point_data["velocity"]
    err = max(np.abs(got_d[:n] - want_d).max() / max(1e-30, np.abs(want_d).max()),
              np.abs(got_v[:n] - want_v).max() / max(1e-30, np.abs(want_v).max()))
    if err > 1e-12:
        fails.append(f"{path}: displacement/velocity differ from Phi eta by {err:.3g} (relative)")
    vanes = vane_triangles(tips, area, alpha[k])
    if np.abs(m.points[n:] - vanes).max() > 1e-9:
        fails.append(f"{path}: vane points differ from the plugin's vanes")
    s_b = quat_matrix(q[k, :4]).T @ np.array([0, 0, 1.0])
    part = np.concatenate([np.ravel(d) for d in m.cell_data["part"]])
    mem_p, boom_p, vane_p = (np.ravel(d) for d in m.cell_data["srp_pressure"])
    want_v_p = []
    for i in range(4):
        d = tips[i] / np.linalg.norm(tips[i])
        r_bk = np.column_stack([d, np.cross([0, 0, 1.0], d), [0, 0, 1.0]])
        nrm = r_bk @ rot(0, alpha[k, 2 * i]) @ rot(1, alpha[k, 2 * i + 1]) @ np.array([0, 0, 1.0])
        c = s_b @ nrm
        want_v_p.append(2 * P * c * abs(c))
    ok = (np.allclose(mem_p, P * s_b[2], rtol=1e-12, atol=0) and
          np.allclose(vane_p, want_v_p, rtol=1e-10, atol=1e-20) and np.all(boom_p == 0) and
          part.astype(int).tolist() == [0] * 3600 + [1] * 120 + [2] * 4)
    if not ok:
        fails.append(f"{path}: srp_pressure/part wrong (membranes {mem_p[0]:.6g} vs "
                     f"{P * s_b[2]:.6g} Pa, vanes {vane_p} vs {want_v_p})")
    if abs(float(m.field_data["time"][0]) - t[k]) > 1e-9:
        fails.append(f"{path}: field time {m.field_data['time']} != {t[k]}")
    return want_d, np.concatenate([mem_p, boom_p, vane_p])


def check_paraview(script, pvd, mode_vtu, scratch, want_t, last, mode_d, n, fails):
    """pvbatch (under xvfb-run: Debian's ParaView renders through X) reads the files; its values
    must equal what meshio and numpy found, and its picture must show the sail."""
    import json
    report = os.path.join(scratch, "paraview.json")
    # A display number of its own (-n): several X servers of other jobs may be starting at once.
    r = subprocess.run(["xvfb-run", "-a", "-n", str(100 + os.getpid() % 800), "-s",
                        "-screen 0 1024x768x24", "pvbatch", script, pvd,
                        mode_vtu, os.path.join(scratch, "paraview"), report],
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=300)
    print(r.stdout[-3000:])
    if r.returncode != 0 or not os.path.exists(report):
        fails.append(f"pvbatch failed (status {r.returncode})")
        return
    got = json.load(open(report))
    want_d, tri_p = last
    checks = [
        ("timesteps", np.allclose(got["times"], want_t, rtol=0, atol=1e-9)),
        ("points", got["points"] == n + 12), ("cells", got["cells"] == 3604 + 120),
        ("displacement at the last step",
         np.allclose(got["last_displacement"][:n], want_d, rtol=0, atol=1e-12 * abs(want_d).max())),
        ("srp_pressure at the last step", np.allclose(got["last_srp_pressure"], tri_p, rtol=1e-12)),
        ("mode displacement", np.allclose(got["mode_displacement"][:n], mode_d, atol=1e-14)),
        ("run picture shows the sail", got["run_cover"] > 0.05),
        ("mode picture shows the sail", got["mode_cover"] > 0.05)]
    for what, ok in checks:
        if not ok:
            fails.append("ParaView: " + what)
    print(f"ParaView {got['version']}: {len(got['times'])} timesteps; sail covers "
          f"{100 * got['run_cover']:.1f} % (run) and {100 * got['mode_cover']:.1f} % (mode) "
          f"of its pictures")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sail-render", required=True)
    ap.add_argument("--model", required=True)
    ap.add_argument("--scratch", required=True)
    ap.add_argument("--paraview", help="paraview_check.py: also load the files in pvbatch")
    a = ap.parse_args()
    os.makedirs(a.scratch, exist_ok=True)
    scratch = tempfile.mkdtemp(prefix="run-", dir=a.scratch)
    run_dir = os.path.join(scratch, "demo")
    os.makedirs(run_dir)
    modes = 10
    states = write_states(os.path.join(run_dir, "states.h5"), os.path.abspath(a.model), modes)
    with h5py.File(a.model, "r") as f:
        nodes = f["nodes"][:]
        phi_all = f["Phi_nodes"][:].reshape(3 * len(nodes), -1)
        model = (nodes, phi_all[:, :modes], f["p_tip_B"][:], float(f["vane_area"][()]))
    out = os.path.join(scratch, "vtk")
    for cmd in (["--run", run_dir, "--vtk", out, "--every", "4"],
                ["--model", a.model, "--mode", "7", "--vtk", out]):
        r = subprocess.run([a.sail_render] + cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                           text=True, timeout=120)
        print("+ sail_render", " ".join(cmd), "\n" + r.stdout)
        if r.returncode != 0:
            return 1
    fails = []
    # Usage errors: exit 2, nothing written.
    bad_out = os.path.join(scratch, "bad")
    for cmd, needle in ((["--run", run_dir, "--vtk", bad_out, "--every", "0"], "--every"),
                        (["--model", a.model, "--vtk", bad_out], "--mode")):
        r = subprocess.run([a.sail_render] + cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                           text=True, timeout=60)
        if r.returncode != 2 or needle not in r.stdout or os.path.exists(bad_out):
            fails.append(f"sail_render {' '.join(cmd)}: status {r.returncode}, {r.stdout!r}")
    pvd = os.path.join(out, "demo.pvd")
    sets = ET.parse(pvd).getroot().find("Collection").findall("DataSet")
    want_t = states[0][::4]
    if [float(d.get("timestep")) for d in sets] != want_t.tolist():
        fails.append(f"{pvd}: timesteps {[d.get('timestep') for d in sets]} != {want_t}")
    last = None
    for k, d in enumerate(sets):
        last = check_piece(os.path.join(out, d.get("file")), 4 * k, model, states, fails)
    stem = os.path.splitext(os.path.basename(a.model))[0]
    mode = meshio.read(os.path.join(out, f"{stem}_mode7.vtu"))
    if not np.allclose(mode.point_data["displacement"][:len(nodes)],
                       phi_all[:, 6].reshape(-1, 3), rtol=0, atol=1e-14):
        fails.append("the mode piece's displacement is not column 7 of Phi")
    print(f"meshio: {len(sets)} pieces and the mode checked")
    if a.paraview and last is not None:
        check_paraview(a.paraview, pvd, os.path.join(out, f"{stem}_mode7.vtu"), scratch,
                       want_t, last, phi_all[:, 6].reshape(-1, 3), len(nodes), fails)
    for f in fails:
        print("FAIL:", f)
    if not fails:
        shutil.rmtree(scratch, ignore_errors=True)
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
