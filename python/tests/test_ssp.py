"""The shipped SSP 1.0 archives (dist/Fig8.ssp, dist/StewartShowcase.ssp, written by
scripts/build-fmus.sh with `cosim export-ssp`): their SystemStructure.ssd against the SSP 1.0
XSDs (lxml, the schema files fmpy ships), and Fig. 8 run by a third-party master, libcosim
(libcosimpy 0.0.6, `CosimExecution.from_ssp_file`), against `cosim run` on the same archive.

**What libcosim computes.** libcosim's fixed-step algorithm steps every FMU from t_n, then
reads every output and sets every connected input (outputs read right after the step, before
any input of t_{n+1} is set). The controller's `i_v` has direct feedthrough from `x_p`, `v_p`:
read after its step, it is computed from the plant's `x_p`, `v_p` of t_n, and the plant steps
from t_{n+1} with that current: one communication step of delay in the loop, a Jacobi master
in the strict sense. cosim exchanges at t_{n+1} in stages along direct feedthrough (plant
`x_p`, `v_p` to the controller, then the controller's `i_v`, computed from them, to the
plant) and records after the exchange. libcosim's clock counts integer nanoseconds:
t_n = n·1 000 000 ns / 1e9 and the step it passes is t_{n+1} − t_n (not exactly 1e-3).

So the two masters do not agree to the bit, and must not: the test asserts that libcosim's
trajectories equal **to the bit** those of a Jacobi master written here with fmpy (same
delay, libcosim's clock), and that cosim's differ from them by the delay, within the bounds
measured on Fig. 8 (1 s, 1 ms): |Δx_p| ≤ 2e-4 m (1.4e-4 m measured, at the end of the
quintic's acceleration), |Δv_p| ≤ 6e-3 m/s (4.5e-3 measured), |Δi_v| ≤ 4e-5 A (2.9e-5
measured); both reach 0.20 m.

**What libcosim does not read.** libcosim 0.0.6 drops FMI 2.0 Enumeration variables
("FMI 2.0 Enumeration variable type not supported, variable ... will be ignored") and so
ignores the archive's `reference` and `reference_space` parameters (written as ssv:Integer;
an ssv:Enumeration value makes its SSP parser abort the process). For Fig. 8 they are the
controller's defaults (`quintic`, `joint`), so libcosim runs the same system; the Stewart
showcase's `reference = sine` is not the default, and libcosim would run the default quintic.
"""

from __future__ import annotations

import subprocess
import zipfile
from ctypes import c_double, c_int64
from pathlib import Path

import fmpy
import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from lxml import etree

from conftest import DIST_DIR, REPO_ROOT, require_fmu

COSIM = REPO_ROOT / "target" / "release" / "cosim"
SCHEMA = Path(fmpy.__file__).parent / "ssp" / "schema"
SSV_NS = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
ARCHIVES = {
    "Fig8.ssp": ["HydraulicServo.fmu", "JointSpaceController.fmu"],
    "StewartShowcase.ssp": ["StewartPlatform.fmu", "StewartController.fmu"],
}
# Recorded from both masters: (instance, variable).
RECORDED = [
    ("plant", "x_p"),
    ("plant", "v_p"),
    ("plant", "p_1"),
    ("plant", "p_2"),
    ("controller", "i_v"),
    ("controller", "e"),
]
STEP_NS = 1_000_000  # libcosim's step, in its nanoseconds
STEPS = 1000  # Fig. 8: 1 s


@pytest.fixture(scope="module")
def schemas():
    return (
        etree.XMLSchema(etree.parse(str(SCHEMA / "SystemStructureDescription.xsd"))),
        etree.XMLSchema(etree.parse(str(SCHEMA / "SystemStructureParameterValues.xsd"))),
    )


@pytest.mark.parametrize("archive", sorted(ARCHIVES))
def test_shipped_ssd_validates_against_the_ssp_1_0_xsd(archive, schemas):
    ssd_schema, ssv_schema = schemas
    path = require_fmu(DIST_DIR / archive)
    with zipfile.ZipFile(path) as z:
        names = z.namelist()
        assert names == ["SystemStructure.ssd"] + [f"resources/{f}" for f in ARCHIVES[archive]]
        for fmu in ARCHIVES[archive]:
            assert z.read(f"resources/{fmu}") == (DIST_DIR / fmu).read_bytes(), (
                f"{fmu} is not dist/'s"
            )
        doc = etree.fromstring(z.read("SystemStructure.ssd"))
    ssd_schema.assertValid(doc)
    # The inline parameter sets are `xs:any` (lax) for the SSD schema: validate them as SSV.
    sets = list(doc.iter(f"{{{SSV_NS}}}ParameterSet"))
    assert sets, "no parameter set"
    for s in sets:
        ssv_schema.assertValid(etree.ElementTree(s))


