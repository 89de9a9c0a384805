#!/usr/bin/python3
"""Independent reader of the glTF 2.0 files of `sail_render --gltf` (no code shared with the
C++ writer): checks the structure against the glTF 2.0 specification (buffers, views,
accessors in bounds, min/max equal to the data, indices in range, morph target counts,
animation sampler lengths and increasing times, unit quaternions) and the content against an
independent computation from the run's states.h5 and the model file (h5py): every morph target
is exaggeration x Phi_nodes eta of its frame at the node the vertex sits on, the vanes are the
plugin's triangles at the saved vane angles, the rotation keys are the saved attitude
quaternions and the chase-frame keys the chase camera's rotation R(a, theta - g(theta)).

usage: gltf_check.py FILE.gltf [--states STATES.h5 --model MODEL.h5 --every K]
Exit 0 when every check passes; prints each failure and exits 1 otherwise."""
import base64
import json
import struct
import sys

import numpy as np

COMPONENT = {5120: ("b", 1), 5121: ("B", 1), 5122: ("h", 2), 5123: ("H", 2), 5125: ("I", 4),
             5126: ("f", 4)}
NCOMP = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}
failures = []


def check(cond, msg):
    if not cond:
        failures.append(msg)
    return cond


def load(path):
    with open(path, "rb") as f:
        doc = json.load(f)
    check(doc.get("asset", {}).get("version") == "2.0", "asset.version is not 2.0")
    buffers = []
    for i, b in enumerate(doc.get("buffers", [])):
        uri = b.get("uri", "")
        prefix = "data:application/octet-stream;base64,"
        check(uri.startswith(prefix), f"buffer {i}: not an embedded base64 data URI")
        data = base64.b64decode(uri[len(prefix):])
        check(len(data) == b["byteLength"],
              f"buffer {i}: byteLength {b['byteLength']} but {len(data)} bytes decoded")
        buffers.append(data)
    return doc, buffers


def accessor_data(doc, buffers, index):
    a = doc["accessors"][index]
    fmt, size = COMPONENT[a["componentType"]]
    n = NCOMP[a["type"]]
    view = doc["bufferViews"][a["bufferView"]]
    buf = buffers[view["buffer"]]
    check(view.get("byteOffset", 0) + view["byteLength"] <= len(buf),
          f"bufferView {a['bufferView']} runs past its buffer")
    start = view.get("byteOffset", 0) + a.get("byteOffset", 0)
    stride = view.get("byteStride", size * n)
    end = start + stride * (a["count"] - 1) + size * n
    check(a.get("byteOffset", 0) + stride * (a["count"] - 1) + size * n <= view["byteLength"],
          f"accessor {index} runs past its bufferView")
    check(start % size == 0, f"accessor {index}: offset {start} not aligned to {size}")
    raw = buf[start:end]
    out = np.empty((a["count"], n))
    for i in range(a["count"]):
        out[i] = struct.unpack_from("<" + fmt * n, raw, i * stride)
    if "min" in a or "max" in a:
        check(np.allclose(out.min(axis=0), a["min"], rtol=0, atol=1e-6 * (1 + abs(out).max())),
              f"accessor {index}: min {a['min']} but data min {out.min(axis=0).tolist()}")
        check(np.allclose(out.max(axis=0), a["max"], rtol=0, atol=1e-6 * (1 + abs(out).max())),
              f"accessor {index}: max {a['max']} but data max {out.max(axis=0).tolist()}")
    return out


