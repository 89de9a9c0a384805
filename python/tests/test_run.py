"""sailsim.run and read_run: the paper maneuver (short, few modes) from Python equals sail_run's."""
import json
import os

import numpy as np
import pytest
import yaml

import sailsim
from conftest import PAPER_SCENARIO, run_tool


def short_paper_scenario(tmp_path, model_path, modes=8, duration=40.0, controllers=("av1",)):
    """The shipped paper maneuver with the test model, few modes and a short duration."""
    with open(PAPER_SCENARIO) as f:
        d = yaml.safe_load(f)
    d["model"] = {"file": model_path, "modes": modes}
    d["controllers"] = list(controllers)
    d["simulation"]["duration_s"] = duration
    d.setdefault("output", {})["plots"] = False
    p = tmp_path / "paper_short.yaml"
    p.write_text(yaml.safe_dump(d))
    return str(p)


COMPARED_SUMMARY_KEYS = ("status", "modes", "sim_time_s", "final_attitude_error_deg",
                         "settling_time_s", "peak_vane_rate_deg_s", "mean_vane_rate_deg_s",
                         "residual_vibration", "gains", "controller", "scenario")


@pytest.mark.parametrize("controller", ["attitude", "av2"])
def test_python_run_equals_cli(tmp_path, paper_model_path, controller):
    path = short_paper_scenario(tmp_path, paper_model_path, controllers=(controller,))
    cli = run_tool(["sail_run", path, "--out", str(tmp_path / "cli")])
    assert cli.returncode == 0, cli.stderr
    ref = sailsim.read_run(tmp_path / "cli" / controller)
    res = sailsim.run(sailsim.Scenario.load(path), controller=controller)
    assert res.status == "completed" and res.directory is None
    assert res.columns == ref.columns and len(res) == len(ref) == 21
    np.testing.assert_allclose(res.time, np.arange(0, 41, 2.0))
    for c in ref.columns:   # both printed with 10 significant digits from identical runs
        np.testing.assert_allclose(res[c], ref[c], rtol=1e-9, atol=1e-15, err_msg=c)
    for k in COMPARED_SUMMARY_KEYS:
        assert res.summary[k] == ref.summary[k], k
    df = res.to_pandas()
    assert list(df.index[:2]) == [0.0, 2.0]
    np.testing.assert_array_equal(df["att_error_deg"].to_numpy(), res["att_error_deg"])


def test_run_into_a_folder_and_read_it_back(tmp_path, paper_model_path):
    path = short_paper_scenario(tmp_path, paper_model_path, modes=4, duration=10.0)
    res = sailsim.run(path, controller="av1", out=tmp_path / "out", states=False)
    assert res.directory == str(tmp_path / "out" / "av1")
    again = sailsim.read_run(tmp_path / "out" / "av1")
    np.testing.assert_array_equal(again.data, res.data)
    assert not (tmp_path / "out" / "av1" / "states.h5").exists()
    with open(tmp_path / "out" / "av1" / "summary.json") as f:
        assert json.load(f) == res.summary
    with pytest.raises(KeyError, match="no column 'nope'"):
        res["nope"]


def test_read_run_errors(tmp_path):
    with pytest.raises(FileNotFoundError, match="not a run folder"):
        sailsim.read_run(tmp_path)
    (tmp_path / "timeseries.csv").write_text("")
    (tmp_path / "summary.json").write_text("{")
    with pytest.raises(ValueError, match="summary.json: not valid JSON"):
        sailsim.read_run(tmp_path)


def test_run_errors(tmp_path, paper_model_path):
    path = short_paper_scenario(tmp_path, paper_model_path, modes=4, duration=10.0)
    s = sailsim.Scenario.load(path)
    with pytest.raises(ValueError):
        sailsim.run(s, controller="pid")
    too_many = s.with_overrides({"model.modes": 31})
    res = sailsim.run(too_many, controller="av1")     # more modes than the file has
    assert res.status == "failed" and "model.modes" in res.summary["reason"]


def test_scenario_with_a_sail_file_exports_the_model(tmp_path):
    """model.sail: the runner exports the model into the cache (fem_export found from the
    package's location) and runs it."""
    from conftest import GROUND_SAIL
    s = sailsim.Scenario.from_dict({
        "model": {"sail": GROUND_SAIL, "export_modes": 4, "modes": 4, "cache_dir": str(tmp_path / "cache")},
        "controllers": ["av1"], "simulation": {"duration_s": 4.0}, "output": {"plots": False}})
    res = sailsim.run(s, controller="av1")
    assert res.status == "completed", res.summary.get("reason")
    cached = list((tmp_path / "cache").glob("ground_20m-*.h5"))
    assert len(cached) == 1 and res.summary["model_file"] == str(cached[0])
    assert sailsim.Model.load(str(cached[0])).modes == 4
