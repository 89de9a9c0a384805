"""Reads a model file written by write_sample_model with h5py and checks what a Python user sees:
the dataset list, shapes as docs/theory.md section 5 writes them, dtypes, units, the schema version,
index-coded elements (row-major storage) and R against the paper's Eq. 19.

usage: check_h5py.py <write_sample_model executable> <output.h5>
Exit code 77 (ctest SKIP_RETURN_CODE) when h5py or numpy is not installed.
"""
import math
import subprocess
import sys

try:
    import h5py
    import numpy as np
except ImportError as e:  # the check needs Debian's python3-h5py
    print(f"skipped: {e}")
    sys.exit(77)

exe, path = sys.argv[1], sys.argv[2]
subprocess.run([exe, path], check=True)

N, NODES, T, S = 5, 9, 4, 8
L = 150 / math.sqrt(2)
SHAPES = {
    "mass": (), "inertia": (3, 3), "omega": (N,), "zeta": (N,), "mode_character": (N,),
    "B_U": (3, 12), "B_Theta": (3, 12), "B_hat": (N, 12), "lateral_columns": (8,),
    "R": (3, 8), "Q_hat": (N, 3), "area": (), "area_first_moment": (3,),
    "S_U": (3, N), "S_Theta": (3, N), "S_b1_tip": (3, N), "S_s1": (3, N),
    "p_tip_B": (4, 3), "p_s1_B": (3,), "boom_length": (), "vane_area": (),
    "nodes": (NODES, 3), "Phi_nodes": (NODES, 3, N), "triangles": (T, 3),
    "triangle_quadrant": (T,), "boom_segments": (S, 2), "sail_parameters": (),
}
INTEGER = {"lateral_columns", "triangles", "triangle_quadrant", "boom_segments"}

with h5py.File(path, "r") as f:
    assert f.attrs["schema_version"] == 1, f.attrs["schema_version"]
    for a in ("software", "created_utc", "source_file", "options", "description"):
        assert isinstance(f.attrs[a], bytes), a  # fixed-length UTF-8: .decode() gives str
        f.attrs[a].decode("utf-8")
    assert set(f.keys()) == set(SHAPES), sorted(set(f.keys()) ^ set(SHAPES))
    for name, shape in SHAPES.items():
        ds = f[name]
        assert ds.shape == shape, (name, ds.shape, shape)
        assert isinstance(ds.attrs["units"], bytes), name
        if name in INTEGER:
            assert ds.dtype == np.int32, (name, ds.dtype)
        elif name not in ("mode_character", "sail_parameters"):
            assert ds.dtype == np.float64, (name, ds.dtype)
    assert f["omega"].attrs["units"].decode() == "rad/s"
    assert h5py.check_string_dtype(f["mode_character"].dtype).encoding == "utf-8"
    assert f["mass"][()] == 390.5376

    B_hat = f["B_hat"][...]
    r, c = np.indices(B_hat.shape)
    assert np.array_equal(B_hat, 100.0 * r + c + 0.5), "B_hat is not row-major"
    phi = f["Phi_nodes"][...]
    i, k, j = np.indices(phi.shape)
    assert np.array_equal(phi, 10000.0 * i + 100.0 * k + j), "Phi_nodes is not (nodes, 3, N)"

    lat = f["lateral_columns"][...]
    assert list(lat) == [1, 2, 4, 5, 7, 8, 10, 11], lat
    pattern = np.array([[0, 0, 0, 1, 0, 0, 0, -1], [0, -1, 0, 0, 0, 1, 0, 0], [1, 0, 1, 0, 1, 0, 1, 0]])
    assert np.allclose(f["B_Theta"][:, lat], L * pattern, rtol=0, atol=1e-12 * L)
    eq19 = np.array([[0, 0, 0, 2, 0, 0, 0, -2], [0, -2, 0, 0, 0, 2, 0, 0], [1, 0, 1, 0, 1, 0, 1, 0]]) / (4 * L)
    assert np.allclose(f["R"][...], eq19, rtol=0, atol=1e-15), f["R"][...]
    assert np.array_equal(f["p_tip_B"][1], [0.0, L, 0.0]), f["p_tip_B"][1]  # vane 2 on +x2
    J = f["inertia"][...]
    assert np.array_equal(J, J.T) and J[0, 1] == 12.5 and J[0, 2] == -3.25
    assert list(f["triangles"][0]) == [0, 1, 2] and list(f["triangle_quadrant"][...]) == [1, 2, 3, 4]
    modes = list(f["mode_character"].asstr()[...])
    assert modes[0] == "boom out-of-plane", modes
    params = f["sail_parameters"].asstr()[()]
    assert "2.5 \u00b5m" in params, params
print(f"ok: {path} reads as specified with h5py {h5py.__version__}")