def check_structure(doc, buffers):
    data = {}
    for i in range(len(doc.get("accessors", []))):
        data[i] = accessor_data(doc, buffers, i)
    sail = None
    for m, mesh in enumerate(doc["meshes"]):
        ntargets = None
        for p, prim in enumerate(mesh["primitives"]):
            attrs = prim["attributes"]
            check("POSITION" in attrs, f"mesh {m} primitive {p}: no POSITION")
            pos = doc["accessors"][attrs["POSITION"]]
            check("min" in pos and "max" in pos, f"mesh {m} primitive {p}: POSITION without min/max")
            for name, acc in attrs.items():
                check(doc["accessors"][acc]["count"] == pos["count"],
                      f"mesh {m} primitive {p}: {name} count differs from POSITION")
            if "indices" in prim:
                idx = data[prim["indices"]]
                check(idx.max() < pos["count"], f"mesh {m} primitive {p}: index out of range")
                per = {4: 3, 1: 2}.get(prim.get("mode", 4), 1)
                check(len(idx) % per == 0, f"mesh {m} primitive {p}: index count not a multiple of {per}")
            targets = prim.get("targets", [])
            if ntargets is None:
                ntargets = len(targets)
            check(len(targets) == ntargets, f"mesh {m}: primitives differ in morph target count")
            for t in targets:
                acc = doc["accessors"][t["POSITION"]]
                check(acc["count"] == pos["count"], f"mesh {m}: morph target count mismatch")
                check("min" in acc and "max" in acc, f"mesh {m}: morph POSITION without min/max")
        if "weights" in mesh:
            check(len(mesh["weights"]) == ntargets, f"mesh {m}: weights length != targets")
        if mesh.get("name") == "sail":
            sail = (m, ntargets)
    for a, anim in enumerate(doc.get("animations", [])):
        for s, smp in enumerate(anim["samplers"]):
            t = data[smp["input"]][:, 0]
            check(np.all(np.diff(t) > 0), f"animation {a} sampler {s}: input times not increasing")
            check("min" in doc["accessors"][smp["input"]], f"animation {a} sampler {s}: input without min/max")
        for c, ch in enumerate(anim["channels"]):
            smp = anim["samplers"][ch["sampler"]]
            nin = doc["accessors"][smp["input"]]["count"]
            nout = doc["accessors"][smp["output"]]["count"]
            path = ch["target"]["path"]
            if path == "rotation":
                check(nout == nin, f"animation {a}: rotation has {nout} keys for {nin} times")
                q = data[smp["output"]]
                check(np.allclose(np.linalg.norm(q, axis=1), 1, atol=1e-5), "rotation keys not unit")
            elif path == "weights":
                node = doc["nodes"][ch["target"]["node"]]
                nt = len(doc["meshes"][node["mesh"]]["primitives"][0].get("targets", []))
                check(nout == nin * nt, f"animation {a}: weights {nout} values for {nin} x {nt}")
    return data, sail


def rot(axis, angle):
    c, s = np.cos(angle), np.sin(angle)
    if axis == 0:
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def vane_triangles(tips, area, alpha):
    """The vanes as docs/render.md describes them: right angle at the tip, legs sqrt(2 A_v) at
    +-45 deg from the vane x axis, R_BV = R_BK R1(a1) R2(a2), R_BK columns (d, z x d, z)."""
    out = []
    leg = np.sqrt(2 * area)
    for i in range(4):
        d = tips[i] / np.linalg.norm(tips[i])
        z = np.array([0.0, 0.0, 1.0])
        r_bk = np.column_stack([d, np.cross(z, d), z])
        r_bv = r_bk @ rot(0, alpha[2 * i]) @ rot(1, alpha[2 * i + 1])
        a = r_bv @ (np.array([1.0, 1.0, 0.0]) / np.sqrt(2)) * leg
        b = r_bv @ (np.array([1.0, -1.0, 0.0]) / np.sqrt(2)) * leg
        out += [tips[i], tips[i] + a, tips[i] + b]
    return np.array(out)


def chase_quaternion(q, lag, max_tilt):
    """R_IF = R(a, theta - g(theta)), g = gMax tanh(c theta / gMax), as (x, y, z, w)."""
    w = np.clip(abs(q[0]), -1, 1)
    v = q[1:4] * (1 if q[0] >= 0 else -1)
    theta = 2 * np.arccos(w)
    if np.linalg.norm(v) < 1e-12:
        return np.array([0, 0, 0, 1.0])
    a = v / np.linalg.norm(v)
    phi = theta - max_tilt * np.tanh(lag * theta / max_tilt)
    return np.concatenate([a * np.sin(phi / 2), [np.cos(phi / 2)]])


