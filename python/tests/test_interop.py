"""A run's files read by the tools people use on them: timeseries.csv by a plain
pandas.read_csv and by Octave's csvread (no comment lines to skip), model.h5 and states.h5 by
Octave (Debian 12's Octave 7 has no h5read, MATLAB's function; its load -hdf5 reads the
named numeric datasets), checked against the same numbers read by sailsim and h5py."""
import json
import shutil
import subprocess

import h5py
import numpy as np
import pandas as pd
import pytest

import sailsim
from test_run import short_paper_scenario


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory, paper_model_path):
    tmp = tmp_path_factory.mktemp("interop")
    path = short_paper_scenario(tmp, paper_model_path, modes=4, duration=10.0)
    res = sailsim.run(path, controller="av1", out=tmp / "out", states=True)
    assert res.status == "completed", res.summary.get("reason")
    return tmp / "out" / "av1", res


def test_timeseries_csv_reads_with_plain_pandas(run_dir):
    d, res = run_dir
    text = (d / "timeseries.csv").read_text()
    assert not any(line.startswith("#") for line in text.splitlines())
    df = pd.read_csv(d / "timeseries.csv")
    assert list(df.columns) == res.columns and len(df) == len(res) == 6  # 10 s every 2 s
    # pandas' default (fast) float parser may be off by one unit in the last place.
    np.testing.assert_allclose(df.to_numpy(), res.data, rtol=1e-15, atol=0)
    # What the comment lines said is in summary.json.
    summary = json.loads((d / "summary.json").read_text())
    assert summary["timeseries"]["columns"] == len(res.columns)
    assert any("att_error" in n for n in summary["timeseries"]["notes"])
    assert res.comments == summary["timeseries"]["notes"]
    assert summary["software"]["version"] == sailsim.__version__


def test_software_version_and_clean_namespace():
    assert sailsim.__version__.count(".") == 2
    assert isinstance(sailsim.git_revision, str) and sailsim.git_revision
    for name in ("os", "shutil", "tempfile"):
        assert not hasattr(sailsim, name), name


def octave(script):
    exe = shutil.which("octave-cli") or shutil.which("octave")
    assert exe, "octave not found (Debian package octave; bash scripts/install_deps.sh)"
    r = subprocess.run([exe, "--no-gui", "--norc", "--quiet", "--no-window-system", "--eval",
                        script], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr + r.stdout
    return r.stdout


def test_octave_reads_timeseries_model_and_states(run_dir, paper_model_path):
    d, res = run_dir
    # csvread skips the header row (row offset 1). load -hdf5 gives the datasets transposed
    # (Octave is column-major): a (rows, cols) HDF5 dataset reads as cols x rows.
    out = octave(
        "M = csvread('%s', 1, 0); printf('csv %%d %%d %%.10g\\n', rows(M), columns(M), M(end, 1));"
        "S = load('-hdf5', '%s', 'omega', 'B_hat');"
        "printf('omega %%d %%.17g\\n', numel(S.omega), S.omega(end));"
        "printf('bhat %%d %%d %%.17g\\n', rows(S.B_hat), columns(S.B_hat), S.B_hat(end, 1));"
        "H = load('-hdf5', '%s', 'time', 'q');"
        "printf('states %%d %%.10g %%d %%d %%.17g\\n', numel(H.time), H.time(end), rows(H.q),"
        " columns(H.q), H.q(1, end));"
        % (d / "timeseries.csv", paper_model_path, d / "states.h5"))
    fields = {line.split()[0]: line.split()[1:] for line in out.splitlines()
              if line.split() and line.split()[0] in ("csv", "omega", "bhat", "states")}
    assert int(fields["csv"][0]) == len(res) and int(fields["csv"][1]) == len(res.columns)
    assert float(fields["csv"][2]) == res.time[-1]
    with h5py.File(paper_model_path, "r") as f:
        omega, b_hat = np.asarray(f["omega"]).ravel(), np.asarray(f["B_hat"])
    assert int(fields["omega"][0]) == omega.size
    assert float(fields["omega"][1]) == omega[-1]          # %.17g: every bit
    assert (int(fields["bhat"][0]), int(fields["bhat"][1])) == (b_hat.shape[1], b_hat.shape[0])
    assert float(fields["bhat"][2]) == b_hat[0, -1]
    with h5py.File(d / "states.h5", "r") as f:
        t, q = np.asarray(f["time"]), np.asarray(f["q"])
    assert int(fields["states"][0]) == t.size and float(fields["states"][1]) == t[-1]
    assert (int(fields["states"][2]), int(fields["states"][3])) == (q.shape[1], q.shape[0])
    assert float(fields["states"][4]) == q[-1, 0]
