"""sailsim: a 150 m flexible solar sail with four tip vanes on Simbody, from Python.

Models (``export_model``, ``Model.load``), scenarios (``Scenario.load``/``from_dict``), runs
(``run``, ``read_run``), stepping (``Simulation``), the closed-loop analysis (``analyze``).
See docs/python.md.
"""

import os as _os
import shutil as _shutil
import tempfile as _tempfile

from . import _sailsim
from ._sailsim import Model, Scenario, Sensors, Simulation, analyze, export_model
from ._sailsim import __version__, git_revision
from .results import RunResult, read_run

__all__ = ["Model", "Scenario", "Simulation", "Sensors", "RunResult", "export_model", "analyze",
           "read_run", "run", "controller", "__version__", "git_revision"]

BUILTIN_CONTROLLERS = ("attitude", "av1", "av2", "none")


def _ensure_fem_export_on_path():
    """The runner exports a scenario's model.sail by running fem_export (found beside the
    running executable or on the PATH); from Python the executable is the interpreter, so put
    the project's bin/ on the PATH: build/bin beside build/python/, or <prefix>/bin for an
    installed package (<prefix>/lib/pythonX.Y/site-packages/sailsim)."""
    if _shutil.which("fem_export"):
        return
    pkg = _os.path.dirname(_os.path.abspath(__file__))
    for up in (2, 4):
        d = pkg
        for _ in range(up):
            d = _os.path.dirname(d)
        cand = _os.path.join(d, "bin")
        if _os.access(_os.path.join(cand, "fem_export"), _os.X_OK):
            _os.environ["PATH"] = cand + _os.pathsep + _os.environ.get("PATH", "")
            return


def run(scenario, controller="av1", out=None, model=None, plots=None, states=None, progress=None,
        rate=None, verbose=False, name=None, memory=None, resume=False):
    """Runs one controller (or several) on a scenario and returns a RunResult (a list of them).

    scenario: a Scenario (or a scenario file name). controller: 'attitude', 'av1', 'av2',
    'none', or a Python callable ``f(sensors) -> z`` called every 1/rate s (default: the
    scenario's control.rate_hz) with a Sensors object; it returns 8 lateral forces z [N]
    (handed to the built-in vane allocation), or ``{"alpha": 8 vane angles [rad]}``, and may
    add ``"memory": ...`` (below). Or a list of such controllers, run one after the other
    into ``out/<name>/`` each (their names must differ; ValueError before anything runs).

    name: the Python controller's name, which is its run folder ``out/<name>/`` and the
    summary's "controller" (letters, digits, '_', '-', '.'; not a built-in controller's name).
    Default: "python" for a plain function or lambda, the class name in snake_case for an
    instance of a class (``PiLaw()`` -> "pi_law"). memory: the controller's own memory, kept
    in the Simbody State so that checkpoints save it: its initial value (a 1-D sequence of
    numbers, or a size n for n zeros); ``sensors.memory`` is what the callable returned as
    ``"memory"`` last time (the initial value at the first update). resume: continue the
    interrupted run in ``out/<name>/`` from its checkpoint.json (output.checkpoint_interval_s
    > 0) with the same scenario, model and controller (name, rate, memory size); the result
    is bit for bit the run that was never interrupted (docs/checkpoints.md).

    progress: ``f(t, duration)`` called as the run advances. A Python exception raised in the
    controller (or in progress) stops the run (summary status 'failed'; 'interrupted' and
    checkpointed when progress raised) and is re-raised here with its original traceback. out:
    folder to write the run into (``out/<controller>/``, the files sail_run writes); None runs
    in a temporary folder that is removed afterwards (the result is kept in memory). model: a
    Model with a file, used instead of the scenario's model. plots / states: write plots/*.png
    and states.h5 (default: as the scenario says when ``out`` is given, off otherwise).
    verbose: sail_run's progress bar on stderr. The GIL is released while the simulation runs.

    A failed run is returned with ``result.status == 'failed'`` and the reason in
    ``result.summary['reason']``; bad input raises ValueError / OSError before anything runs.
    """
    if not isinstance(scenario, Scenario):
        scenario = Scenario.load(scenario)
    if isinstance(controller, (list, tuple)):
        return _run_several(scenario, controller, out, model, plots, states, progress, rate,
                            verbose, name, memory, resume)
    if isinstance(controller, NamedController):
        if name is not None or memory is not None:
            raise ValueError("run: %r carries its name and memory already" % (controller,))
        controller, name, memory = controller.law, controller.name, controller.memory
    if model is None and scenario.sail_file:
        _ensure_fem_export_on_path()
    if not isinstance(controller, str) and not callable(controller):
        raise TypeError("run: controller must be one of %s or a callable" % ", ".join(BUILTIN_CONTROLLERS))
    if isinstance(controller, str) and (name is not None or memory is not None):
        raise ValueError("run: name= and memory= are for controllers written in Python, not "
                         "the built-in '%s'" % controller)
    if resume and out is None:
        raise ValueError("run: resume=True continues the run in out/<name>/: give out=")
    tmp = None
    if out is None:
        tmp = _tempfile.mkdtemp(prefix="sailsim-run-")
        out_dir = tmp
        plots = bool(plots)
        states = bool(states)
    else:
        out_dir = _os.fspath(out)
    try:
        status, reason, run_dir = _sailsim._run(scenario, controller, out_dir, model, plots,
                                                states, progress, rate, verbose, name, memory,
                                                resume)
        result = read_run(run_dir, _series_optional=True)
        if tmp is not None:
            result.directory = None
        return result
    finally:
        if tmp is not None:
            _shutil.rmtree(tmp, ignore_errors=True)


def _run_several(scenario, controllers, out, model, plots, states, progress, rate, verbose,
                 name, memory, resume):
    """run() with a list of controllers: names checked first (distinct), then one run each."""
    if name is not None or memory is not None:
        raise ValueError("run: with a list of controllers, give each its own name and memory: "
                         "sailsim.controller(f, name='a', memory=3)")
    items = [c if isinstance(c, NamedController) else NamedController(c) for c in controllers]
    names = {}
    for i, c in enumerate(items):
        n = _sailsim._controller_name(c.law, c.name)
        if n in names:
            raise ValueError("run: controllers %d and %d are both named '%s' and would write the "
                             "same run folder %s/; give them distinct names "
                             "(sailsim.controller(f, name=...))"
                             % (names[n], i, n, _os.path.join(_os.fspath(out or "<out>"), n)))
        names[n] = i
    return [run(scenario, c.law, out=out, model=model, plots=plots, states=states,
                progress=progress, rate=rate, verbose=verbose, name=c.name, memory=c.memory,
                resume=resume) for c in items]


class NamedController:
    """A controller with its name and memory, for run() with a list of controllers (made by
    ``sailsim.controller(f, name=None, memory=None)``)."""

    def __init__(self, law, name=None, memory=None):
        self.law, self.name, self.memory = law, name, memory

    def __repr__(self):
        return "sailsim.controller(%r, name=%r, memory=%r)" % (self.law, self.name, self.memory)


def controller(law, name=None, memory=None):
    """A Python controller ``law`` with its name and memory (see run()), for a list of
    controllers: ``sailsim.run(s, [controller(f, name="a"), controller(g, name="b"), "av1"])``."""
    if isinstance(law, str) and (name is not None or memory is not None):
        raise ValueError("controller: name= and memory= are for controllers written in Python")
    return NamedController(law, name, memory)
