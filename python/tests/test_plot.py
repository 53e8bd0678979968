"""plot_fig8.py on a small synthetic CSV."""

from __future__ import annotations

import struct
import subprocess
import sys
import zlib

import numpy as np
import pytest

from conftest import PYTHON_DIR
from plot_fig8 import REQUIRED, CsvError, plot_fig8, read_columns

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def write_csv(path, columns, n=200):
    t = np.linspace(0, 1, n)
    s = np.clip((t - 0.1) / 0.5, 0, 1)
    x_ref = 0.10 + 0.10 * (10 * s**3 - 15 * s**4 + 6 * s**5)
    v_ref = 0.10 * (30 * s**2 - 60 * s**3 + 30 * s**4) / 0.5
    x_p = x_ref - 5e-5 * np.sin(2 * np.pi * 3 * t)
    v_p = v_ref - 5e-5 * 2 * np.pi * 3 * np.cos(2 * np.pi * 3 * t)
    data = {
        "time": t,
        "x_p": x_p,
        "v_p": v_p,
        "x_ref": x_ref,
        "v_ref": v_ref,
        "e": x_ref - x_p,
        "i_v": 3e-3 * np.sin(np.pi * s),
        "p_1": 43e5 - 20e5 * s,
        "p_2": 68e5 - 50e5 * s,
        "saturated": np.zeros(n),
    }
    with open(path, "w") as f:
        f.write(",".join(columns) + "\n")
        for k in range(n):
            f.write(",".join(repr(float(data[c][k])) for c in columns) + "\n")
    return data


def png_info(path):
    """Width, height of a PNG, after checking its signature and the IHDR chunk's CRC."""
    raw = path.read_bytes()
    assert raw[:8] == PNG_SIGNATURE, "not a PNG"
    length, kind = struct.unpack(">I4s", raw[8:16])
    assert kind == b"IHDR" and length == 13
    ihdr = raw[16:29]
    (crc,) = struct.unpack(">I", raw[29:33])
    assert crc == zlib.crc32(b"IHDR" + ihdr)
    assert raw[-8:-4] == b"IEND"
    return struct.unpack(">II", ihdr[:8])


def test_plot_writes_a_sensible_png(tmp_path):
    csv = tmp_path / "run.csv"
    write_csv(csv, [*list(REQUIRED), "saturated"])
    png = plot_fig8(csv, tmp_path / "fig8.png")
    assert png.is_file()
    width, height = png_info(png)
    assert 800 <= width <= 3000 and 600 <= height <= 3000
    assert png.stat().st_size > 20_000  # six panels with curves and labels, not blank


def test_columns_are_read_in_si(tmp_path):
    csv = tmp_path / "run.csv"
    # any column order, extra columns ignored
    want = write_csv(
        csv, ["p_2", "i_v", "time", "e", "x_p", "v_p", "saturated", "x_ref", "v_ref", "p_1"]
    )
    got = read_columns(csv)
    for c in REQUIRED:
        np.testing.assert_array_equal(got[c], want[c])


def test_missing_column_is_a_clear_error(tmp_path):
    csv = tmp_path / "bad.csv"
    write_csv(csv, [c for c in REQUIRED if c != "v_ref"])
    with pytest.raises(CsvError, match=r"missing column\(s\) v_ref"):
        plot_fig8(csv, tmp_path / "never.png")
    assert not (tmp_path / "never.png").exists()


def test_command_line(tmp_path):
    good, bad = tmp_path / "good.csv", tmp_path / "bad.csv"
    write_csv(good, list(REQUIRED))
    write_csv(bad, [c for c in REQUIRED if c not in ("p_1", "p_2")])
    script = str(PYTHON_DIR / "plot_fig8.py")
    ok = subprocess.run(
        [sys.executable, script, str(good), str(tmp_path / "a.png")],
        capture_output=True,
        text=True,
        check=False,
    )
    assert ok.returncode == 0, ok.stderr
    png_info(tmp_path / "a.png")
    fail = subprocess.run(
        [sys.executable, script, str(bad), str(tmp_path / "b.png")],
        capture_output=True,
        text=True,
        check=False,
    )
    assert fail.returncode == 2
    assert "missing column(s) p_1, p_2" in fail.stderr
    assert "Traceback" not in fail.stderr
    usage = subprocess.run([sys.executable, script], capture_output=True, text=True, check=False)
    assert usage.returncode == 2 and "usage" in usage.stderr
