"""A small fmpy co-simulation master for the two FMUs (FMI 2.0 co-simulation, FMU2Slave).

- ``simulate_plant`` drives the plant alone with zero-order-hold current samples;
  ``simulate_plant_me`` does the same through the plant's Model Exchange face, integrated by
  fmpy's CVode with the current's steps as input events.
- ``cosimulate`` couples plant and controller: plant x_p, v_p -> controller x_p, v_p;
  controller i_v -> plant i_v, on the grid t_n = n*h.

Parameters are given by name; Real, Integer, Boolean, String and Enumeration variables are
set with the matching fmi2Set* call (an enumeration may be given by its item name).
"""

from __future__ import annotations

import shutil
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

#: The controller outputs recorded by ``cosimulate`` (controller.md).
CONTROLLER_OUTPUTS = ("i_v", "x_ref", "v_ref", "a_ref", "e", "F_cmd", "saturated")


class Slave:
    """An instantiated FMU2Slave plus its variables by name."""

    def __init__(self, path: str | Path, instance_name: str | None = None):
        self.path = Path(path)
        if not self.path.is_file():
            raise FileNotFoundError(f"FMU not found: {self.path}")
        self.md = read_model_description(str(self.path))
        if self.md.coSimulation is None:
            raise ValueError(f"{self.path} has no co-simulation interface")
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.unzipdir = extract(str(self.path))
        self.fmu = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=self.unzipdir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=instance_name or self.path.stem,
        )
        self.fmu.instantiate()
        self._initialised = False

    # -- variables ---------------------------------------------------------------------------
    def var(self, name: str):
        try:
            return self.vars[name]
        except KeyError:
            raise KeyError(f"{self.path.name} has no variable {name!r}") from None

    def names(self, causality: str) -> list[str]:
        return [v.name for v in self.md.modelVariables if v.causality == causality]

    def set(self, name: str, value) -> None:
        v = self.var(name)
        vr = [v.valueReference]
        if v.type == "Real":
            self.fmu.setReal(vr, [float(value)])
        elif v.type == "Boolean":
            self.fmu.setBoolean(vr, [bool(value)])
        elif v.type in ("Integer", "Enumeration"):
            if isinstance(value, str):
                items = v.declaredType.items if v.declaredType is not None else []
                by_name = {it.name: int(it.value) for it in items}
                if value not in by_name:
                    raise ValueError(f"{name}: {value!r} is not one of {sorted(by_name)}")
                value = by_name[value]
            self.fmu.setInteger(vr, [int(value)])
        elif v.type == "String":
            self.fmu.setString(vr, [str(value)])
        else:
            raise TypeError(f"{name}: unsupported variable type {v.type}")

    def set_many(self, values: Mapping[str, object]) -> None:
        for name, value in values.items():
            self.set(name, value)

    def get(self, name: str):
        v = self.var(name)
        vr = [v.valueReference]
        if v.type == "Real":
            return self.fmu.getReal(vr)[0]
        if v.type == "Boolean":
            return bool(self.fmu.getBoolean(vr)[0])
        if v.type in ("Integer", "Enumeration"):
            return self.fmu.getInteger(vr)[0]
        if v.type == "String":
            return self.fmu.getString(vr)[0]
        raise TypeError(f"{name}: unsupported variable type {v.type}")

    def get_reals(self, names: Sequence[str]) -> list[float]:
        return list(self.fmu.getReal([self.var(n).valueReference for n in names]))

    # -- life cycle ----------------------------------------------------------------------------
    def initialise(
        self, start_time: float, stop_time: float, tolerance: float | None = None
    ) -> None:
        self.fmu.setupExperiment(tolerance=tolerance, startTime=start_time, stopTime=stop_time)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        self._initialised = True

    def do_step(self, t: float, h: float) -> None:
        self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)

    def close(self) -> None:
        try:
            if self._initialised:
                self.fmu.terminate()
        finally:
            try:
                self.fmu.freeInstance()
            finally:
                shutil.rmtree(self.unzipdir, ignore_errors=True)


@contextmanager
def open_slave(path: str | Path, instance_name: str | None = None) -> Iterator[Slave]:
    s = Slave(path, instance_name)
    try:
        yield s
    finally:
        s.close()


def _record(names: Sequence[str], n: int, slave: Slave) -> dict[str, np.ndarray]:
    out = {}
    for name in names:
        dtype = bool if slave.var(name).type == "Boolean" else float
        out[name] = np.zeros(n, dtype=dtype)
    return out


