#!/usr/bin/env python3
"""An independent SciPy peer of sail_run for the uncontrolled modal sail (docs/performance.md,
"The SciPy peer").

It reads the modal model (model.h5 of fem_export) with h5py and integrates, with
scipy.integrate.solve_ivp, the equations of docs/theory.md section 6 written out again here,
in its own variables (no code of sailsim is used):

  rigid body (B: body frame at the CM, q maps B to I, Hamilton product, (w, x, y, z)):
    q' = 1/2 q (x) (0, w_B),  J w_B' = M_B - w_B x (J w_B),  p_I' = v_I,  m v_I' = R_IB F_B
  modes:   eta'' = -Omega^2 eta - 2 zeta Omega eta' + Q_hat t_B + B_hat f
  loads:   s_B = R_IB^T s_I;  membrane t_B = -P (s_B . x3) x3  (area, area_first_moment);
           vane i (frame K_i: x = d_i, z = x3, y = z x x), normal n = (sin a2, -sin a1 cos a2,
           cos a1 cos a2) in K_i, f_K = -2 P A_v (s_K . n)|s_K . n| n, s_K = R_BK^T s_B;
           F_B = area t_B + sum R_BK f_K,  M_B = area_first_moment x t_B + sum p_tip x R_BK f_K

The case is the paper's sail with no controller: the vanes held at their angles (0 by
default), the Sun along I x3 at P = 4.56e-6 Pa, an initial spin and an initial rate of every
mode (as the free_vibration scenario, with the Sun on). With --compare RUN_DIR it reads
sail_run's states.h5 of the same case and prints the differences at the output times, and
with --check it fails (exit 1) when they exceed the tolerances given.

With --sail-run BIN it first runs sail_run on benchmarks/peer/sun_spin.yaml with the same
model, modes and duration into --out DIR (no plots), compares with DIR/none, and prints the
speed ratio: the peer's CPU time over sail_run's (the whole process, and the integration alone
from its summary.json).

usage: modal_sail_peer.py MODEL.h5 [--modes N] [--duration S] [--rtol R]
           [--sail-run BIN --out DIR [--accuracy A] | --compare RUN_DIR] [--check]
           [--tol-attitude RAD] [--tol-rate REL] [--tol-modal REL]
"""
import argparse
import json
import os
import resource
import subprocess
import sys
import time

try:
    import h5py
    import numpy as np
    from scipy.integrate import solve_ivp
except ImportError as e:  # ctest: skipped (77) without Debian's python3-scipy/python3-h5py
    print(f"modal_sail_peer: {e} (apt-get install python3-scipy python3-h5py)", file=sys.stderr)
    sys.exit(77)

PRESSURE = 4.56e-6  # [Pa] the paper scenario's sun.pressure_Pa
SUN_I = np.array([0.0, 0.0, 1.0])


def load_model(path, modes):
    with h5py.File(path, "r") as f:
        m = {k: f[k][()] for k in ("omega", "zeta", "inertia", "mass", "Q_hat", "B_hat",
                                    "p_tip_B", "area", "area_first_moment", "vane_area")}
    n = len(m["omega"]) if modes is None else modes
    if not 0 <= n <= len(m["omega"]):
        sys.exit(f"modal_sail_peer: {path}: --modes {n} is outside [0, {len(m['omega'])}]")
    m["omega"], m["zeta"] = m["omega"][:n], (m["zeta"][:n] if len(m["zeta"]) else np.zeros(n))
    m["Q_hat"], m["B_hat"] = m["Q_hat"][:n], m["B_hat"][:n]
    m["n"] = n
    return m


def boom_frames():
    """R_BK of the four booms: columns K x = d_i, K y = K z x K x, K z = x3."""
    frames = []
    for d in ([1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0]):
        x, z = np.array(d, float), np.array([0.0, 0.0, 1.0])
        frames.append(np.column_stack([x, np.cross(z, x), z]))
    return np.array(frames)


