"""Controllers written in Python: the attitude law as a callback reproduces the built-in run;
vane angles returned directly; exceptions stop the run and re-raise with their traceback;
progress callbacks."""
import gc
import json
import traceback

import numpy as np
import pytest

import sailsim
from test_run import short_paper_scenario

K, K_PRIME = 5.0, 2500.0


def attitude_law(sensors):
    """Eq. 20-21 (docs/controllers.md): T_c = -k R y - k' R y_dot, z = R^T T_c."""
    R = sensors.R
    return R.T @ (-K * sensors.Ry - K_PRIME * sensors.Ry_dot)


# Tolerance of the comparison with the built-in law: the same law in NumPy instead of Eigen may
# differ in the last bits of z; through the allocation and the integrator that stayed below
# the 10 significant digits of the time series (identical CSV text over 600 s, 8 modes).
RTOL, ATOL = 1e-9, 1e-12


def test_python_attitude_law_reproduces_the_builtin_run(tmp_path, paper_model_path):
    path = short_paper_scenario(tmp_path, paper_model_path, modes=8, duration=60.0)
    s = sailsim.Scenario.load(path)
    ref = sailsim.run(s, controller="attitude")
    res = sailsim.run(s, controller=attitude_law)
    assert res.status == "completed" and res.summary["controller"] == "python"
    assert res.columns == ref.columns and len(res) == len(ref)
    for c in ref.columns:
        np.testing.assert_allclose(res[c], ref[c], rtol=RTOL, atol=ATOL, err_msg=c)
    # the maneuver did something: the error fell
    assert res["att_error_deg"][-1] < res["att_error_deg"][0] - 0.03


def test_returned_vane_angles_are_applied(tmp_path, paper_model_path):
    path = short_paper_scenario(tmp_path, paper_model_path, modes=4, duration=6.0)
    angles = np.radians([5, -10, 15, -20, 25, -30, 35, -40])
    res = sailsim.run(path, controller=lambda s: {"alpha": angles})
    for v in range(4):
        np.testing.assert_allclose(res["alpha1_v%d_deg" % (v + 1)][1:], np.degrees(angles[2 * v]), atol=1e-8)
        np.testing.assert_allclose(res["alpha2_v%d_deg" % (v + 1)][1:], np.degrees(angles[2 * v + 1]), atol=1e-8)


def test_simulation_with_a_callable_counts_calls(tmp_path, paper_model_path):
    path = short_paper_scenario(tmp_path, paper_model_path, modes=4, duration=6.0)
    seen = []

    def law(s):
        seen.append((s.t, s.index, s.eta.shape, s.y_dot.shape, s.q_IB.shape))
        return np.zeros(8)

    sim = sailsim.Simulation(sailsim.Model.load(paper_model_path), sailsim.Scenario.load(path), law, rate=5.0)
    sim.advance_to(2.0)
    # t = 0, 0.2, ..., 1.8 (the update due at 2.0 fires when the next step starts)
    assert sim.controller == "python" and sim.python_calls == 10
    assert [x[1] for x in seen] == list(range(10))
    np.testing.assert_allclose([x[0] for x in seen], np.arange(10) * 0.2, atol=1e-12)
    sim.advance_to(2.5)
    assert sim.python_calls == 13
    assert seen[0][2:] == ((4,), (8,), (4,))


class ControllerBug(Exception):
    pass


def faulty_law(sensors):
    if sensors.t > 1.0:
        raise ControllerBug("gain table has no entry for t = %.1f" % sensors.t)
    return np.zeros(8)


def test_exception_stops_the_run_and_reraises_with_traceback(tmp_path, paper_model_path):
    path = short_paper_scenario(tmp_path, paper_model_path, modes=4, duration=20.0)
    with pytest.raises(ControllerBug, match="no entry for t = 1.1") as e:
        sailsim.run(path, controller=faulty_law, out=tmp_path / "out")
    frames = [f.name for f in traceback.extract_tb(e.value.__traceback__)]
    assert "faulty_law" in frames
    with open(tmp_path / "out" / "python" / "summary.json") as f:
        summ = json.load(f)
    assert summ["status"] == "failed" and "ControllerBug" in summ["reason"]
    assert summ["sim_time_s"] < 2.0
    # stepping: the same
    sim = sailsim.Simulation(sailsim.Model.load(paper_model_path), sailsim.Scenario.load(path), faulty_law)
    with pytest.raises(ControllerBug):
        sim.advance_to(5.0)