def simulate_plant(
    plant_fmu: str | Path,
    t_grid: Sequence[float],
    current: Sequence[float],
    params: Mapping[str, object] | None = None,
    outputs: Sequence[str] = ("x_p", "v_p", "p_1", "p_2"),
) -> dict[str, np.ndarray]:
    """Drive the plant FMU alone: at each t_k set i_v = current[k] and step to t_{k+1}.

    Returns the requested outputs at every grid point (t_0 = after initialisation) and the
    calculated parameters ``i_hold`` and ``K_1``.
    """
    t = np.asarray(t_grid, dtype=float)
    u = np.asarray(current, dtype=float)
    if u.size < t.size - 1:
        raise ValueError("need one current sample per communication step")
    with open_slave(plant_fmu, "plant") as plant:
        plant.set_many(params or {})
        plant.initialise(t[0], t[-1])
        rec = {name: np.zeros(t.size) for name in outputs}
        vals = plant.get_reals(outputs)
        for name, v in zip(outputs, vals):
            rec[name][0] = v
        i_hold = plant.get("i_hold")
        K_1 = plant.get("K_1")
        for k in range(t.size - 1):
            plant.set("i_v", u[k])
            plant.do_step(t[k], t[k + 1] - t[k])
            for name, v in zip(outputs, plant.get_reals(outputs)):
                rec[name][k + 1] = v
    rec["time"] = t
    rec["i_v"] = u[: t.size]
    rec["i_hold"] = i_hold
    rec["K_1"] = K_1
    return rec


def zoh_signal(
    names: str | Sequence[str], t_grid: Sequence[float], samples: Sequence
) -> np.ndarray:
    """A zero-order hold as an fmpy input signal: sample k holds over [t_k, t_k+1), each
    change a step (the time written twice), which fmpy's Model Exchange loop takes as an
    input event (it sets continuous inputs only at output points and events). ``names`` is one
    input (``samples`` of shape (n,)) or several (``samples`` of shape (n, len(names)))."""
    single = isinstance(names, str)
    names = [names] if single else list(names)
    t = np.asarray(t_grid, dtype=float)
    u = np.asarray(samples, dtype=float)
    u = u.reshape(-1, 1) if single else u
    u = u[: t.size]
    rows = [(t[0], *u[0])]
    for k in range(1, t.size):
        rows.append((t[k], *u[k - 1]))
        if k < len(u) and np.any(u[k] != u[k - 1]):
            rows.append((t[k], *u[k]))
    return np.array(rows, dtype=[("time", float)] + [(n, float) for n in names])


def simulate_plant_me(
    plant_fmu: str | Path,
    t_grid: Sequence[float],
    current: Sequence[float],
    rtol: float = 1e-6,
    params: Mapping[str, object] | None = None,
    outputs: Sequence[str] = ("x_p", "v_p", "p_1", "p_2"),
) -> dict[str, np.ndarray]:
    """The plant as Model Exchange under fmpy's CVode at relative tolerance ``rtol``, the
    current held as in :func:`simulate_plant`. Returns the outputs at the grid points (after
    any event there) and ``events``: the times of the events fmpy handled (input steps, state
    events), with ``rows``, every row fmpy recorded."""
    from fmpy import simulate_fmu

    t = np.asarray(t_grid, dtype=float)
    rows = simulate_fmu(
        str(plant_fmu),
        fmi_type="ModelExchange",
        solver="CVode",
        start_time=t[0],
        stop_time=t[-1],
        output_interval=t[1] - t[0],
        relative_tolerance=rtol,
        start_values=dict(params or {}),
        input=zoh_signal("i_v", t, current),
        output=list(outputs),
    )
    times = rows["time"]
    rec = {}
    # The last row of each grid time (after an event there).
    index = np.searchsorted(times, t, side="right") - 1
    for name in outputs:
        rec[name] = np.asarray(rows[name], dtype=float)[index]
    rec["time"] = t
    rec["events"] = times[np.r_[np.diff(times) == 0, False]]
    rec["rows"] = rows
    return rec


