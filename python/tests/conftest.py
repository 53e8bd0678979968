"""Shared fixtures: repository paths and the built FMUs.

The FMUs are looked for in <repo>/dist/ (or in $SERVO_FMU_DIR when set). A missing FMU makes
the tests that need it FAIL, on purpose: a CI run without the build must not pass quietly.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

PYTHON_DIR = Path(__file__).resolve().parents[1]
REPO_ROOT = PYTHON_DIR.parent
if str(PYTHON_DIR) not in sys.path:  # servo_reference, harness (also via pytest.ini)
    sys.path.insert(0, str(PYTHON_DIR))

DIST_DIR = Path(os.environ.get("SERVO_FMU_DIR", REPO_ROOT / "dist"))
PLANT_FMU = DIST_DIR / "HydraulicServo.fmu"
CONTROLLER_FMU = DIST_DIR / "JointSpaceController.fmu"
STEWART_PLANT_FMU = DIST_DIR / "StewartPlatform.fmu"
STEWART_CONTROLLER_FMU = DIST_DIR / "StewartController.fmu"
ALL_FMUS = {
    "plant": PLANT_FMU,
    "controller": CONTROLLER_FMU,
    "stewart_plant": STEWART_PLANT_FMU,
    "stewart_controller": STEWART_CONTROLLER_FMU,
}


def require_fmu(path: Path) -> Path:
    """The FMU's path, or a test failure that says how to get it."""
    if not path.is_file():
        pytest.fail(
            f"FMU not found: {path}\n"
            f"Build the FMUs first (the Rust build packages them into {DIST_DIR}/), "
            f"then run the tests again.",
            pytrace=False,
        )
    return path


@pytest.fixture(scope="session")
def plant_fmu() -> Path:
    return require_fmu(PLANT_FMU)


@pytest.fixture(scope="session")
def controller_fmu() -> Path:
    return require_fmu(CONTROLLER_FMU)


@pytest.fixture(scope="session")
def stewart_plant_fmu() -> Path:
    return require_fmu(STEWART_PLANT_FMU)


@pytest.fixture(scope="session")
def stewart_controller_fmu() -> Path:
    return require_fmu(STEWART_CONTROLLER_FMU)


@pytest.fixture(params=list(ALL_FMUS))
def any_fmu(request) -> Path:
    return require_fmu(ALL_FMUS[request.param])


@pytest.fixture(scope="session")
def plant_reference():
    """The scipy reference model (Radau at rtol 1e-10) over the plant test profile, held on a
    1 ms grid: (params, equilibrium, t, current samples, result). Computed once per session
    (about a minute): the CS and ME comparisons share it."""
    from servo_reference import equilibrium, params_with, simulate
    from servo_reference.profiles import comparison_profile, zoh_samples

    p = params_with()
    eq = equilibrium(p)
    t, u = zoh_samples(comparison_profile(eq["i_hold"]), stop_time=1.0, step=1e-3)
    return p, eq, t, u, simulate(u, t, p, rtol=1e-10)
