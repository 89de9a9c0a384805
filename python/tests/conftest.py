"""Shared settings of the sailsim Python tests (run by ctest: python/CMakeLists.txt).

ctest sets PYTHONPATH to build/python and these variables; every test writes only below its
own pytest tmp_path (ctest gives each file its own --basetemp under build/tests/scratch/).
"""
import os
import subprocess

import pytest

SOURCE_DIR = os.environ.get("SAIL_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
BUILD_DIR = os.environ.get("SAIL_BUILD_DIR", os.path.join(SOURCE_DIR, "build"))
BIN_DIR = os.environ.get("SAIL_BIN_DIR", os.path.join(BUILD_DIR, "bin"))
# The scenarios fixture's 30-mode export of the paper's 150 m sail.
TEST_MODEL = os.environ.get("SAIL_TEST_MODEL", os.path.join(BUILD_DIR, "tests", "scenario_paper_30.h5"))
PAPER_SAIL = os.path.join(SOURCE_DIR, "fem_export", "sails", "paper_150m.yaml")
GROUND_SAIL = os.path.join(SOURCE_DIR, "fem_export", "sails", "ground_20m.yaml")
PAPER_SCENARIO = os.path.join(SOURCE_DIR, "scenarios", "configs", "paper_maneuver.yaml")


def tool(name):
    return os.path.join(BIN_DIR, name)


def run_tool(args, **kw):
    """Runs a CLI of the build tree; returns the CompletedProcess (text)."""
    return subprocess.run([tool(args[0])] + list(args[1:]), capture_output=True, text=True, **kw)


@pytest.fixture(scope="session")
def paper_model_path():
    if not os.path.isfile(TEST_MODEL):
        pytest.fail("missing %s (ctest fixture scenarios.export_model)" % TEST_MODEL)
    return TEST_MODEL


def short_paper_overrides(model_path, modes=8, duration=30.0, controller="av1"):
    """The paper maneuver (scenarios/configs/paper_maneuver.yaml), shortened."""
    return {"model.file": model_path, "model.modes": modes, "simulation.duration_s": duration,
            "controllers": [controller], "output.plots": False}