def cosimulate(
    plant_fmu: str | Path,
    controller_fmu: str | Path,
    stop_time: float,
    step: float,
    plant_params: Mapping[str, object] = {},
    controller_params: Mapping[str, object] = {},
) -> dict[str, np.ndarray]:
    """Closed loop of plant and controller on the grid t_n = n*step, 0 <= t_n <= stop_time.

    Each communication point: controller.x_p, v_p <- plant outputs at t_n; read the controller's
    outputs (i_v is direct feedthrough: computed from the inputs just set); record; plant.i_v <-
    controller.i_v; both doStep(t_n, step). Returns a dict of arrays: ``time``, every plant
    output, the controller outputs (``CONTROLLER_OUTPUTS``), plus the scalars ``i_hold``.
    """
    n_steps = int(round(stop_time / step))
    if n_steps < 1 or abs(n_steps * step - stop_time) > 1e-9 * max(1.0, stop_time):
        raise ValueError("stop_time must be a positive multiple of step")
    with open_slave(plant_fmu, "plant") as plant, open_slave(controller_fmu, "controller") as ctrl:
        plant_out = plant.names("output")
        clash = set(plant_out) & set(CONTROLLER_OUTPUTS)
        if clash:
            raise ValueError(f"plant and controller outputs share names {sorted(clash)}")
        plant.set_many(plant_params)
        ctrl.set_many(controller_params)
        plant.initialise(0.0, stop_time)
        ctrl.initialise(0.0, stop_time)
        n = n_steps + 1
        rec = {"time": np.arange(n) * step}
        rec.update(_record(plant_out, n, plant))
        rec.update(_record(CONTROLLER_OUTPUTS, n, ctrl))
        for k in range(n):
            t = k * step
            for name in plant_out:
                rec[name][k] = plant.get(name)
            ctrl.set("x_p", rec["x_p"][k])
            ctrl.set("v_p", rec["v_p"][k])
            for name in CONTROLLER_OUTPUTS:
                rec[name][k] = ctrl.get(name)
            if k == n_steps:
                break
            plant.set("i_v", rec["i_v"][k])
            plant.do_step(t, step)
            ctrl.do_step(t, step)
        rec["i_hold"] = plant.get("i_hold")
    return rec


def cosimulate_connected(
    fmus: Mapping[str, str | Path],
    connections: Sequence[str],
    record: Sequence[str],
    stop_time: float,
    step: float,
    params: Mapping[str, Mapping[str, object]] | None = None,
) -> dict[str, np.ndarray]:
    """A closed loop of any FMUs on the grid t_n = n*step, in the Rust master's order.

    ``fmus`` maps instance names to archives; ``connections`` are ``"a.out -> b.in"`` (Real),
    applied in the order given at every communication point; then the ``record`` variables
    (``"a.name"``) are read; then, unless t_n is the stop time, every FMU steps in the order
    of ``fmus``. ``params`` maps instance names to their parameter values (set before
    initialisation). Returns ``time`` and one array per recorded variable, under its
    qualified name.
    """
    n_steps = int(round(stop_time / step))
    if n_steps < 1 or abs(n_steps * step - stop_time) > 1e-9 * max(1.0, stop_time):
        raise ValueError("stop_time must be a positive multiple of step")

    def split(ref: str) -> tuple[str, str]:
        name, _, var = ref.partition(".")
        if name not in fmus or not var:
            raise ValueError(f"{ref!r} is not instance.variable of {sorted(fmus)}")
        return name, var

    links = []
    for c in connections:
        src, _, dst = (s.strip() for s in c.partition("->"))
        links.append((split(src), split(dst)))
    probes = [split(r) for r in record]
    slaves: dict[str, Slave] = {}
    try:
        for name, path in fmus.items():
            slaves[name] = Slave(path, name)
            slaves[name].set_many((params or {}).get(name, {}))
        for s in slaves.values():
            s.initialise(0.0, stop_time)
        vr = {
            (n, v): slaves[n].var(v).valueReference
            for n, v in [x for link in links for x in link] + probes
        }
        n = n_steps + 1
        rec = {"time": np.arange(n) * step}
        for r in record:
            rec[r] = np.zeros(n)
        for k in range(n):
            t = k * step
            for (sn, sv), (dn, dv) in links:
                value = slaves[sn].fmu.getReal([vr[(sn, sv)]])[0]
                slaves[dn].fmu.setReal([vr[(dn, dv)]], [value])
            for r, (pn, pv) in zip(record, probes):
                v = slaves[pn].var(pv)
                if v.type == "Boolean":
                    rec[r][k] = float(slaves[pn].fmu.getBoolean([v.valueReference])[0])
                else:
                    rec[r][k] = slaves[pn].fmu.getReal([v.valueReference])[0]
            if k == n_steps:
                break
            for s in slaves.values():
                s.do_step(t, step)
    finally:
        for s in slaves.values():
            s.close()
    return rec