def rotation(q):
    w, x, y, z = q / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def make_rhs(m, alpha):
    n, R_BK, J = m["n"], boom_frames(), m["inertia"]
    J_inv = np.linalg.inv(J)
    a1, a2 = alpha[0::2], alpha[1::2]
    normals = np.column_stack([np.sin(a2), -np.sin(a1) * np.cos(a2), np.cos(a1) * np.cos(a2)])
    w2, c = m["omega"] ** 2, 2 * m["zeta"] * m["omega"]
    QB = np.hstack([m["Q_hat"], m["B_hat"]])  # N x 15: (t_B, f of vanes 1..4)
    P, Av, area, afm = PRESSURE, m["vane_area"], m["area"], m["area_first_moment"]

    def rhs(_t, y):
        q, v, w = y[0:4], y[7:10], y[10:13]
        eta, etad = y[13:13 + n], y[13 + n:]
        R = rotation(q)
        s_B = R.T @ SUN_I
        t_B = np.array([0.0, 0.0, -P * s_B[2]])
        s_K = np.einsum("kji,j->ki", R_BK, s_B)  # R_BK^T s_B per vane
        cosines = np.einsum("ki,ki->k", s_K, normals)
        f_K = (-2 * P * Av * cosines * np.abs(cosines))[:, None] * normals
        f_B = np.einsum("kij,kj->ki", R_BK, f_K)
        F_B = area * t_B + f_B.sum(axis=0)
        M_B = np.cross(afm, t_B) + np.cross(m["p_tip_B"], f_B).sum(axis=0)
        dq = 0.5 * np.array([-q[1] * w[0] - q[2] * w[1] - q[3] * w[2],
                             q[0] * w[0] + q[2] * w[2] - q[3] * w[1],
                             q[0] * w[1] + q[3] * w[0] - q[1] * w[2],
                             q[0] * w[2] + q[1] * w[1] - q[2] * w[0]])
        dw = J_inv @ (M_B - np.cross(w, J @ w))
        loads = np.concatenate([t_B, f_K.ravel()])
        detad = -w2 * eta - c * etad + QB @ loads
        return np.concatenate([dq, v, R @ F_B / m["mass"], dw, etad, detad])

    return rhs


def simulate(m, duration, interval, rate_B, modal_rate, alpha, rtol):
    n = m["n"]
    y0 = np.zeros(13 + 2 * n)
    y0[0] = 1.0
    y0[10:13] = rate_B
    y0[13 + n:] = modal_rate
    times = np.arange(0.0, duration + 0.5 * interval, interval)
    start = time.process_time()
    sol = solve_ivp(make_rhs(m, alpha), (0.0, duration), y0, method="DOP853", t_eval=times,
                    rtol=rtol, atol=rtol * 1e-3)
    cpu = time.process_time() - start
    if not sol.success:
        sys.exit(f"modal_sail_peer: solve_ivp failed: {sol.message}")
    return sol, cpu


def compare(sol, m, run_dir):
    """Differences to sail_run's states.h5 at the common output times."""
    n = m["n"]
    with h5py.File(f"{run_dir}/states.h5", "r") as f:
        t, q, u = f["time"][()], f["q"][()], f["u"][()]
        eta, etad = f["eta"][()], f["eta_dot"][()]
    k = min(len(t), sol.y.shape[1])
    if not np.allclose(t[:k], sol.t[:k], rtol=0, atol=1e-9):
        sys.exit(f"modal_sail_peer: {run_dir}/states.h5: output times differ from the peer's")
    y = sol.y[:, :k]
    quat = y[0:4] / np.linalg.norm(y[0:4], axis=0)
    # [rad] angle of q_peer^-1 (x) q_sail: 2 atan2(|vector part|, |scalar part|) (no arccos
    # of a number near 1, whose rounding alone is 2e-8 rad)
    a, b = quat, q[:k, 0:4].T
    scalar = a[0] * b[0] + np.einsum("ik,ik->k", a[1:], b[1:])
    vector = a[0] * b[1:] - b[0] * a[1:] - np.cross(a[1:].T, b[1:].T).T
    att = 2 * np.arctan2(np.linalg.norm(vector, axis=0), np.abs(scalar))
    w_I = np.array([rotation(y[0:4, j]) @ y[10:13, j] for j in range(k)])  # Simbody's u: in I
    rate = (np.max(np.linalg.norm(w_I - u[:k, 0:3], axis=1)) /
            np.max(np.linalg.norm(u[:k, 0:3], axis=1)))
    modal = np.max(np.abs(y[13:13 + n].T - eta[:k])) / np.max(np.abs(eta[:k]))
    modal_rate = np.max(np.abs(y[13 + n:].T - etad[:k])) / np.max(np.abs(etad[:k]))
    vel = np.max(np.linalg.norm(y[7:10].T - u[:k, 3:6], axis=1)) / max(
        np.max(np.linalg.norm(u[:k, 3:6], axis=1)), 1e-300)
    return {"rows": k, "attitude_rad": float(att.max()), "rate_rel": float(rate),
            "eta_rel": float(modal), "eta_dot_rel": float(modal_rate),
            "cm_velocity_rel": float(vel)}


