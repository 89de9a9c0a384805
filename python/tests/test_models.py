"""Models: export_model, Model.load, read-only views, round trip against h5py (an independent
reader of the HDF5 file), dict input, errors with the CLI's messages."""
import os

import h5py
import numpy as np
import pytest
import yaml

import sailsim
from conftest import GROUND_SAIL, run_tool

MODES = 6


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    out = str(tmp_path_factory.mktemp("export") / "ground.h5")
    model = sailsim.export_model(GROUND_SAIL, modes=MODES, out=out)
    return model, out


def test_export_writes_a_file_that_h5py_reads_identically(exported):
    model, out = exported
    assert model.modes == MODES and model.path == out
    loaded = sailsim.Model.load(out)
    with h5py.File(out, "r") as f:
        for name in ("omega", "zeta", "B_U", "B_Theta", "B_hat", "R", "Q_hat", "S_U", "S_Theta",
                     "S_b1_tip", "S_s1", "p_tip_B", "p_s1_B", "nodes", "triangles",
                     "triangle_quadrant", "boom_segments", "inertia", "area_first_moment"):
            ref = f[name][...]
            for m in (model, loaded):
                got = getattr(m, name)
                assert got.shape == ref.shape, name
                np.testing.assert_array_equal(got, ref, err_msg=name)
        np.testing.assert_array_equal(loaded.mode_shapes, f["Phi_nodes"][...])
        np.testing.assert_array_equal(model.mode_shapes, f["Phi_nodes"][...])
        assert loaded.mass == f["mass"][()]
        assert loaded.boom_length == f["boom_length"][()]
        assert loaded.vane_area == f["vane_area"][()]
        assert list(loaded.lateral_columns) == list(f["lateral_columns"][...])


def test_arrays_are_read_only_views_without_copies(exported):
    model, _ = exported
    a, b = model.mode_shapes, model.mode_shapes
    assert not a.flags.writeable
    assert a.ctypes.data == b.ctypes.data          # the same memory each time: no copy
    assert np.shares_memory(model.B_hat, model.B_hat)
    with pytest.raises(ValueError):
        a[0, 0, 0] = 1.0
    # The view keeps the model alive after the Model object is gone.
    m2 = sailsim.Model.load(model.path)
    phi = m2.mode_shapes
    ref = np.array(phi)
    del m2
    np.testing.assert_array_equal(phi, ref)


def test_model_invariants(exported):
    """Independent checks of the contract: R = (B_l B_l^T)^-1 B_l (Eq. 19) recomputed with
    NumPy, ascending positive omega, Hz = rad/s / 2 pi, symmetric J, truncation."""
    model, _ = exported
    Bl = model.B_Theta[:, model.lateral_columns]
    np.testing.assert_allclose(model.R, np.linalg.solve(Bl @ Bl.T, Bl), rtol=1e-9, atol=1e-15)
    assert np.all(np.diff(model.omega) >= 0) and np.all(model.omega > 0)
    np.testing.assert_allclose(model.frequencies_hz, model.omega / (2 * np.pi), rtol=1e-15)
    assert np.allclose(model.inertia, model.inertia.T)
    assert model.truncated(3).modes == 3
    np.testing.assert_array_equal(model.truncated(3).B_hat, model.B_hat[:3])


def test_export_from_dict_equals_export_from_file(exported):
    model, _ = exported
    with open(GROUND_SAIL) as f:
        d = yaml.safe_load(f)
    m = sailsim.export_model(d, modes=MODES)
    assert m.path == ""
    np.testing.assert_allclose(m.omega, model.omega, rtol=1e-12)
    np.testing.assert_allclose(m.mass, model.mass, rtol=1e-14)


def test_save_round_trip(exported, tmp_path):
    model, _ = exported
    p = str(tmp_path / "copy.h5")
    model.save(p)
    again = sailsim.Model.load(p)
    np.testing.assert_array_equal(again.B_hat, model.B_hat)
    np.testing.assert_array_equal(again.mode_shapes, model.mode_shapes)


def test_bad_sail_file_gives_the_cli_message(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("sail:\n  side: -5\n")
    cli = run_tool(["fem_export", "--sail", str(bad), "--modes", "3", "--out", str(tmp_path / "x.h5")])
    assert cli.returncode != 0
    prefix = "fem_export: error: "
    line = [l for l in cli.stderr.splitlines() if l.startswith(prefix)][0]
    with pytest.raises(ValueError) as e:
        sailsim.export_model(str(bad), modes=3, out=str(tmp_path / "y.h5"))
    assert str(e.value) == line[len(prefix):]
    assert "side" in str(e.value)
    assert not (tmp_path / "y.h5").exists()   # no partial output


def test_bad_dict_and_options():
    with pytest.raises(ValueError, match="side"):
        sailsim.export_model({"sail": {"side": -5}}, modes=3)
    with pytest.raises(ValueError, match="unknown key 'bogus'"):
        sailsim.export_model({"bogus": 1}, modes=3)
    with pytest.raises(ValueError, match="select 'best'"):
        sailsim.export_model(GROUND_SAIL, modes=3, select="best")
    with pytest.raises(ValueError, match="modes = 0"):
        sailsim.export_model(GROUND_SAIL, modes=0)


def test_load_errors(tmp_path):
    with pytest.raises(FileNotFoundError) as e:
        sailsim.Model.load(str(tmp_path / "missing.h5"))
    assert "missing.h5" in str(e.value)
    junk = tmp_path / "junk.h5"
    junk.write_text("not hdf5")
    with pytest.raises(OSError) as e:
        sailsim.Model.load(str(junk))
    assert "junk.h5" in str(e.value)
    cli = run_tool(["sail_analyze", "--model", str(junk), "--controller", "av1"])
    assert str(e.value) in cli.stderr   # the message sail_analyze prints
