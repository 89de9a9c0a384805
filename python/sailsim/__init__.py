"""sailsim: a 150 m flexible solar sail with four tip vanes on Simbody, from Python.

Models (``export_model``, ``Model.load``), scenarios (``Scenario.load``/``from_dict``), runs
(``run``, ``read_run``), stepping (``Simulation``), the closed-loop analysis (``analyze``).
See docs/python.md.
"""

import os
import shutil
import tempfile

from . import _sailsim
from ._sailsim import Model, Scenario, analyze, export_model
from .results import RunResult, read_run

__all__ = ["Model", "Scenario", "RunResult", "export_model", "analyze", "read_run", "run"]

BUILTIN_CONTROLLERS = ("attitude", "av1", "av2", "none")


def run(scenario, controller="av1", out=None, model=None, plots=None, states=None, progress=None):
    """Runs one controller on a scenario and returns a RunResult.

    scenario: a Scenario (or a scenario file name). controller: 'attitude', 'av1', 'av2' or
    'none'. out: folder to write the run into (``out/<controller>/``, the files sail_run
    writes); None runs in a temporary folder that is removed afterwards (the result is kept
    in memory). model: a Model with a file, used instead of the scenario's model. plots /
    states: write plots/*.png and states.h5 (default: as the scenario says when ``out`` is
    given, off otherwise). The GIL is released while the simulation runs.

    A failed run is returned with ``result.status == 'failed'`` and the reason in
    ``result.summary['reason']``; bad input raises ValueError / OSError before anything runs.
    """
    if not isinstance(scenario, Scenario):
        scenario = Scenario.load(scenario)
    if not isinstance(controller, str):
        raise TypeError("run: controller must be one of %s" % ", ".join(BUILTIN_CONTROLLERS))
    tmp = None
    if out is None:
        tmp = tempfile.mkdtemp(prefix="sailsim-run-")
        out_dir = tmp
        plots = bool(plots)
        states = bool(states)
    else:
        out_dir = os.fspath(out)
    try:
        status, reason, run_dir = _sailsim._run_builtin(scenario, controller, out_dir, model,
                                                        plots, states)
        result = read_run(os.path.join(out_dir, controller), _series_optional=True)
        if tmp is not None:
            result.directory = None
        return result
    finally:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
