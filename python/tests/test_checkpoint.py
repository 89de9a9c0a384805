"""Python controllers keep their memory in the Simbody State (issue 23 item 7): a run with a
Python controller interrupted at t and resumed from its checkpoint is bit for bit the run that
was never interrupted (as the built-in controllers' Checkpoint.Resumed*RunIsIdentical), also
with the controller's own memory; controllers are named, and distinct names write distinct
folders (issue 24)."""
import json
import os

import h5py
import numpy as np
import pytest

import sailsim
from conftest import run_tool
from test_run import short_paper_scenario

K, K_PRIME, K_I = 5.0, 2500.0, 0.05
RATE = 10.0  # [Hz] the paper scenario's control.rate_hz
DURATION, STOP_AT = 16.0, 7.0  # [s] the run, and when the interrupted one is stopped



def comparable(summary):
    """summary.json without what a restart changes by nature (as the built-in controllers'
    test, tests/scenarios/test_checkpoint.cpp): wall times, the work counters that include the
    restart's own work (realizations, handleEvents calls) and the resume count."""
    j = dict(summary)
    for k in ("wall_time_s", "sim_seconds_per_wall_second", "resumes"):
        j.pop(k, None)
    j["integrator_statistics"] = {k: v for k, v in j["integrator_statistics"].items()
                                  if k not in ("wall_time_s", "realizations", "events_handled")}
    return j


def attitude_law(x):
    """Eq. 20-21, no memory."""
    return x.R.T @ (-K * x.Ry - K_PRIME * x.Ry_dot)


class PiLaw:
    """The attitude law with an integral of Ry, kept in the State (memory=3)."""

    def __init__(self):
        self.seen = []  # (index, t, memory) per call, for the test

    def __call__(self, x):
        self.seen.append((x.index, x.t, x.memory.copy()))
        integral = x.memory + x.Ry / RATE
        z = x.R.T @ (-K * x.Ry - K_PRIME * x.Ry_dot - K_I * integral)
        return {"z": z, "memory": integral}


class AttributePiLaw:
    """The same law keeping its integral in a Python attribute: not in the State, so a resumed
    run (a fresh process, a fresh object) starts it from zero."""

    def __init__(self):
        self.integral = np.zeros(3)

    def __call__(self, x):
        self.integral = self.integral + x.Ry / RATE
        return x.R.T @ (-K * x.Ry - K_PRIME * x.Ry_dot - K_I * self.integral)


OVERRIDES = {"output.checkpoint_interval_s": 2.0, "output.interval_s": 0.5, "output.states": True}


@pytest.fixture
def scenario(tmp_path, paper_model_path):
    path = short_paper_scenario(tmp_path, paper_model_path, modes=4, duration=DURATION)
    return sailsim.Scenario.load(path).with_overrides(OVERRIDES)


def stop_at(t_stop):
    def progress(t, total):
        if t >= t_stop:
            raise KeyboardInterrupt  # as Ctrl-C: the run is interrupted and checkpointed
    return progress


def interrupted_run(scenario, law, out, **kw):
    with pytest.raises(KeyboardInterrupt):
        sailsim.run(scenario, law, out=out, progress=stop_at(STOP_AT), **kw)


def read_summary(folder):
    with open(os.path.join(folder, "summary.json")) as f:
        return json.load(f)


def states_of(folder):
    with h5py.File(os.path.join(folder, "states.h5"), "r") as f:
        out = {}
        f.visititems(lambda k, v: out.__setitem__(k, v[()]) if isinstance(v, h5py.Dataset) else None)
        return out


def assert_same_run(a, b):
    """The files of two run folders: timeseries.csv byte for byte, states.h5 bit for bit,
    summary.json equal but for the keys that measure the process (no tolerance)."""
    with open(os.path.join(a, "timeseries.csv"), "rb") as fa, open(os.path.join(b, "timeseries.csv"), "rb") as fb:
        assert fa.read() == fb.read()
    sa, sb = states_of(a), states_of(b)
    assert sa.keys() == sb.keys() and sa
    for k in sa:
        np.testing.assert_array_equal(sa[k], sb[k], err_msg=k)
    assert comparable(read_summary(a)) == comparable(read_summary(b))


