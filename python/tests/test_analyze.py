"""analyze() returns what `sail_analyze --json` prints (same code: equal to 1e-12)."""
import json

import numpy as np
import pytest

import sailsim
from conftest import run_tool


def _compare(a, b, path=""):
    if isinstance(b, dict):
        assert set(a) == set(b), path
        for k in b:
            _compare(a[k], b[k], path + "." + k)
    elif isinstance(b, (int, float)) and not isinstance(b, bool):
        assert a == pytest.approx(b, rel=1e-12, abs=1e-14), path
    else:
        assert a == b, path


@pytest.mark.parametrize("controller,modes,extra", [("attitude", 10, {}), ("av1", 12, {"k": 3.0}),
                                                     ("av2", 8, {"k_v": 0.2})])
def test_analyze_equals_cli_json(paper_model_path, controller, modes, extra):
    args = ["sail_analyze", "--model", paper_model_path, "--controller", controller,
            "--modes", str(modes), "--json"]
    for k, v in extra.items():
        args += ["--" + k.replace("_", ""), str(v)]
    cli = run_tool(args)
    assert cli.returncode == 0, cli.stderr
    ref = json.loads(cli.stdout)
    got = sailsim.analyze(paper_model_path, controller, modes=modes, **extra)
    eig = got.pop("eigenvalues")
    ref_eig = np.array([complex(re, im) for re, im in ref.pop("eigenvalues")])
    assert eig.dtype == np.complex128 and eig.shape == (2 * (6 + modes),)
    np.testing.assert_allclose(eig, ref_eig, rtol=1e-12, atol=1e-14)
    _compare(got, ref)
    # Invariants: conjugate pairs, and max_real_all is the largest real part.
    assert np.allclose(np.sort_complex(eig), np.sort_complex(eig.conj()), atol=1e-12)
    assert got["max_real_all"] == pytest.approx(eig.real.max(), abs=1e-14)


def test_analyze_accepts_a_model_object(paper_model_path):
    m = sailsim.Model.load(paper_model_path)
    a = sailsim.analyze(m, "av1", modes=5, eigenvalues=False)
    assert a["modes"] == 5 and "eigenvalues" not in a


def test_analyze_errors(paper_model_path):
    with pytest.raises(ValueError, match="pid"):
        sailsim.analyze(paper_model_path, "pid")
    with pytest.raises(ValueError):
        sailsim.analyze(paper_model_path, "av1", modes=1000)
    with pytest.raises(ValueError):
        sailsim.analyze(paper_model_path, "av1", k=-1)
    with pytest.raises(FileNotFoundError):
        sailsim.analyze("/nonexistent/model.h5", "av1")