def test_bad_return_value(tmp_path, paper_model_path):
    path = short_paper_scenario(tmp_path, paper_model_path, modes=4, duration=5.0)
    with pytest.raises(ValueError, match="8 numbers"):
        sailsim.run(path, controller=lambda s: [0.0] * 7)
    with pytest.raises(ValueError, match="'z'.*'alpha'"):
        sailsim.run(path, controller=lambda s: {"forces": 0})


def test_progress_callback(tmp_path, paper_model_path):
    path = short_paper_scenario(tmp_path, paper_model_path, modes=4, duration=20.0)
    ts = []
    res = sailsim.run(path, controller="av1", progress=lambda t, total: ts.append((t, total)))
    assert res.status == "completed"
    assert ts and ts[-1] == (20.0, 20.0) and all(b[0] > a[0] for a, b in zip(ts, ts[1:]))


def test_ctrl_c_interrupts_a_run(tmp_path, paper_model_path):
    """SIGINT (Ctrl-C) during a run: the run stops as 'interrupted' (also when it arrives
    inside a Python controller's call, which then raises KeyboardInterrupt: issue 23 item 7,
    so that the run is checkpointed; it used to be 'failed') and KeyboardInterrupt reaches the
    caller."""
    import os
    import signal
    path = short_paper_scenario(tmp_path, paper_model_path, modes=4, duration=400.0)

    def ctrl_c(t, total):
        if t >= 100.0:
            os.kill(os.getpid(), signal.SIGINT)

    with pytest.raises(KeyboardInterrupt):
        sailsim.run(path, controller="av1", out=tmp_path / "a", progress=ctrl_c)
    with open(tmp_path / "a" / "av1" / "summary.json") as f:
        summ = json.load(f)
    assert summ["status"] == "interrupted" and 100.0 <= summ["sim_time_s"] < 400.0

    def law(s):
        if s.t >= 3.0:
            os.kill(os.getpid(), signal.SIGINT)
        return np.zeros(8)

    with pytest.raises(KeyboardInterrupt):
        sailsim.run(path, controller=law, out=tmp_path / "b")
    with open(tmp_path / "b" / "python" / "summary.json") as f:
        summ = json.load(f)
    assert summ["status"] == "interrupted" and summ["sim_time_s"] < 400.0
    # the next run is not affected
    assert sailsim.run(path, controller="av1", progress=lambda t, n: None).status == "completed"


def test_sensors_kept_after_their_simulation_is_gone(tmp_path, paper_model_path):
    """A Sensors object kept beyond its simulation (issue 27 item 12) read freed memory
    (boom_length 6e-154, R entries 1e277): it now shares the controller's lateral model."""
    path = short_paper_scenario(tmp_path, paper_model_path, modes=4, duration=3.0)
    model = sailsim.Model.load(paper_model_path)
    scenario = sailsim.Scenario.load(path)
    kept = []

    def law(s):
        kept.append(s)
        return np.zeros(8)

    def read(s):
        return (s.boom_length, s.R.copy(), s.B_U.copy(), s.Ry.copy(), s.eta.copy(), s.t)

    sim = sailsim.Simulation(model, scenario, law)
    sim.advance_to(1.0)
    seen = [read(s) for s in kept]
    assert seen[0][0] == model.boom_length
    np.testing.assert_allclose(seen[0][1], model.R, rtol=1e-12, atol=0)
    del sim, law
    gc.collect()
    # Freed memory gets reused: more simulations with Python controllers, then gone again.
    for _ in range(3):
        other = sailsim.Simulation(model, scenario, lambda s: np.ones(8) * 1e-6)
        other.advance_to(0.5)
        del other
        gc.collect()
    for s, before in zip(kept, seen):
        after = read(s)
        assert after[0] == before[0] == model.boom_length
        for a, b in zip(after[1:5], before[1:5]):
            np.testing.assert_array_equal(a, b)
        assert after[5] == before[5]

    # The same for sensors kept from sailsim.run(), whose system is gone when it returns.
    kept_run = []
    res = sailsim.run(scenario, controller=lambda s: kept_run.append(s) or np.zeros(8))
    assert res.status == "completed" and len(kept_run) > 10
    gc.collect()
    other = sailsim.Simulation(model, scenario, lambda s: np.zeros(8))
    other.advance_to(0.5)
    del other
    gc.collect()
    assert all(s.boom_length == model.boom_length for s in kept_run)
    np.testing.assert_array_equal(kept_run[-1].R, seen[0][1])
    np.testing.assert_array_equal(kept_run[-1].B_U, seen[0][2])
