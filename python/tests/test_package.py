"""The Python side as a package (python/pyproject.toml):

- its dependencies are pinned, to the versions of requirements.txt (the set the tests run on);
- a clean virtual environment outside the checkout installs ./python, and from another folder,
  with no checkout on its path, runs `study --help` and a two-case study whose table is the
  checkout's own run of the same study, byte for byte.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from conftest import CONTROLLER_FMU, PLANT_FMU, PYTHON_DIR, REPO_ROOT, require_fmu
from study import runner, spec

PYPROJECT = tomllib.loads((PYTHON_DIR / "pyproject.toml").read_text())
REQUIREMENTS = PYTHON_DIR / "requirements.txt"
COSIM = REPO_ROOT / "target" / "release" / "cosim"
SCENARIO = REPO_ROOT / "scenarios" / "achieve3_compliant_10pi.toml"

TWO_CASES = f"""
format = 1
scenario = "{SCENARIO}"
[experiment]
stop = 0.05
[[vary]]
name = "omega"
set = "controller.omega"
unit = "rad/s"
values = [8.0, 31.41592653589793]
[metrics]
error = ["controller.e"]
current = ["controller.i_v"]
"""


def pins() -> dict[str, str]:
    """requirements.txt as {normalised name: version}."""
    out = {}
    for line in REQUIREMENTS.read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if line:
            name, version = line.split("==")
            out[re.sub(r"[-_.]+", "-", name).lower()] = version
    return out


def test_every_dependency_is_pinned_as_in_requirements():
    project = PYPROJECT["project"]
    declared = list(project["dependencies"])
    for extra in project["optional-dependencies"].values():
        declared += extra
    declared += PYPROJECT["build-system"]["requires"]
    locked = pins()
    for req in declared:
        m = re.fullmatch(r"([A-Za-z0-9_.-]+)==([^\s;]+)", req)
        assert m, f"{req!r} is not pinned with =="
        name = re.sub(r"[-_.]+", "-", m.group(1)).lower()
        assert locked.get(name) == m.group(2), f"{req}: requirements.txt has {locked.get(name)}"
    assert project["scripts"]["study"] == "study.__main__:main"


def test_ruff_rules_are_chosen_in_pyproject():
    lint = PYPROJECT["tool"]["ruff"]["lint"]
    assert "F" in lint["select"] and "E" in lint["select"] and "I" in lint["select"]


@pytest.fixture(scope="module")
def clean_env(tmp_path_factory) -> Path:
    """A new virtual environment with ./python installed from a copy outside the checkout
    (so the build leaves nothing behind in it); pinned by requirements.txt as constraints."""
    root = tmp_path_factory.mktemp("clean")
    src = root / "src"
    shutil.copytree(
        PYTHON_DIR,
        src,
        ignore=shutil.ignore_patterns("tests", "__pycache__", "*.egg-info", "build"),
    )
    env = root / "env"
    subprocess.run([sys.executable, "-m", "venv", str(env)], check=True)
    r = subprocess.run(
        [
            str(env / "bin" / "python"),
            "-m",
            "pip",
            "install",
            "--quiet",
            "--disable-pip-version-check",
            "--no-input",
            "-c",
            str(REQUIREMENTS),
            str(src),
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    assert r.returncode == 0, r.stdout + r.stderr
    shutil.rmtree(src)
    return env


def outside_env() -> dict[str, str]:
    """The environment of a user's shell: no PYTHONPATH, no virtual environment active."""
    return {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}


def test_installed_study_help_from_another_folder(clean_env, tmp_path):
    r = subprocess.run(
        [str(clean_env / "bin" / "study"), "--help"],
        cwd=tmp_path,
        env=outside_env(),
        capture_output=True,
        text=True,
        check=False,
    )
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("usage: study")
    assert "run" in r.stdout and "check" in r.stdout
    # The packages come from the environment, not from a checkout.
    r = subprocess.run(
        [
            str(clean_env / "bin" / "python"),
            "-c",
            "import harness, hydraulic_actuator, servo_reference, stewart_reference, study\n"
            "for m in (harness, hydraulic_actuator, servo_reference, stewart_reference, study):\n"
            "    print(m.__file__)",
        ],
        cwd=tmp_path,
        env=outside_env(),
        capture_output=True,
        text=True,
        check=True,
    )
    files = r.stdout.split()
    assert len(files) == 5
    for f in files:
        assert Path(f).is_relative_to(clean_env), f


def test_installed_two_case_study_equals_the_checkouts(clean_env, tmp_path):
    require_fmu(PLANT_FMU)
    require_fmu(CONTROLLER_FMU)
    if not COSIM.is_file():
        pytest.fail(f"{COSIM} missing: cargo build --release -p cosim", pytrace=False)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (elsewhere / "two.toml").write_text(TWO_CASES)
    r = subprocess.run(
        [
            str(clean_env / "bin" / "study"),
            "run",
            "two.toml",
            "--serial",
            "--no-progress",
            "--no-plots",
            "--cosim",
            str(COSIM),
        ],
        cwd=elsewhere,
        env=outside_env(),
        capture_output=True,
        text=True,
        check=False,
    )
    assert r.returncode == 0, r.stdout + r.stderr
    # Installed outside a checkout, the default results folder is under the current folder.
    table = elsewhere / "results" / "studies" / "two" / "results.csv"
    assert table.is_file(), r.stdout
    rows = table.read_text().splitlines()
    assert len(rows) == 3, rows  # header and two cases
    mine = runner.run(
        spec.load(elsewhere / "two.toml"), tmp_path / "mine", serial=True, progress=False
    )
    assert len(mine.table) == 2
    assert table.read_bytes() == (tmp_path / "mine" / "results.csv").read_bytes()
