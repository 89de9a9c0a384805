"""sailsim: a 150 m flexible solar sail with four tip vanes on Simbody, from Python.

Models (``export_model``, ``Model.load``), scenarios (``Scenario.load``/``from_dict``), runs
(``run``, ``read_run``), stepping (``Simulation``), the closed-loop analysis (``analyze``).
See docs/python.md.
"""

import os
import shutil
import tempfile

from . import _sailsim
from ._sailsim import Model, Scenario, Sensors, Simulation, analyze, export_model
from .results import RunResult, read_run

__all__ = ["Model", "Scenario", "Simulation", "Sensors", "RunResult", "export_model", "analyze",
           "read_run", "run"]

BUILTIN_CONTROLLERS = ("attitude", "av1", "av2", "none")


def _ensure_fem_export_on_path():
    """The runner exports a scenario's model.sail by running fem_export (found beside the
    running executable or on the PATH); from Python the executable is the interpreter, so put
    the project's bin/ on the PATH: build/bin beside build/python/, or <prefix>/bin for an
    installed package (<prefix>/lib/pythonX.Y/site-packages/sailsim)."""
    if shutil.which("fem_export"):
        return
    pkg = os.path.dirname(os.path.abspath(__file__))
    for up in (2, 4):
        d = pkg
        for _ in range(up):
            d = os.path.dirname(d)
        cand = os.path.join(d, "bin")
        if os.access(os.path.join(cand, "fem_export"), os.X_OK):
            os.environ["PATH"] = cand + os.pathsep + os.environ.get("PATH", "")
            return


def run(scenario, controller="av1", out=None, model=None, plots=None, states=None, progress=None,
        rate=None, verbose=False):
    """Runs one controller on a scenario and returns a RunResult.

    scenario: a Scenario (or a scenario file name). controller: 'attitude', 'av1', 'av2',
    'none', or a Python callable ``f(sensors) -> z`` called every 1/rate s (default: the
    scenario's control.rate_hz) with a Sensors object; it returns 8 lateral forces z [N]
    (handed to the built-in vane allocation), or ``{"alpha": 8 vane angles [rad]}``; its run
    folder is ``out/python/``. progress: ``f(t, duration)`` called as the run advances. A Python
    exception raised in the controller (or in progress) stops the run (summary status
    'failed') and is re-raised here with its original traceback. out: folder to write the
    run into (``out/<controller>/``, the files sail_run writes); None runs in a temporary folder that is removed afterwards (the result is kept
    in memory). model: a Model with a file, used instead of the scenario's model. plots /
    states: write plots/*.png and states.h5 (default: as the scenario says when ``out`` is
    given, off otherwise). verbose: sail_run's progress bar on stderr. The GIL is released
    while the simulation runs.

    A failed run is returned with ``result.status == 'failed'`` and the reason in
    ``result.summary['reason']``; bad input raises ValueError / OSError before anything runs.
    """
    if not isinstance(scenario, Scenario):
        scenario = Scenario.load(scenario)
    if model is None and scenario.sail_file:
        _ensure_fem_export_on_path()
    if not isinstance(controller, str) and not callable(controller):
        raise TypeError("run: controller must be one of %s or a callable" % ", ".join(BUILTIN_CONTROLLERS))
    tmp = None
    if out is None:
        tmp = tempfile.mkdtemp(prefix="sailsim-run-")
        out_dir = tmp
        plots = bool(plots)
        states = bool(states)
    else:
        out_dir = os.fspath(out)
    try:
        status, reason, run_dir = _sailsim._run(scenario, controller, out_dir, model, plots,
                                                states, progress, rate, verbose)
        result = read_run(run_dir, _series_optional=True)
        if tmp is not None:
            result.directory = None
        return result
    finally:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