def test_python_run_resumes_bit_for_bit(tmp_path, scenario):
    full = sailsim.run(scenario, attitude_law, out=tmp_path / "full")
    assert full.status == "completed" and full.summary["controller"] == "python"
    assert not os.path.exists(tmp_path / "full" / "python" / "checkpoint.json")

    interrupted_run(scenario, attitude_law, tmp_path / "cut")
    cut = tmp_path / "cut" / "python"
    assert read_summary(cut)["status"] == "interrupted"
    with open(cut / "checkpoint.json") as f:
        ck = json.load(f)
    assert ck["controller"] == "python"
    t_ck = float.fromhex(ck["state"]["time"])
    # the last restart point (a controller update) before the stop, after the last periodic one
    assert STOP_AT - 1 / RATE - 1e-9 <= t_ck <= STOP_AT + 1 / RATE + 1e-9
    assert abs(t_ck * RATE - round(t_ck * RATE)) < 1e-6

    res = sailsim.run(scenario, attitude_law, out=tmp_path / "cut", resume=True)
    assert res.status == "completed" and res.summary["resumes"] == 1
    assert not os.path.exists(cut / "checkpoint.json")
    assert_same_run(tmp_path / "full" / "python", cut)
    # a completed run has nothing to resume
    with pytest.raises(ValueError, match="completed"):
        sailsim.run(scenario, attitude_law, out=tmp_path / "cut", resume=True)


def test_controller_memory_is_checkpointed(tmp_path, scenario):
    law = PiLaw()
    full = sailsim.run(scenario, law, out=tmp_path / "full", memory=np.zeros(3))
    assert full.summary["controller"] == "pi_law"  # from the class name
    assert [s[0] for s in law.seen] == list(range(len(law.seen)))
    assert np.abs(law.seen[-1][2]).max() > 1e-4  # the integral matters

    interrupted_run(scenario, PiLaw(), tmp_path / "cut", memory=3)
    resumed = PiLaw()  # a fresh object, as after a restarted process
    res = sailsim.run(scenario, resumed, out=tmp_path / "cut", memory=3, resume=True)
    assert res.status == "completed"
    assert_same_run(tmp_path / "full" / "pi_law", tmp_path / "cut" / "pi_law")
    # The resumed controller's first call is the uninterrupted run's call at the checkpoint:
    # same update number, time and memory (bits); so are all later calls.
    first = resumed.seen[0][0]
    assert first > 0 and len(resumed.seen) == len(law.seen) - first
    for (i, t, m), (j, u, n) in zip(resumed.seen, law.seen[first:]):
        assert i == j and t == u
        np.testing.assert_array_equal(m, n)

    # Control: memory kept in a Python attribute is lost by the resume, and the run differs.
    sailsim.run(scenario, AttributePiLaw(), out=tmp_path / "attr_full")
    interrupted_run(scenario, AttributePiLaw(), tmp_path / "attr")
    sailsim.run(scenario, AttributePiLaw(), out=tmp_path / "attr", resume=True)
    a = sailsim.read_run(tmp_path / "attr_full" / "attribute_pi_law")
    b = sailsim.read_run(tmp_path / "attr" / "attribute_pi_law")
    np.testing.assert_array_equal(a["att_error_deg"], full["att_error_deg"])  # same law
    assert not np.array_equal(a["att_error_deg"], b["att_error_deg"])


def test_resume_refuses_another_controller_setup(tmp_path, scenario, paper_model_path):
    interrupted_run(scenario, PiLaw(), tmp_path / "cut", memory=3)
    folder = tmp_path / "cut" / "pi_law"
    before = {p: (folder / p).read_bytes() for p in os.listdir(folder) if (folder / p).is_file()}
    # sail_run cannot run Python code: it refuses (exit 2) and says how to resume
    path = short_paper_scenario(tmp_path, paper_model_path, modes=4, duration=DURATION)
    sets = sum((["--set", "%s=%s" % (k, str(v).lower())] for k, v in OVERRIDES.items()), [])
    cli = run_tool(["sail_run", path, "--resume", str(folder)] + sets)
    assert cli.returncode == 2, cli.stderr
    assert "controller 'pi_law', which is not a built-in controller" in cli.stderr
    assert "resume=True" in cli.stderr
    with pytest.raises(RuntimeError, match="rate 10 Hz, this controller runs at 5 Hz"):
        sailsim.run(scenario, PiLaw(), out=tmp_path / "cut", memory=3, rate=5.0, resume=True)
    with pytest.raises(RuntimeError, match="is unchanged"):
        sailsim.run(scenario, PiLaw(), out=tmp_path / "cut", memory=4, resume=True)
    with pytest.raises(ValueError, match="not a run folder"):
        sailsim.run(scenario, PiLaw(), out=tmp_path / "cut", name="other", memory=3, resume=True)
    after = {p: (folder / p).read_bytes() for p in os.listdir(folder) if (folder / p).is_file()}
    assert after == before
    with pytest.raises(ValueError, match="give out="):
        sailsim.run(scenario, PiLaw(), memory=3, resume=True)


