"""sailsim.Simulation: stepping from Python reproduces sail_run's time series; setting vane
angles and lateral forces; invariants; errors."""
import math
import os
import signal
import threading

import numpy as np
import pytest

import sailsim
from conftest import run_tool
from test_run import short_paper_scenario


def test_stepping_equals_the_cli_time_series(tmp_path, paper_model_path):
    path = short_paper_scenario(tmp_path, paper_model_path, modes=8, duration=30.0)
    cli = run_tool(["sail_run", path, "--out", str(tmp_path / "cli")])
    assert cli.returncode == 0, cli.stderr
    ref = sailsim.read_run(tmp_path / "cli" / "av1")
    sim = sailsim.Simulation(sailsim.Model.load(paper_model_path), sailsim.Scenario.load(path), "av1")
    rows = []
    for t in ref.time:   # the CLI stops the integrator at the same sample times
        assert sim.advance_to(t) == "completed"
        q = sim.quaternion
        assert abs(np.linalg.norm(q) - 1) < 1e-12
        rows.append(np.concatenate([[sim.time, sim.attitude_error_deg], np.degrees(sim.angular_velocity),
                                    sim.euler_deg, sim.tip_velocity, sim.s1_velocity,
                                    np.degrees(sim.vane_angles[0::2]), np.degrees(sim.vane_angles[1::2]),
                                    sim.commanded_forces]))
    got = np.array(rows)
    cols = (["time_s", "att_error_deg"] + ["omega%d_deg_s" % i for i in (1, 2, 3)] +
            ["euler%d_deg" % i for i in (1, 2, 3)] + ["b1_vel_e%d_m_s" % i for i in (1, 2, 3)] +
            ["s1_vel_e%d_m_s" % i for i in (1, 2, 3)] + ["alpha1_v%d_deg" % v for v in (1, 2, 3, 4)] +
            ["alpha2_v%d_deg" % v for v in (1, 2, 3, 4)] + ["z_cmd%d_N" % j for j in range(1, 9)])
    for i, c in enumerate(cols):
        # the CSV has 10 significant digits
        np.testing.assert_allclose(got[:, i], ref[c], rtol=2e-9, atol=1e-13, err_msg=c)
    assert sim.eta.shape == (8,) and sim.eta_dot.shape == (8,)


def _unforced(tmp_path, model_path, **extra):
    over = {"sun.pressure_Pa": 0.0, "dynamics.initial_modal_rate": 1e-3,
            "simulation.accuracy": 1e-9}
    over.update(extra)
    path = short_paper_scenario(tmp_path, model_path, modes=6, duration=50.0)
    return sailsim.Scenario.load(path, overrides=over)


def test_free_vibration_conserves_energy(tmp_path, paper_model_path):
    model = sailsim.Model.load(paper_model_path)
    assert np.all(model.zeta[:6] == 0)   # undamped: the total energy is an invariant
    sim = sailsim.Simulation(model, _unforced(tmp_path, paper_model_path))
    e0 = sum(sim.energy)
    assert e0 == pytest.approx(0.5 * 6 * 1e-3 ** 2, rel=1e-12)   # 0.5 |eta_dot|^2, eta = 0
    sim.advance_to(50.0)
    assert sum(sim.energy) == pytest.approx(e0, rel=1e-6)
    assert np.allclose(sim.vane_angles, 0)


