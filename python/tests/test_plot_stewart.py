"""plot_stewart.py on small synthetic CSVs of a Stewart platform run."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from PIL import Image, ImageChops

import stewart_reference as sr
from conftest import PYTHON_DIR
from plot_stewart import (
    POSE,
    CsvError,
    Geometry,
    main,
    pick_instants,
    pose_text,
    read_columns,
    read_scenario,
)

SCRIPT = str(PYTHON_DIR / "plot_stewart.py")


def synthetic_run(n=300, duration=1.5):
    """A smooth made-up motion (heave, roll, a little surge and pitch) with every column."""
    t = np.linspace(0.0, duration, n)
    s = np.sin(2 * np.pi * t / duration)
    ref = {
        "x": 0.01 * s,
        "y": np.zeros(n),
        "z": 0.03 * s,
        "roll": np.radians(3.0) * s,
        "pitch": np.radians(1.0) * s,
        "yaw": np.zeros(n),
    }
    data = {"time": t}
    data.update({c: ref[c] * (1 - 0.01 * np.cos(7 * t)) for c in POSE})
    for j, c in enumerate(POSE, start=1):
        data[f"pose_ref[{j}]"] = ref[c]
    for k in range(1, 7):
        phase = k * np.pi / 3
        data[f"e[{k}]"] = 5e-5 * np.sin(9 * t + phase)
        data[f"i_v[{k}]"] = 2e-3 * np.cos(2 * np.pi * t / duration + phase)
        data[f"p_1[{k}]"] = 37e5 + 10e5 * np.sin(2 * np.pi * t / duration + phase)
        data[f"p_2[{k}]"] = 74e5 - 20e5 * np.sin(2 * np.pi * t / duration + phase)
        data[f"F_leg[{k}]"] = 452.0 + 50.0 * np.sin(3 * t + phase)
        data[f"x_p[{k}]"] = 0.15 + 0.04 * np.sin(2 * np.pi * t / duration + phase)
    data["saturated"] = ((t > 0.2) & (t < 0.3)).astype(float)
    return data


def write_csv(path, data, columns):
    with open(path, "w") as f:
        f.write(",".join(columns) + "\n")
        for k in range(len(data["time"])):
            f.write(",".join(repr(float(data[c][k])) for c in columns) + "\n")


def all_columns(data):
    return list(data)


def without_forces_and_pistons(data):
    return [c for c in data if not c.startswith(("F_leg[", "x_p["))]


def check_png(path, min_w=800, min_h=600):
    assert path.is_file(), f"{path} not written"
    with Image.open(path) as im:
        im.verify()  # a whole, uncorrupted PNG
    with Image.open(path) as im:
        assert im.format == "PNG"
        w, h = im.size
        assert min_w <= w <= 4000 and min_h <= h <= 4000, im.size
        # not blank: many colours drawn
        colours = im.convert("RGB").getcolors(maxcolors=1 << 20)
        assert colours is None or len(colours) > 50
    assert path.stat().st_size > 20_000


def check_gif(path):
    assert path.is_file(), f"{path} not written"
    with Image.open(path) as im:
        assert im.format == "GIF"
        w, h = im.size
        assert 200 <= w <= 1500 and 200 <= h <= 1500, im.size
        assert im.n_frames > 1
        im.seek(0)
        first = im.convert("RGB")
        im.seek(im.n_frames // 4)  # a quarter period on: the platform moved
        later = im.convert("RGB")
        assert ImageChops.difference(first, later).getbbox() is not None
        n = im.n_frames
    assert path.stat().st_size < 3_000_000
    return n


def test_command_line_with_every_column(tmp_path):
    data = synthetic_run(n=300, duration=1.2)
    csv = tmp_path / "run.csv"
    write_csv(csv, data, all_columns(data))
    out, drawing, gif = tmp_path / "run.png", tmp_path / "platform.png", tmp_path / "run.gif"
    res = subprocess.run(
        [
            sys.executable,
            SCRIPT,
            str(csv),
            str(out),
            "--drawing",
            str(drawing),
            "--gif",
            str(gif),
            "--fps",
            "10",
            "--title",
            "synthetic run",
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    assert res.returncode == 0, res.stderr
    check_png(out, min_h=1000)  # four rows of panels
    check_png(drawing)
    frames = check_gif(gif)
    assert frames == 13  # 1.2 s at 10 frames per simulated second


def test_without_leg_forces_and_pistons(tmp_path):
    """stewart_combined.toml records no F_leg, x_p: the history has three rows, the drawing
    needs only the pose."""
    data = synthetic_run(n=200, duration=1.0)
    csv = tmp_path / "combined.csv"
    write_csv(csv, data, without_forces_and_pistons(data))
    out, drawing, gif = tmp_path / "c.png", tmp_path / "c_platform.png", tmp_path / "c.gif"
    assert (
        main(
            [
                str(csv),
                str(out),
                "--drawing",
                str(drawing),
                "--gif",
                str(gif),
                "--fps",
                "10",
                "--instants",
                "0,0.25,0.75",
            ]
        )
        == 0
    )
    check_png(out)
    check_png(drawing, min_w=600)
    check_gif(gif)
    with Image.open(out) as im:
        assert im.size[1] < 1200  # three rows, not four


def test_pose_only(tmp_path):
    """Only time and the pose: every other panel says "not recorded", nothing fails."""
    data = synthetic_run(n=100, duration=1.0)
    csv = tmp_path / "pose.csv"
    write_csv(csv, data, ["time", *POSE])
    assert (
        main([str(csv), str(tmp_path / "p.png"), "--drawing", str(tmp_path / "p_platform.png")])
        == 0
    )
    check_png(tmp_path / "p.png")
    check_png(tmp_path / "p_platform.png")


def test_missing_pose_columns_fail_clearly(tmp_path):
    data = synthetic_run(n=50)
    csv = tmp_path / "no_pose.csv"
    write_csv(csv, data, [c for c in data if c not in ("roll", "pitch", "yaw")])
    out = tmp_path / "never.png"
    res = subprocess.run(
        [sys.executable, SCRIPT, str(csv), str(out), "--gif", str(tmp_path / "never.gif")],
        capture_output=True,
        text=True,
        check=False,
    )
    assert res.returncode == 2
    assert "missing column(s) roll, pitch, yaw" in res.stderr
    assert "Traceback" not in res.stderr
    assert not out.exists() and not (tmp_path / "never.gif").exists()
    with pytest.raises(CsvError, match=r"missing column\(s\) roll, pitch, yaw"):
        read_columns(csv)


def test_usage(capsys):
    with pytest.raises(SystemExit) as exit_:
        main([])
    assert exit_.value.code == 2 and "usage" in capsys.readouterr().err


def test_geometry_is_the_reference_models():
    """The drawn legs join a_k to p + R b_k: their lengths are the reference model's inverse
    kinematics, and at home every piston is at mid-stroke."""
    geom = Geometry()
    p = sr.params_with()
    for pose in ([0, 0, 0, 0, 0, 0], [0.01, -0.02, 0.04, 0.05, -0.03, 0.02]):
        fr = geom.frame(pose)
        np.testing.assert_allclose(
            fr["length"], 1e3 * sr.inverse_kinematics(pose, p)["l"], rtol=1e-12
        )
        np.testing.assert_allclose(
            fr["body_end"][:, :2] - geom.a[:, :2],
            geom.body * (fr["B"] - geom.a)[:, :2] / fr["length"][:, None],
        )
    np.testing.assert_allclose(
        geom.frame(np.zeros(6))["length"] - geom.l_0, geom.stroke / 2, rtol=1e-12
    )


def test_instants_include_the_extremes():
    data = synthetic_run()
    poses = np.column_stack([data[c] for c in POSE])
    idx = pick_instants(data["time"], poses, Geometry(), 5)
    assert len(idx) == 5 and idx[0] == 0 and np.all(np.diff(idx) > 0)
    z = data["z"][idx]
    assert np.isclose(z.max(), data["z"].max(), atol=1e-4)
    assert np.isclose(z.min(), data["z"].min(), atol=1e-4)
    assert "-0.0" not in pose_text([-1e-9, 0, 0, -1e-9, 0, 0])


def test_scenario_gives_title_and_geometry(tmp_path):
    """A scenario file gives the title and the platform's geometry parameters; the others are
    not the drawing's. Format 2 is TOML (the platform found by its FMU); format 1 is not (a
    key and a table both named plant) and is read line by line."""
    toml = tmp_path / "s.toml"
    toml.write_text(
        'format = 2\ndescription = "a \\"test\\" run"  # note\n'
        '[[fmu]]\nname = "platform"\npath = "../dist/StewartPlatform.fmu"\n'
        "parameters = { r_a = 0.9, m_pl = 300 }   # m, kg\n"
        '[[fmu]]\nname = "controller"\npath = "../dist/StewartController.fmu"\n'
        "[fmu.parameters]\nl_0 = 2.0\n"
    )
    description, geometry = read_scenario(toml)
    assert description == 'a "test" run'
    assert geometry == {"r_a": 0.9}
    assert Geometry(geometry).r_a == 900.0
    toml.write_text(
        'format = 1\ndescription = "a \\"test\\" run"  # note\n'
        'plant = "../dist/StewartPlatform.fmu"\n[plant]\nr_a = 0.9   # m\n'
        "m_pl = 300\n[controller]\nl_0 = 2.0\n"
    )
    assert read_scenario(toml) == ('a "test" run', {"r_a": 0.9})
    # The shipped showcase (format 2) keeps the default geometry.
    assert read_scenario(PYTHON_DIR.parent / "scenarios" / "stewart_showcase.toml")[1] == {}