def test_simulation_keeps_memory_in_the_state(tmp_path, paper_model_path):
    path = short_paper_scenario(tmp_path, paper_model_path, modes=4, duration=3.0)
    model, s = sailsim.Model.load(paper_model_path), sailsim.Scenario.load(path)

    def count(x):
        return {"z": np.zeros(8), "memory": x.memory + [1.0, x.t]}

    sim = sailsim.Simulation(model, s, count, name="counter", memory=[0.0, 0.0])
    sim.advance_to(1.0)
    # updates at t = 0, 0.1, ..., 0.9: the memory holds their count and the sum of their times
    assert sim.controller == "counter" and sim.python_calls == 10
    np.testing.assert_allclose(sim.memory, [10.0, 4.5], rtol=1e-12)
    assert sailsim.Simulation(model, s, attitude_law).memory.shape == (0,)
    with pytest.raises(ValueError, match="declared none"):
        sailsim.Simulation(model, s, lambda x: {"z": np.zeros(8), "memory": [1.0]}).advance_to(0.5)
    with pytest.raises(ValueError, match="must be 2 numbers"):
        sailsim.Simulation(model, s, lambda x: {"z": np.zeros(8), "memory": [1.0]},
                           memory=2).advance_to(0.5)
    with pytest.raises(ValueError, match="declared none"):  # the same through run()
        sailsim.run(s, lambda x: {"z": np.zeros(8), "memory": [1.0]})
    with pytest.raises(ValueError, match="not finite"):
        sailsim.Simulation(model, s, attitude_law, memory=[0.0, float("nan")])


class Attitude:
    def __call__(self, x):
        return attitude_law(x)


def test_named_controllers_write_distinct_folders(tmp_path, scenario):
    s = scenario.with_overrides({"simulation.duration_s": 2.0, "output.checkpoint_interval_s": 0})
    out = tmp_path / "out"
    results = sailsim.run(s, [sailsim.controller(attitude_law, name="gain_a"),
                              sailsim.controller(lambda x: 0.5 * attitude_law(x), name="gain_b"),
                              sailsim.controller(PiLaw(), memory=3), Attitude(), "av1"], out=out,
                          states=False)
    names = ["gain_a", "gain_b", "pi_law", "python_attitude", "av1"]
    assert [r.summary["controller"] for r in results] == names
    assert sorted(os.listdir(out)) == sorted(names)
    for n in names:
        assert read_summary(out / n)["controller"] == n
    a, b = sailsim.read_run(out / "gain_a"), sailsim.read_run(out / "gain_b")
    assert not np.array_equal(a["alpha1_v1_deg"], b["alpha1_v1_deg"])

    # Two controllers of the same name in one run: refused before anything is written.
    fresh = tmp_path / "dup"
    with pytest.raises(ValueError, match="both named 'python'.*distinct names"):
        sailsim.run(s, [attitude_law, lambda x: np.zeros(8)], out=fresh)
    with pytest.raises(ValueError, match="both named 'pi_law'"):
        sailsim.run(s, [PiLaw(), sailsim.controller(attitude_law, name="pi_law")], out=fresh)
    assert not fresh.exists()
    with pytest.raises(ValueError, match="built-in controller"):
        sailsim.run(s, attitude_law, name="av1")
    with pytest.raises(ValueError, match="not starting with"):
        sailsim.run(s, attitude_law, name="../x")
    with pytest.raises(ValueError, match="for controllers written in Python"):
        sailsim.run(s, "av1", name="x")
