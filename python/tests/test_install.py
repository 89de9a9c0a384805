"""`cmake --install` puts the package into the prefix's site-packages; it imports from there."""
import os
import subprocess
import sys

from conftest import BUILD_DIR, TEST_MODEL


def test_install_to_a_scratch_prefix(tmp_path):
    prefix = tmp_path / "prefix"
    r = subprocess.run(["cmake", "--install", BUILD_DIR, "--prefix", str(prefix),
                        "--component", "python"], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    site = prefix / os.environ["SAIL_PYTHON_INSTALL_DIR"]
    assert (site / "sailsim" / "__init__.py").is_file()
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(site)
    code = ("import sailsim, sys; print(sailsim.__file__); "
            "s = sailsim.Scenario.from_dict({'model': {'file': 'm.h5', 'modes': 3}}); print(s.modes)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                       cwd=str(tmp_path))
    assert r.returncode == 0, r.stderr
    lines = r.stdout.split()
    assert lines[0].startswith(str(site)), lines[0]
    assert lines[1] == "3"