def cosim_run(archive: Path, out: Path) -> np.ndarray:
    if not COSIM.is_file():
        pytest.fail(
            f"{COSIM} not found: build it with cargo build --release -p cosim", pytrace=False
        )
    subprocess.run(
        [str(COSIM), "run", str(archive), "--qualified-names", "--out", str(out)],
        cwd=REPO_ROOT,
        check=True,
        capture_output=True,
    )
    return np.genfromtxt(out, delimiter=",", names=True, deletechars="")


def libcosim_run(archive: Path) -> dict[str, np.ndarray]:
    """Runs the archive in libcosim to its stop time (the step from its
    com.opensimulationplatform annotation) with a time-series observer on RECORDED."""
    from libcosimpy._internal import libcosimc
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.WARNING)
    execution = CosimExecution.from_ssp_file(str(archive))
    index = {s.name.decode(): s.index for s in execution.slave_infos()}
    refs = {
        (name, v.name.decode()): v.reference
        for name, i in index.items()
        for v in execution.slave_variables(i)
    }
    observer = CosimObserver.create_time_series(buffer_size=STEPS + 1)
    execution.add_observer(observer)
    for name, var in RECORDED:
        observer.start_time_series(index[name], refs[(name, var)], CosimVariableType.REAL)
    assert execution.simulate_until(target_time=STEPS * STEP_NS)
    # libcosimpy's time_series_real_samples drops a sample when step 0 is among them (it
    # counts step numbers equal to 0 as unfilled slots), so the C function is called here.
    get = libcosimc().cosim_observer_slave_get_real_samples
    get.restype = c_int64
    out = {}
    n = STEPS + 1
    for name, var in RECORDED:
        values, steps, times = (c_double * n)(), (c_int64 * n)(), (c_int64 * n)()
        got = get(observer.ptr(), index[name], refs[(name, var)], 0, n, values, steps, times)
        assert got == n, f"{name}.{var}: {got} samples"
        assert list(steps) == list(range(n))
        out[f"{name}.{var}"] = np.array(values[:])
        out["time"] = np.array(times[:]) / 1e9
    return out


def open_fmu(path: Path, name: str, reals: dict[str, float]):
    md = read_model_description(str(path))
    fmu = FMU2Slave(
        guid=md.guid,
        unzipDirectory=extract(str(path)),
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName=name,
    )
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu.instantiate()
    for k, v in reals.items():
        fmu.setReal([vr[k]], [v])
    return fmu, vr


def jacobi_master(archive: Path) -> dict[str, np.ndarray]:
    """Fig. 8 with the exchange libcosim does: both FMUs step from t_n, then all outputs are
    read and all inputs set; t_n = n·STEP_NS/1e9, step t_{n+1} − t_n. The Real parameters
    are read from the archive's SSD (the Integer ones are enumerations, which libcosim drops
    and which equal the defaults here)."""
    with zipfile.ZipFile(archive) as z:
        doc = etree.fromstring(z.read("SystemStructure.ssd"))
    reals = {}
    for c in doc.iter("{http://ssp-standard.org/SSP1/SystemStructureDescription}Component"):
        reals[c.get("name")] = {
            p.get("name"): float(p[0].get("value"))
            for p in c.iter(f"{{{SSV_NS}}}Parameter")
            if p[0].tag == f"{{{SSV_NS}}}Real"
        }
    plant, pv = open_fmu(DIST_DIR / "HydraulicServo.fmu", "plant", reals["plant"])
    ctrl, cv = open_fmu(DIST_DIR / "JointSpaceController.fmu", "controller", reals["controller"])
    for f in (plant, ctrl):
        f.setupExperiment(startTime=0.0, stopTime=STEPS * STEP_NS / 1e9)
        f.enterInitializationMode()

    def exchange():
        x_p, v_p = plant.getReal([pv["x_p"], pv["v_p"]])
        (i_v,) = ctrl.getReal([cv["i_v"]])
        ctrl.setReal([cv["x_p"], cv["v_p"]], [x_p, v_p])
        plant.setReal([pv["i_v"]], [i_v])

    # libcosim's initialization: one exchange per simulator in initialization mode, one after.
    for _ in range(2):
        exchange()
    for f in (plant, ctrl):
        f.exitInitializationMode()
    exchange()
    fmus = {"plant": (plant, pv), "controller": (ctrl, cv)}
    rows = []
    for n in range(STEPS + 1):
        if n > 0:
            t, t_next = (n - 1) * STEP_NS / 1e9, n * STEP_NS / 1e9
            plant.doStep(t, t_next - t)
            ctrl.doStep(t, t_next - t)
        # Recorded after the step, before the exchange (libcosim's observer does the same:
        # the values it read after the step).
        rows.append([fmus[name][0].getReal([fmus[name][1][var]])[0] for name, var in RECORDED])
        exchange()
    for f in (plant, ctrl):
        f.terminate()
        f.freeInstance()
    table = np.array(rows)
    return {f"{name}.{var}": table[:, k] for k, (name, var) in enumerate(RECORDED)}