def check_vanes(doc, data, mesh, scale, alpha, disp_of, tips, area, nodes):
    prim = mesh["primitives"][2]
    base = data[prim["attributes"]["POSITION"]]
    check(base.shape == (12, 3), f"vane primitive has {base.shape[0]} vertices, expected 12")
    tip_node = [int(np.argmin(((nodes - t) ** 2).sum(axis=1))) for t in tips]
    worst = 0.0
    for k in range(0, len(alpha), max(1, len(alpha) // 7)):
        want = vane_triangles(tips, area, alpha[k])
        disp = disp_of(k)
        for i in range(4):
            want[3 * i:3 * i + 3] += scale * disp[tip_node[i]]
        got = base + data[prim["targets"][k]["POSITION"]]
        worst = max(worst, np.abs(got - want).max())
    check(worst < 1e-3, f"vane vertices differ from the plugin's vanes by {worst:.3g} m")
    return worst


def check_content(doc, data, states_path, model_path, every):
    import h5py
    with h5py.File(states_path, "r") as f:
        q = f["q"][:][::every]
        eta = f["eta"][:][::every]
        times = f["time"][:][::every]
        alpha = f["alpha"][:][::every]
    with h5py.File(model_path, "r") as f:
        nodes = f["nodes"][:]
        phi = f["Phi_nodes"][:]  # (nodes, 3, N): row 3 i + k of Phi is node i, axis k
        tips = f["p_tip_B"][:]
        area = float(f["vane_area"][()])
    phi = phi.reshape(3 * nodes.shape[0], -1)[:, :eta.shape[1]]
    extras = doc["asset"]["extras"]
    scale = extras["exaggeration"]
    check(np.allclose(extras["simTime"], times), "extras.simTime differs from states.h5 time")
    mesh = next(m for m in doc["meshes"] if m["name"] == "sail")
    prim = mesh["primitives"][0]
    base = data[prim["attributes"]["POSITION"]]
    # The nodes each vertex sits on, by position (independent of the writer's numbering;
    # membrane and boom nodes may coincide, so every node at the vertex is a candidate).
    d2 = ((base[:, None, :] - nodes[None, :, :]) ** 2).sum(axis=2)
    check(np.sqrt(d2.min(axis=1)).max() < 1e-3, "a membrane vertex is not at a model node")
    cand = [np.nonzero(row < row.min() + 1e-8)[0] for row in d2]
    check(len(prim["targets"]) == len(times), "one morph target per saved frame expected")
    worst = 0.0
    for k in range(0, len(times), max(1, len(times) // 7)):
        disp = (phi @ eta[k]).reshape(-1, 3) * scale
        got = data[prim["targets"][k]["POSITION"]]
        err = max(min(np.abs(got[v] - disp[c]).max() for c in cs) for v, cs in enumerate(cand))
        worst = max(worst, err / max(1e-9, np.abs(disp).max()))
    check(worst < 1e-5, f"morph targets differ from scale x Phi eta by {worst:.3g} (relative)")
    vane_err = check_vanes(doc, data, mesh, scale, alpha,
                           lambda k: (phi @ eta[k]).reshape(-1, 3), tips, area, nodes)
    anim = doc["animations"][0]
    names = [n.get("name") for n in doc["nodes"]]
    cam = extras["camera"]
    for ch in anim["channels"]:
        if ch["target"]["path"] != "rotation":
            continue
        keys = data[anim["samplers"][ch["sampler"]]["output"]]
        if names[ch["target"]["node"]] == "sail":
            ref = np.column_stack([q[:, 1], q[:, 2], q[:, 3], q[:, 0]])
            what = "rotation keys differ from states.h5 quaternions"
        else:
            check(names[ch["target"]["node"]] == "chase_frame", "a rotation of an unknown node")
            qn = q[:, :4] / np.linalg.norm(q[:, :4], axis=1)[:, None]
            ref = np.array([chase_quaternion(r, cam["chaseLagFraction"],
                                             np.radians(cam["chaseMaxTiltDeg"])) for r in qn])
            what = "chase-frame keys differ from the chase camera's rotation"
        dots = np.abs((keys * ref).sum(axis=1)) / np.linalg.norm(ref, axis=1)
        check(np.all(dots > 1 - 1e-6), what)
    check("chase_frame" in names, "no chase_frame node")
    print(f"content: {len(times)} frames, morph targets match Phi eta to {worst:.2g}, "
          f"vanes to {vane_err:.2g} m")


def main():
    args = sys.argv[1:]
    if not args:
        print(__doc__)
        return 2
    path = args[0]
    opts = dict(zip(args[1::2], args[2::2]))
    doc, buffers = load(path)
    data, sail = check_structure(doc, buffers)
    check(sail is not None, "no mesh named 'sail'")
    if "--states" in opts:
        check_content(doc, data, opts["--states"], opts["--model"], int(opts.get("--every", "1")))
    for f in failures:
        print("FAIL:", f)
    print(f"{path}: {len(doc['accessors'])} accessors, {len(failures)} failures")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