def run_sail_run(a, modes):
    """Runs sail_run on the peer's case; returns its (process CPU, integration wall) seconds."""
    scenario = os.path.join(os.path.dirname(os.path.abspath(__file__)), "sun_spin.yaml")
    rate = "[" + ", ".join(f"{w:.17g}" for w in a.rate_deg_s) + "]"
    argv = [a.sail_run, scenario, "--out", a.out, "--duration", f"{a.duration:.17g}",
            "--set", f"model.file={os.path.abspath(a.model)}", "--set", "model.sail=''",
            "--set", f"model.modes={modes}",
            "--set", f"output.interval_s={a.interval:.17g}", "--set", "output.plots=false",
            "--set", f"attitude.initial_rate_deg_s={rate}",
            "--set", f"dynamics.initial_modal_rate={a.modal_rate:.17g}",
            "--set", f"simulation.accuracy={a.accuracy:.17g}"]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    r = subprocess.run(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if r.returncode != 0:
        sys.exit(f"modal_sail_peer: {' '.join(argv)} failed ({r.returncode}): {r.stderr[-2000:]}")
    with open(os.path.join(a.out, "none", "summary.json")) as f:
        stats = json.load(f)["integrator_statistics"]["wall_time_s"]
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return cpu, stats["integration"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("model")
    ap.add_argument("--modes", type=int)
    ap.add_argument("--duration", type=float, default=2000.0)
    ap.add_argument("--interval", type=float, default=2.0)
    ap.add_argument("--rate-deg-s", type=float, nargs=3, default=[0.5, -1.0, 0.25])
    ap.add_argument("--modal-rate", type=float, default=0.01)
    ap.add_argument("--rtol", type=float, default=1e-10)
    ap.add_argument("--compare")
    ap.add_argument("--check", action="store_true")
    ap.add_argument("--tol-attitude", type=float, default=1e-6)
    ap.add_argument("--tol-rate", type=float, default=1e-5)
    ap.add_argument("--tol-modal", type=float, default=1e-4)
    ap.add_argument("--sail-run", help="sail_run executable: run the case first")
    ap.add_argument("--accuracy", type=float, default=1e-6, help="sail_run's simulation.accuracy")
    ap.add_argument("--out", help="with --sail-run: its output folder")
    a = ap.parse_args()
    if a.duration <= 0 or a.interval <= 0 or (a.sail_run and not a.out):
        print("modal_sail_peer: --duration and --interval must be > 0; --sail-run needs --out",
              file=sys.stderr)
        return 2
    m = load_model(a.model, a.modes)
    sail_cpu = run_sail_run(a, m["n"]) if a.sail_run else None
    if sail_cpu:
        a.compare = os.path.join(a.out, "none")
    sol, cpu = simulate(m, a.duration, a.interval, np.radians(a.rate_deg_s), a.modal_rate,
                        np.zeros(8), a.rtol)
    print(f"peer: {m['n']} modes, {a.duration:g} s, DOP853 rtol {a.rtol:g}: {sol.nfev} "
          f"evaluations, {cpu:.3f} s CPU")
    if sail_cpu:
        whole, integration = sail_cpu
        print(f"speed ratio peer/sail_run: {cpu / whole:.1f}x on the whole process "
              f"(sail_run {whole:.3f} s CPU), {cpu / integration:.1f}x on the integration "
              f"(sail_run {integration:.3f} s wall, summary.json)")
    if not a.compare:
        return 0
    d = compare(sol, m, a.compare)
    print("agreement with sail_run ({rows} rows): attitude {attitude_rad:.3e} rad, body rate "
          "{rate_rel:.3e}, eta {eta_rel:.3e}, eta_dot {eta_dot_rel:.3e}, CM velocity "
          "{cm_velocity_rel:.3e} (relative to the largest value)".format(**d))
    bad = [f"{k} = {d[k]:.3e} > {tol:g}" for k, tol in
           (("attitude_rad", a.tol_attitude), ("rate_rel", a.tol_rate), ("eta_rel", a.tol_modal),
            ("eta_dot_rel", a.tol_modal), ("cm_velocity_rel", a.tol_modal)) if not d[k] <= tol]
    if a.check and bad:
        print("modal_sail_peer: disagreement: " + "; ".join(bad), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