def test_libcosim_runs_the_shipped_fig8_ssp(tmp_path, capfd):
    archive = require_fmu(DIST_DIR / "Fig8.ssp")
    lib = libcosim_run(archive)
    captured = capfd.readouterr()
    warnings = captured.out + captured.err  # libcosim's log (Boost.Log, console sink)
    # The enumeration parameters are dropped (they equal the controller's defaults here).
    assert "variable with name reference will be ignored" in warnings, warnings

    # libcosim is a Jacobi master: to the bit.
    jac = jacobi_master(archive)
    for name in jac:
        differ = np.nonzero(lib[name] != jac[name])[0]
        assert differ.size == 0, (
            f"{name}: libcosim differs from the Jacobi master at {differ.size} "
            f"points, first at step {differ[0]}"
        )

    # cosim on the same archive: the same grid, one step less delay in the loop.
    ours = cosim_run(archive, tmp_path / "fig8.csv")
    assert len(ours["time"]) == STEPS + 1
    np.testing.assert_allclose(lib["time"], ours["time"], rtol=0, atol=1e-15)
    bounds = {"plant.x_p": 2e-4, "plant.v_p": 6e-3, "controller.i_v": 4e-5}
    for name, bound in bounds.items():
        diff = np.abs(lib[name] - ours[name])
        assert 0 < diff.max() <= bound, f"{name}: max |libcosim - cosim| = {diff.max():.3g}"
        # Both start from the same consistent point (libcosim's initial exchanges give the
        # controller's i_v(t_0) from x_p(t_0), as cosim's first exchange): the plant's first
        # step is the same; from t_1 on, libcosim's i_v is computed from x_p(t_{n-1}).
        same = 2 if name.startswith("plant.") else 1
        assert np.all(diff[:same] == 0) and diff[same] > 0, f"{name}: {diff[:3]}"
    for run in (lib, ours):
        assert abs(run["plant.x_p"][-1] - 0.20) < 1e-4


def test_libcosim_loads_the_stewart_ssp():
    """libcosim reads the Stewart archive (two FMUs, eighteen Real connections); its
    `reference = sine` is an Enumeration, which libcosim drops (see the module docstring)."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    log_output_level(CosimLogLevel.WARNING)
    execution = CosimExecution.from_ssp_file(str(require_fmu(DIST_DIR / "StewartShowcase.ssp")))
    assert sorted(s.name.decode() for s in execution.slave_infos()) == ["controller", "plant"]


# Schema violations: each is refused by the XSD (lxml) and by cosim's structural check
# (cosim/src/ssp/xml.rs), which must agree with the XSD on them.
VIOLATIONS = {
    "unknown element": ("    <ssd:Connections>", "    <ssd:Wires/>\n    <ssd:Connections>"),
    "missing attribute": ('<ssd:Connector name="x_p" kind="output">', '<ssd:Connector name="x_p">'),
    "unknown attribute": ('<ssd:Component name="plant"', '<ssd:Component name="plant" fmu="yes"'),
    "out of order": ("    </ssd:Connections>\n", "    </ssd:Connections>\n    <ssd:Elements/>\n"),
    "two values": (
        '<ssv:Real value="60"/></ssv:Parameter>',
        '<ssv:Real value="60"/><ssv:Real value="61"/></ssv:Parameter>',
    ),
    "bad kind": ('kind="output"', 'kind="out"'),
    "no System": None,
}


@pytest.mark.parametrize("case", sorted(VIOLATIONS))
def test_schema_violations_are_refused_by_the_xsd_and_by_cosim(case, schemas, tmp_path):
    ssd_schema, ssv_schema = schemas
    source = require_fmu(DIST_DIR / "Fig8.ssp")
    with zipfile.ZipFile(source) as z:
        entries = {n: z.read(n) for n in z.namelist()}
    text = entries["SystemStructure.ssd"].decode()
    if VIOLATIONS[case] is None:
        start, end = (
            text.index("  <ssd:System "),
            text.index("  </ssd:System>\n") + len("  </ssd:System>\n"),
        )
        text = text[:start] + text[end:]
    else:
        old, new = VIOLATIONS[case]
        assert old in text
        text = text.replace(old, new, 1)
    doc = etree.fromstring(text.encode())
    valid = ssd_schema.validate(doc) and all(
        ssv_schema.validate(etree.ElementTree(s)) for s in doc.iter(f"{{{SSV_NS}}}ParameterSet")
    )
    assert not valid, f"{case}: the XSD accepts it"
    bad = tmp_path / "bad.ssp"
    with zipfile.ZipFile(bad, "w") as z:
        for name, data in entries.items():
            z.writestr(name, text if name == "SystemStructure.ssd" else data)
    if not COSIM.is_file():
        pytest.fail(
            f"{COSIM} not found: build it with cargo build --release -p cosim", pytrace=False
        )
    run = subprocess.run([str(COSIM), "run", str(bad)], capture_output=True, text=True, check=False)
    assert run.returncode == 1, run.stderr
    assert "schema violation (SSP 1.0)" in run.stderr, run.stderr
