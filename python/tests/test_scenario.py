"""Scenario.load / from_dict / overrides: the same validation and messages as sail_run."""
import math
import os

import pytest
import yaml

import sailsim
from conftest import PAPER_SCENARIO, run_tool


def test_load_with_overrides():
    s = sailsim.Scenario.load(PAPER_SCENARIO)
    assert s.name == "paper_maneuver" and s.k == 5.0 and s.controllers == ["attitude", "av1", "av2"]
    assert s.target_euler_deg == pytest.approx((60, -60, -45), abs=1e-12)
    t = sailsim.Scenario.load(PAPER_SCENARIO, overrides={"gains.k": 3.5, "model.modes": 20,
                                                        "controllers": ["av2"],
                                                        "simulation.duration_s": "250"})
    assert (t.k, t.modes, t.controllers, t.duration) == (3.5, 20, ["av2"], 250.0)
    u = t.with_overrides({"gains.k": 7})
    assert u.k == 7 and u.modes == 20 and t.k == 3.5
    # model.sail is resolved against the file's folder
    assert os.path.isabs(s.sail_file) or os.path.exists(s.sail_file)
    assert os.path.samefile(s.sail_file, os.path.join(os.path.dirname(PAPER_SCENARIO),
                                                       "../../fem_export/sails/paper_150m.yaml"))


def test_from_dict_equals_load():
    with open(PAPER_SCENARIO) as f:
        d = yaml.safe_load(f)
    a = sailsim.Scenario.load(PAPER_SCENARIO)
    b = sailsim.Scenario.from_dict(d, base_dir=os.path.dirname(PAPER_SCENARIO))
    for key in ("name", "modes", "controllers", "k", "k_prime", "k_v", "control_rate_hz",
                "duration", "output_interval", "accuracy", "integrator", "pressure", "target_euler_deg",
                "initial_euler_deg", "sun_direction_I"):
        assert getattr(a, key) == getattr(b, key), key
    assert os.path.samefile(a.sail_file, b.sail_file)
    assert b.source == "<dict>"


@pytest.mark.parametrize("key,value", [("gains.k", "-1"), ("gains.kk", "1"),
                                       ("simulation.duration_s", "abc"),
                                       ("controllers", "[pid]")])
def test_bad_override_gives_sail_runs_message(tmp_path, key, value):
    cli = run_tool(["sail_run", PAPER_SCENARIO, "--set", "%s=%s" % (key, value),
                    "--out", str(tmp_path / "out")])
    assert cli.returncode == 2
    line = [l for l in cli.stderr.splitlines() if l.startswith("error: ")][0]
    with pytest.raises(ValueError) as e:
        sailsim.Scenario.load(PAPER_SCENARIO, overrides={key: value})
    assert str(e.value) == line[len("error: "):]
    assert not (tmp_path / "out").exists() or not os.listdir(tmp_path / "out")


def test_dict_errors_name_the_key():
    with pytest.raises(ValueError) as e:
        sailsim.Scenario.from_dict({"gains": {"k": -2}, "model": {"file": "x.h5"}})
    assert "<dict>" in str(e.value) and "gains.k" in str(e.value) and "-2" in str(e.value)
    with pytest.raises(ValueError, match="did you mean"):
        sailsim.Scenario.from_dict({"gainz": {"k": 2}})


def test_missing_file(tmp_path):
    with pytest.raises(FileNotFoundError) as e:
        sailsim.Scenario.load(str(tmp_path / "nope.yaml"))
    assert "nope.yaml: cannot open scenario file" in str(e.value)
