"""The all-platform archives (target/fmu-all/, written by scripts/test.sh with
`scripts/build-fmus.sh --all-platforms --out target/fmu-all`) through fmpy: the model
description still validates, fmpy sees the linux64 and win64 binaries, and it simulates the
linux64 one out of the archive that also holds win64 and aarch64-linux.

Skipped when target/fmu-all/ was not built, unless SERVO_FMUS_REQUIRE_PLATFORMS=1 (CI).
"""

from __future__ import annotations

import os
import zipfile

import pytest
from fmpy import simulate_fmu, supported_platforms
from fmpy.validation import validate_fmu

from conftest import REPO_ROOT

ALL_DIR = REPO_ROOT / "target" / "fmu-all"
IDS = ["HydraulicServo", "JointSpaceController", "StewartPlatform", "StewartController"]


def _archive(identifier: str):
    path = ALL_DIR / f"{identifier}.fmu"
    if not path.is_file():
        if os.environ.get("SERVO_FMUS_REQUIRE_PLATFORMS") == "1":
            pytest.fail(
                f"{path} is missing (scripts/build-fmus.sh --all-platforms --out target/fmu-all)"
            )
        pytest.skip(
            f"{path} was not built (scripts/build-fmus.sh --all-platforms --out target/fmu-all)"
        )
    return path


@pytest.mark.parametrize("identifier", IDS)
def test_all_platform_archive_validates_and_lists_its_platforms(identifier):
    path = _archive(identifier)
    assert validate_fmu(str(path)) == []
    names = zipfile.ZipFile(path).namelist()
    for folder, ext in [("linux64", "so"), ("win64", "dll"), ("aarch64-linux", "so")]:
        assert f"binaries/{folder}/{identifier}.{ext}" in names, names
    platforms = supported_platforms(str(path))
    assert "linux64" in platforms and "win64" in platforms, platforms


def test_fmpy_simulates_the_linux64_binary_of_an_all_platform_archive():
    path = _archive("HydraulicServo")
    result = simulate_fmu(str(path), stop_time=0.05, output_interval=1e-3, output=["x_p"])
    assert len(result) == 51
    assert abs(result["x_p"][-1] - result["x_p"][0]) < 1e-3
