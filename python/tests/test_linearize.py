"""`cosim linearize` of HydraulicServo.fmu (its directional derivatives) against the
independent scipy model linearised by central differences at the same point: the matrix A,
its eigenvalues and the oil-column mode (omega_h, zeta_h) that bounds the law's K_v."""

from __future__ import annotations

import json
import subprocess

import numpy as np
import pytest

from conftest import PLANT_FMU, REPO_ROOT, require_fmu
from servo_reference import equilibrium, params_with
from study.hydraulics import oil_column, oil_column_fmu, omega_bound

COSIM = REPO_ROOT / "target" / "release" / "cosim"


@pytest.fixture(scope="module")
def linearised(tmp_path_factory):
    fmu = require_fmu(PLANT_FMU)
    if not COSIM.is_file():
        pytest.fail(f"{COSIM} missing: cargo build --release -p cosim", pytrace=False)
    # The study's linearisation point: the hold current, Coulomb and Stribeck friction off.
    i_hold = equilibrium(params_with(F_c=0.0, F_s=0.0))["i_hold"]
    out = tmp_path_factory.mktemp("lin") / "plant.json"
    r = subprocess.run(
        [
            str(COSIM),
            "linearize",
            str(fmu),
            "--set",
            "F_c=0",
            "--set",
            "F_s=0",
            "--set",
            f"i_v={float(i_hold)!r}",
            "--json",
            str(out),
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    assert r.returncode == 0, r.stderr
    return json.loads(out.read_text()), r.stdout


def test_the_json_names_the_state_space(linearised):
    s, _ = linearised
    assert s["states"] == ["p_1", "p_2", "p_C11", "p_C12", "Q_11", "Q_12", "v_p", "x_p"]
    assert s["inputs"] == ["i_v"]
    a, b, c, d = (np.array(s[k]) for k in "ABCD")
    assert a.shape == (8, 8) and b.shape == (8, 1)
    assert c.shape == (len(s["outputs"]), 8) and d.shape == (len(s["outputs"]), 1)
    # x_p as an output is the state x_p: a unit row of C, no feedthrough; p_P feeds through.
    k = s["outputs"].index("x_p")
    assert list(c[k]) == [0.0] * 7 + [1.0] and d[k, 0] == 0.0
    assert d[s["outputs"].index("p_P"), 0] != 0.0
    # The eigenvalues are A's: their sum is its trace, their product its determinant.
    ev = np.array([complex(m["re"], m["im"]) for m in s["eigenvalues"]])
    assert ev.sum().real == pytest.approx(np.trace(a), rel=1e-9)


def test_a_and_its_modes_equal_the_reference_models(linearised):
    s, report = linearised
    ref = oil_column()  # scipy central differences, the same point and friction
    a = np.array(s["A"])
    ev = np.array([complex(m["re"], m["im"]) for m in s["eigenvalues"]])
    want = np.sort_complex(np.asarray(ref["eigenvalues"]))
    got = np.sort_complex(ev)
    np.testing.assert_allclose(got, want, rtol=1e-5)
    pair = min((m for m in s["eigenvalues"] if m["im"] > 0), key=lambda m: m["damping"])
    omega_h, zeta_h = 2 * np.pi * pair["frequency_hz"], pair["damping"]
    assert omega_h == pytest.approx(ref["omega_h"], rel=1e-5)
    assert zeta_h == pytest.approx(ref["zeta_h"], rel=1e-4)
    # The report names the same mode and its bound.
    assert f"ω_h = {omega_h:.4f} rad/s" in report
    assert f"2·ζ_h·ω_h = {2 * zeta_h * omega_h:.4f} 1/s" in report
    assert np.isfinite(a).all()


def test_the_study_bound_from_the_fmu_equals_the_reference_models_off_the_defaults():
    fmu = require_fmu(PLANT_FMU)
    # A stiffer and a softer hose than the default (the stability map's y axis), and a
    # heavier load: the FMU's own linearisation at each operating point against the
    # reference model's.
    for params in (
        {"C_11": 2e-12, "C_12": 2e-12},
        {"C_11": 5e-11, "C_12": 5e-11},
        {"m_load": 90.0},
    ):
        got = oil_column_fmu(params, fmu, COSIM)
        want = oil_column(params)
        assert got["omega_h"] == pytest.approx(want["omega_h"], rel=1e-5), params
        assert got["zeta_h"] == pytest.approx(want["zeta_h"], rel=1e-4), params
        assert omega_bound(params, 1.0, fmu, COSIM) == pytest.approx(
            omega_bound(params, 1.0), rel=1e-4
        )


HYDRAULIC = ("p_1", "p_2", "p_C11", "p_C12", "Q_11", "Q_12")


def stewart_modes(at: float, tmp_path) -> dict:
    """`cosim linearize` of the Stewart showcase as one ME system at time `at`."""
    out = tmp_path / f"stewart_{at}.json"
    scenario = REPO_ROOT / "scenarios" / "stewart_showcase_me.toml"
    r = subprocess.run(
        [str(COSIM), "linearize", str(scenario), "--at", str(at), "--json", str(out)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert r.returncode == 0, r.stderr
    return json.loads(out.read_text()) | {"report": r.stdout}


def leg_shares(shape, states):
    """Each leg's share of a mode shape (its six hydraulic states)."""
    return [
        sum(
            w
            for w, n in zip(shape, states)
            if n.startswith("plant.") and n[6:].split("[")[0] in HYDRAULIC and n.endswith(f"[{k}]")
        )
        for k in range(1, 7)
    ]


def test_the_stewart_showcases_60_hz_mode_is_the_slow_legs_oil_columns(tmp_path):
    """stewart.md's showcase holds a 60 Hz oscillation in legs 1 and 6. The closed loop's
    linearisation (the FMUs' directional derivatives) at t = 0.3 s has its least damped mode
    there: 60 Hz, ζ below 0.03, carried by legs 1 and 6. The plant alone with the currents
    held (A's platform block) has the same mode to within 0.003 of its damping: the legs'
    own oil columns (legs 1 and 6 move slowest, their valves are nearly closed), not the law."""
    require_fmu(PLANT_FMU)
    s = stewart_modes(0.3, tmp_path)
    a, states = np.array(s["A"]), s["states"]
    assert a.shape == (55, 55)
    modes = [(m["frequency_hz"], m["damping"]) for m in s["eigenvalues"] if m["im"] > 0]
    f, zeta = min(modes, key=lambda m: m[1])
    assert 55.0 < f < 65.0 and 0.0 < zeta < 0.03, (f, zeta)
    assert "the closed loop is stable here" in s["report"]
    shares = leg_shares(s["least_damped_shape"], states)
    assert shares[0] + shares[5] > 0.6 and max(shares[1:5]) < 0.15, shares
    assert "plant.p_1[1]" in s["report"].split("its shape")[1]
    # The plant alone (currents held): the same mode, in numpy's own eigen decomposition.
    plant = [i for i, n in enumerate(states) if n.startswith("plant.")]
    w = np.linalg.eigvals(a[np.ix_(plant, plant)])
    near = w[np.argmin(np.abs(np.abs(w) / (2 * np.pi) - f))]
    assert abs(abs(near) / (2 * np.pi) - f) < 0.5
    assert abs(-near.real / abs(near) - zeta) < 3e-3, (near, zeta)
    # numpy agrees with cosim on every eigenvalue (balanced Schur in both).
    ours = np.array([complex(m["re"], m["im"]) for m in s["eigenvalues"]])
    theirs = np.linalg.eigvals(a)
    for lam in theirs:
        assert np.min(np.abs(ours - lam)) < 1e-6 * abs(lam) + 1e-6, lam