def test_set_vane_angles_and_lateral_forces(tmp_path, paper_model_path):
    model = sailsim.Model.load(paper_model_path)
    path = short_paper_scenario(tmp_path, paper_model_path, modes=6, duration=50.0)
    sim = sailsim.Simulation(model, sailsim.Scenario.load(path), controller="none")
    a = np.radians([10, -5, 0, 20, -30, 0, 5, 5])
    sim.set_vane_angles(a)
    sim.advance_to(1.0)
    np.testing.assert_array_equal(sim.vane_angles, a)   # held: no controller
    # A feasible demand: with the Sun along the vanes' normals (K z) f3 <= 0, and |f2| is
    # bounded by 2 P A_v c^2 sqrt(1 - c^2) with c^3 = |f3| / (2 P A_v) (~0.19 mN at f3 = -0.1 mN).
    z = np.array([1e-4, -2e-4, -5e-5, -1e-4, 5e-5, -1e-4, 0, -3e-4])
    achieved = sim.set_lateral_forces(z)
    np.testing.assert_allclose(achieved, z, atol=1e-8)
    np.testing.assert_array_equal(sim.commanded_forces, z)
    assert not np.allclose(sim.vane_angles, a)
    w0 = sim.angular_velocity.copy()
    sim.advance_to(20.0)
    # torque about the CM of the demanded forces: B_Theta_l z; the rate grows along J^-1 T
    T = model.B_Theta[:, model.lateral_columns] @ z
    dw = np.linalg.solve(model.inertia, T) * 19.0
    assert np.dot(sim.angular_velocity - w0, dw) > 0
    with pytest.raises(ValueError, match="pi/2|alpha"):
        sim.set_vane_angles(np.full(8, 2.0))


def test_errors(tmp_path, paper_model_path):
    model = sailsim.Model.load(paper_model_path)
    s = sailsim.Scenario.load(short_paper_scenario(tmp_path, paper_model_path, modes=4))
    with pytest.raises(ValueError, match="pid"):
        sailsim.Simulation(model, s, "pid")
    with pytest.raises(ValueError, match="model.modes"):
        sailsim.Simulation(model.truncated(2), s)
    sim = sailsim.Simulation(model, s)
    sim.advance_to(1.0)
    with pytest.raises(ValueError, match="before the current time"):
        sim.advance_to(0.5)
    with pytest.raises(TypeError):
        sailsim.Simulation(model, s, 42)


@pytest.mark.parametrize("t", [float("inf"), float("-inf"), float("nan")])
def test_non_finite_end_times_are_refused(tmp_path, paper_model_path, t):
    """advance_to(inf) used to run forever (issue 27 item 13): every non-finite time is a
    ValueError naming the value, and the simulation stays where it was."""
    model = sailsim.Model.load(paper_model_path)
    s = sailsim.Scenario.load(short_paper_scenario(tmp_path, paper_model_path, modes=4))
    sim = sailsim.Simulation(model, s, "av1")
    sim.advance_to(0.5)
    with pytest.raises(ValueError, match=r"advance_to: t = %s s is not a finite time" % ("nan" if math.isnan(t) else t)):
        sim.advance_to(t)
    assert sim.time == 0.5
    assert sim.advance_to(1.0) == "completed"


def test_ctrl_c_stops_a_long_advance_to(tmp_path, paper_model_path):
    """SIGINT while advance_to integrates with the GIL released (issue 27 item 13): it was
    noticed only when advance_to returned. Now the integrator loop checks Python's signals
    (PyErr_CheckSignals every 100 derivative evaluations): KeyboardInterrupt comes out of the
    call long before the end time, and the simulation can go on from where it stopped.
    The end time is far beyond what the machine integrates in the test's time (10^6 s of a
    10 Hz av1 run, 4 modes, take several minutes on an idle core; the signal is sent 0.5 s
    after the call starts), so the bound is not a timing race."""
    model = sailsim.Model.load(paper_model_path)
    s = sailsim.Scenario.load(short_paper_scenario(tmp_path, paper_model_path, modes=4, duration=1e6))
    sim = sailsim.Simulation(model, s, "av1")
    sim.advance_to(1.0)
    sent = threading.Event()

    def ctrl_c():
        os.kill(os.getpid(), signal.SIGINT)
        sent.set()

    timer = threading.Timer(0.5, ctrl_c)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            sim.advance_to(1e6)
    finally:
        timer.cancel()
        timer.join()
    assert sent.is_set()
    stopped = sim.time
    assert 1.0 < stopped < 1e6
    # The interrupted simulation continues.
    assert sim.advance_to(stopped + 2.0) == "completed"
    assert sim.time == stopped + 2.0
