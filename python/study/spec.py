"""Study files: read, check against the scenario and the FMUs' model descriptions, and the
cases they define (studies/README.md has the format).

Everything that can be wrong with a study file is found here, before any run, and named by
its key (``vary[2].distribution``, ``metrics.error``): unknown keys and parameters, wrong types,
empty grids, bad distributions. A case is reproducible from the file and its index alone: grid
quantities from the index (row-major over the grids, in file order), random ones from
``numpy.random.default_rng([seed, index])``, drawn in file order.
"""

from __future__ import annotations

import hashlib
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

#: The study format version this module reads and studies/README.md documents.
FORMAT_VERSION = 1

DISTRIBUTIONS = {
    "normal": ("mean", "std"),
    "uniform": ("low", "high"),
    "lognormal": ("median", "sigma"),
    "truncnormal": ("mean", "std", "low", "high"),
}

#: Metric roles: (key, what it names, how many variables).
METRIC_ROLES = {
    "error": "tracking error signals (m): peak, RMS, end value, settling, oscillation",
    "current": "valve currents (A): peak",
    "saturated": "Boolean saturation flags: fraction of time saturated",
    "pressure": "chamber pressures (Pa): minimum and maximum",
    "cavitating": "Boolean cavitation flags: whether and how long",
}
METRIC_OPTIONS = {"settling_band": 0.02, "oscillation_window": 0.5, "oscillation_threshold": 1e-5}

PLOT_KINDS = {"heatmap": ("x", "y", "z"), "histogram": ("x",), "scatter": ("x", "y")}


class StudyError(ValueError):
    """A study file that cannot be run; the message names the file and the key."""


@dataclass
class Quantity:
    """One varied quantity: the parameters it sets and where its values come from."""

    name: str
    targets: list[tuple[str, str]]  # (instance, parameter)
    unit: str = ""
    values: list | None = None  # a grid
    distribution: str | None = None  # or a random draw
    args: dict[str, float] = field(default_factory=dict)
    relative: bool = False
    bases: list[Any] = field(default_factory=list)  # per target: the base value (relative)
    types: list[str] = field(default_factory=list)  # per target: Real, Integer, Boolean, ...

    @property
    def random(self) -> bool:
        return self.distribution is not None


@dataclass
class Study:
    path: Path
    text: str
    description: str
    scenario_path: Path
    scenario: dict  # the base scenario, as tomllib reads it
    seed: int | None
    samples: int
    quantities: list[Quantity]
    experiment: dict[str, float]
    metrics: dict[str, Any]
    record: list[str]
    plots: list[dict]
    batch_size: int | None
    retries: int
    fmus: dict[str, Path]  # instance -> archive

    @property
    def grids(self) -> list[Quantity]:
        return [q for q in self.quantities if not q.random]

    @property
    def draws(self) -> list[Quantity]:
        return [q for q in self.quantities if q.random]

    @property
    def n_cases(self) -> int:
        return math.prod(len(q.values) for q in self.grids) * self.samples

    def digest(self) -> str:
        """What decides the results: the study file, the scenario file and the FMUs."""
        h = hashlib.sha256(self.text.encode())
        h.update(self.scenario_path.read_bytes())
        for name in sorted(self.fmus):
            h.update(self.fmus[name].read_bytes())
        return h.hexdigest()

    def case(self, index: int) -> dict[str, Any]:
        """The value of every quantity in case ``index`` (by quantity name)."""
        if not 0 <= index < self.n_cases:
            raise IndexError(f"case {index} is not in 0..{self.n_cases - 1}")
        point, _sample = divmod(index, self.samples)
        values: dict[str, Any] = {}
        sizes = [len(q.values) for q in self.grids]
        for q, k in zip(self.grids, _unravel(point, sizes)):
            values[q.name] = q.values[k]
        if self.draws:
            rng = np.random.default_rng([self.seed, index])
            for q in self.draws:
                values[q.name] = _draw(rng, q)
        return values

    def overrides(self, index: int) -> list[tuple[str, Any]]:
        """``("instance.parameter", value)`` of case ``index``, in file order (a relative
        quantity multiplies each target's base value)."""
        out = []
        values = self.case(index)
        for q in self.quantities:
            v = values[q.name]
            for (inst, par), base in zip(q.targets, q.bases):
                out.append((f"{inst}.{par}", float(base) * float(v) if q.relative else v))
        return out


def _unravel(point: int, sizes: list[int]) -> list[int]:
    idx = []
    for n in reversed(sizes):
        point, k = divmod(point, n)
        idx.append(k)
    return idx[::-1]


def _draw(rng: np.random.Generator, q: Quantity) -> float:
    a = q.args
    if q.distribution == "normal":
        return float(rng.normal(a["mean"], a["std"]))
    if q.distribution == "uniform":
        return float(rng.uniform(a["low"], a["high"]))
    if q.distribution == "lognormal":
        return float(a["median"] * math.exp(a["sigma"] * rng.standard_normal()))
    # truncnormal: rejection (the bounds are checked to hold a fair share of the mass).
    for _ in range(10_000):
        x = float(rng.normal(a["mean"], a["std"]))
        if a["low"] <= x <= a["high"]:
            return x
    raise StudyError(f"{q.name}: truncnormal: no draw in [{a['low']}, {a['high']}] in 10000 tries")


# ------------------------------------------------------------------------------------------
# Reading and checking
# ------------------------------------------------------------------------------------------


def _number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


class _Checker:
    def __init__(self, path: Path):
        self.path = path

    def fail(self, key: str, message: str):
        raise StudyError(f"{self.path}: {key}: {message}")

    def keys(self, table: dict, allowed: set[str], where: str):
        for k in table:
            if k not in allowed:
                self.fail(
                    f"{where}.{k}" if where else k,
                    f"unknown key (expected one of {', '.join(sorted(allowed))})",
                )

    def typed(self, table: dict, key: str, types, what: str, where: str, required=False):
        if key not in table:
            if required:
                self.fail(f"{where}.{key}" if where else key, f"missing ({what})")
            return None
        v = table[key]
        ok = isinstance(v, types) and not (isinstance(v, bool) and bool not in _as_tuple(types))
        if not ok:
            self.fail(
                f"{where}.{key}" if where else key, f"must be {what}, is {type(v).__name__} {v!r}"
            )
        return v


def _as_tuple(t):
    return t if isinstance(t, tuple) else (t,)


def _model_variables(archive: Path) -> dict[str, Any]:
    from fmpy import read_model_description

    md = read_model_description(str(archive), validate=False)
    return {v.name: v for v in md.modelVariables}


def _start(v):
    s = v.start
    if s is None:
        return None
    if v.type == "Real":
        return float(s)
    if v.type in ("Integer", "Enumeration"):
        return int(s)
    if v.type == "Boolean":
        return s in (True, "true", "1", 1)
    return s


def load(path: str | Path) -> Study:
    """Reads and checks a study file; raises :class:`StudyError` naming the key."""
    path = Path(path)
    c = _Checker(path)
    try:
        text = path.read_text()
    except OSError as e:
        raise StudyError(f"{path}: cannot read: {e}") from None
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise StudyError(f"{path}: {e}") from None
    c.keys(
        raw,
        {
            "format",
            "description",
            "scenario",
            "seed",
            "samples",
            "experiment",
            "vary",
            "metrics",
            "plot",
            "run",
        },
        "",
    )
    fmt = c.typed(raw, "format", int, "the study format version (an integer)", "", required=True)
    if fmt != FORMAT_VERSION:
        c.fail(
            "format", f"unsupported study format {fmt}: this study reads format = {FORMAT_VERSION}"
        )
    description = c.typed(raw, "description", str, "a string", "") or ""
    scen = c.typed(raw, "scenario", str, "the base scenario file (a string)", "", required=True)
    scenario_path = (path.parent / scen).resolve()
    try:
        scenario = tomllib.loads(scenario_path.read_text())
    except OSError as e:
        c.fail("scenario", f"cannot read {scenario_path}: {e.strerror}")
    except tomllib.TOMLDecodeError as e:
        c.fail("scenario", f"{scenario_path}: {e}")
    if scenario.get("format") != 2:
        c.fail("scenario", f"{scenario_path}: a study needs a format-2 scenario (format = 2)")
    fmus: dict[str, Path] = {}
    for f in scenario.get("fmu", []):
        fmus[f["name"]] = (scenario_path.parent / f["path"]).resolve()
    for name, archive in fmus.items():
        if not archive.is_file():
            c.fail(
                "scenario",
                f"FMU {name}: {archive} does not exist (build the FMUs: scripts/build-fmus.sh)",
            )
    variables = {name: _model_variables(a) for name, a in fmus.items()}
    params = {f["name"]: dict(f.get("parameters", {})) for f in scenario.get("fmu", [])}

    def resolve(ref, key, causalities=("parameter",)):
        if not isinstance(ref, str) or "." not in ref:
            c.fail(key, f"{ref!r} is not instance.variable (e.g. plant.C_11)")
        inst, var = ref.split(".", 1)
        if inst not in variables:
            c.fail(
                key,
                f"{ref}: no FMU instance {inst!r} in the scenario "
                f"(instances: {', '.join(variables)})",
            )
        v = variables[inst].get(var)
        if v is None:
            c.fail(
                key,
                f"{ref}: unknown parameter: FMU {inst} ({fmus[inst].name}) has no variable {var!r}",
            )
        if v.causality not in causalities:
            c.fail(key, f"{ref}: is a {v.causality}, not a {' or '.join(causalities)}")
        return inst, var, v

    seed = c.typed(raw, "seed", int, "an integer", "")
    samples = c.typed(raw, "samples", int, "a positive integer", "")
    if samples is not None and samples < 1:
        c.fail("samples", f"must be ≥ 1, is {samples}")
    experiment = c.typed(raw, "experiment", dict, "a table", "") or {}
    c.keys(experiment, {"start", "step", "stop"}, "experiment")
    for k in experiment:
        c.typed(experiment, k, (int, float), "a number (s)", "experiment")

    quantities: list[Quantity] = []
    vary = raw.get("vary", [])
    if not isinstance(vary, list) or not vary:
        c.fail("vary", "a study needs at least one [[vary]] table")
    for i, t in enumerate(vary):
        key = f"vary[{i}]"
        if not isinstance(t, dict):
            c.fail(key, "must be a table")
        c.keys(
            t,
            {
                "name",
                "set",
                "unit",
                "values",
                "range",
                "distribution",
                "relative",
                "mean",
                "std",
                "low",
                "high",
                "median",
                "sigma",
            },
            key,
        )
        name = c.typed(t, "name", str, "a string (the results column)", key, required=True)
        key = f"vary[{i}] ({name})"
        if not name.isidentifier():
            c.fail(f"{key}.name", f"{name!r} must be an identifier (letters, digits, _)")
        if any(q.name == name for q in quantities):
            c.fail(f"{key}.name", f"two quantities are named {name!r}")
        targets = t.get("set")
        if isinstance(targets, str):
            targets = [targets]
        if not isinstance(targets, list) or not targets:
            c.fail(f"{key}.set", 'must name one or more parameters, e.g. ["plant.C_11"]')
        q = Quantity(
            name=name,
            targets=[],
            unit=c.typed(t, "unit", str, "a string", key) or "",
            relative=bool(c.typed(t, "relative", bool, "true or false", key)),
        )
        for ref in targets:
            inst, var, v = resolve(ref, f"{key}.set")
            q.targets.append((inst, var))
            q.types.append(v.type)
            base = params.get(inst, {}).get(var, _start(v))
            q.bases.append(base)
        sources = [k for k in ("values", "range", "distribution") if k in t]
        if len(sources) != 1:
            c.fail(
                key,
                "needs exactly one of values = [...], range = {...} or distribution = "
                f'"..." (has {", ".join(sources) or "none"})',
            )
        if "values" in t:
            values = t["values"]
            if not isinstance(values, list):
                c.fail(f"{key}.values", f"must be a list, is {type(values).__name__}")
            if not values:
                c.fail(f"{key}.values", "empty grid: give at least one value")
            q.values = list(values)
        elif "range" in t:
            r = t["range"]
            if not isinstance(r, dict):
                c.fail(f"{key}.range", "must be a table {start, stop, num[, spacing]}")
            c.keys(r, {"start", "stop", "num", "spacing"}, f"{key}.range")
            a = c.typed(r, "start", (int, float), "a number", f"{key}.range", required=True)
            b = c.typed(r, "stop", (int, float), "a number", f"{key}.range", required=True)
            n = c.typed(r, "num", int, "an integer ≥ 1", f"{key}.range", required=True)
            spacing = c.typed(r, "spacing", str, '"linear" or "log"', f"{key}.range") or "linear"
            if n < 1:
                c.fail(f"{key}.range.num", f"empty grid: num must be ≥ 1, is {n}")
            if spacing == "linear":
                q.values = [float(x) for x in np.linspace(a, b, n)]
            elif spacing == "log":
                if a <= 0 or b <= 0:
                    c.fail(f"{key}.range", "a log range needs start, stop > 0")
                q.values = [float(x) for x in np.geomspace(a, b, n)]
            else:
                c.fail(f"{key}.range.spacing", f'{spacing!r}: must be "linear" or "log"')
        else:
            d = c.typed(t, "distribution", str, "a distribution name", key)
            if d not in DISTRIBUTIONS:
                c.fail(
                    f"{key}.distribution",
                    f"unknown distribution {d!r} (known: "
                    + ", ".join(f"{k} ({', '.join(v)})" for k, v in DISTRIBUTIONS.items())
                    + ")",
                )
            need = DISTRIBUTIONS[d]
            extra = [
                k
                for k in ("mean", "std", "low", "high", "median", "sigma")
                if k in t and k not in need
            ]
            if extra:
                c.fail(f"{key}.{extra[0]}", f"not an argument of {d} (it takes {', '.join(need)})")
            args = {}
            for k in need:
                args[k] = float(c.typed(t, k, (int, float), "a number", key, required=True))
                if not math.isfinite(args[k]):
                    c.fail(f"{key}.{k}", f"must be finite, is {args[k]}")
            bad = (
                (d == "normal" and args["std"] <= 0)
                or (d == "lognormal" and (args["sigma"] <= 0 or args["median"] <= 0))
                or (d == "uniform" and not args["low"] < args["high"])
                or (d == "truncnormal" and (args["std"] <= 0 or not args["low"] < args["high"]))
            )
            if bad:
                c.fail(
                    f"{key}.distribution",
                    f"{d} with {args}: std, sigma, median must be > 0 and low < high",
                )
            if d == "truncnormal":
                lo, hi = ((args[k] - args["mean"]) / args["std"] for k in ("low", "high"))
                mass = 0.5 * (math.erf(hi / math.sqrt(2)) - math.erf(lo / math.sqrt(2)))
                if mass < 0.01:
                    c.fail(
                        f"{key}.distribution",
                        f"truncnormal: [low, high] holds {mass:.2g} of the normal's mass (< 1 %)",
                    )
            q.distribution, q.args = d, args
        # Types: what each target accepts.
        for (inst, var), ty in zip(q.targets, q.types):
            ref = f"{inst}.{var}"
            if q.random or q.relative:
                if ty != "Real":
                    c.fail(
                        f"{key}.set",
                        f"{ref} is {ty}: random and relative quantities set only Real parameters",
                    )
            if q.relative:
                b = q.bases[q.targets.index((inst, var))]
                if not _number(b):
                    c.fail(f"{key}.relative", f"{ref} has no numeric base value")
            for v in q.values or []:
                ok = {
                    "Real": _number(v),
                    "Integer": isinstance(v, int) and not isinstance(v, bool),
                    "Boolean": isinstance(v, bool),
                    "String": isinstance(v, str),
                    "Enumeration": isinstance(v, str)
                    or (isinstance(v, int) and not isinstance(v, bool)),
                }.get(ty, False)
                if not ok:
                    c.fail(f"{key}.values", f"{v!r} ({type(v).__name__}) cannot set {ref} ({ty})")
                if ty == "Real" and not math.isfinite(float(v)):
                    c.fail(f"{key}.values", f"{v!r} is not finite")
        quantities.append(q)

    if any(q.random for q in quantities):
        if seed is None:
            c.fail("seed", "missing: random quantities need a seed (an integer)")
        if seed < 0:
            c.fail("seed", f"must be ≥ 0, is {seed}")
        samples = samples or 1
    elif samples not in (None, 1):
        c.fail("samples", "without random quantities every grid point is one case (samples = 1)")
    samples = samples or 1

    metrics = c.typed(raw, "metrics", dict, "a table", "", required=True)
    c.keys(metrics, set(METRIC_ROLES) | set(METRIC_OPTIONS), "metrics")
    spec: dict[str, Any] = dict(METRIC_OPTIONS)
    record: list[str] = []
    for role in METRIC_ROLES:
        refs = metrics.get(role, [])
        if isinstance(refs, str):
            refs = [refs]
        if not isinstance(refs, list):
            c.fail(f"metrics.{role}", "must be a list of instance.variable")
        for ref in refs:
            resolve(
                ref,
                f"metrics.{role}",
                ("output", "input", "parameter", "local", "calculatedParameter"),
            )
            if ref not in record:
                record.append(ref)
        spec[role] = list(refs)
    if not spec["error"]:
        c.fail("metrics.error", 'name the tracking error signal(s), e.g. ["controller.e"]')
    for k in METRIC_OPTIONS:
        if k in metrics:
            spec[k] = float(c.typed(metrics, k, (int, float), "a number", "metrics"))
            if spec[k] <= 0:
                c.fail(f"metrics.{k}", f"must be > 0, is {spec[k]}")

    plots = raw.get("plot", [])
    if not isinstance(plots, list):
        c.fail("plot", "must be [[plot]] tables")
    columns = {q.name for q in quantities} | set(METRIC_COLUMNS)
    for i, p in enumerate(plots):
        key = f"plot[{i}]"
        c.keys(
            p,
            {
                "kind",
                "x",
                "y",
                "z",
                "file",
                "title",
                "log_x",
                "log_y",
                "log_z",
                "contours",
                "overlay",
                "bins",
                "where",
            },
            key,
        )
        kind = c.typed(p, "kind", str, "heatmap, histogram or scatter", key, required=True)
        if kind not in PLOT_KINDS:
            c.fail(f"{key}.kind", f"{kind!r}: must be one of {', '.join(PLOT_KINDS)}")
        for axis in PLOT_KINDS[kind]:
            col = c.typed(p, axis, str, "a results column", key, required=True)
            if col not in columns:
                c.fail(
                    f"{key}.{axis}", f"{col!r} is no results column ({', '.join(sorted(columns))})"
                )
        c.typed(p, "file", str, "a file name", key, required=True)
        if "where" in p and p["where"] not in ("oscillating", "cavitation", "failed"):
            c.fail(
                f"{key}.where",
                f"{p['where']!r}: must be a Boolean column (oscillating, cavitation, failed)",
            )
        if kind == "heatmap" and len(quantities) < 2:
            c.fail(key, "a heat map needs two grid quantities")

    run = c.typed(raw, "run", dict, "a table", "") or {}
    c.keys(run, {"batch_size", "retries"}, "run")
    batch_size = c.typed(run, "batch_size", int, "a positive integer", "run")
    if batch_size is not None and batch_size < 1:
        c.fail("run.batch_size", f"must be ≥ 1, is {batch_size}")
    retries = c.typed(run, "retries", int, "an integer ≥ 0", "run")
    retries = 3 if retries is None else retries

    study = Study(
        path=path,
        text=text,
        description=description,
        scenario_path=scenario_path,
        scenario=scenario,
        seed=seed,
        samples=samples,
        quantities=quantities,
        experiment=dict(experiment),
        metrics=spec,
        record=record,
        plots=plots,
        batch_size=batch_size,
        retries=retries,
        fmus=fmus,
    )
    if study.n_cases < 1:
        c.fail("vary", "the study has no case")
    return study


#: The results columns besides ``case`` and the quantities, with their units.
METRIC_COLUMNS = {
    "e_peak": "m",
    "e_rms": "m",
    "e_end": "m",
    "t_settle": "s",
    "oscillating": "",
    "osc_amplitude": "m",
    "osc_frequency": "Hz",
    "i_peak": "A",
    "saturated_fraction": "1",
    "p_min": "Pa",
    "p_max": "Pa",
    "cavitation": "",
    "cavitation_fraction": "1",
    "failed": "",
    "failure_stage": "",
    "t_failure": "s",
    "failure": "",
}


# ------------------------------------------------------------------------------------------
# TOML out: the cases file of `cosim batch`, and a case as a standalone scenario
# ------------------------------------------------------------------------------------------


def toml_value(v) -> str:
    """A TOML literal that reads back as the same value (floats: shortest round trip)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        r = repr(v)
        return r if any(ch in r for ch in ".en") else r + ".0"
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{toml_key(k)} = {toml_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(f"no TOML literal for {v!r}")


def toml_key(k: str) -> str:
    return k if k.replace("_", "a").replace("-", "a").isalnum() else toml_value(k)


def cases_toml(study: Study, indices) -> str:
    """The cases file (`cosim batch --cases`, format 1) of cases ``indices``."""
    lines = ["format = 1", f"record = {toml_value(study.record)}"]
    if study.experiment:
        lines.append(f"experiment = {toml_value(study.experiment)}")
    for i in indices:
        lines += ["", "[[case]]", f"id = {i}", f"set = {toml_value(dict(study.overrides(i)))}"]
    return "\n".join(lines) + "\n"


def case_scenario(study: Study, index: int | None, fmu_dir: Path | None = None) -> str:
    """Case ``index`` as a standalone format-2 scenario file: the base scenario with the
    case's values written into its parameters (replaced where written, else appended: the
    order `cosim batch` sets them in), the study's experiment and record list; FMU paths
    absolute (or in ``fmu_dir``)."""
    s = study.scenario
    over: dict[str, dict[str, Any]] = {}
    for ref, v in study.overrides(index) if index is not None else []:
        inst, par = ref.split(".", 1)
        over.setdefault(inst, {})[par] = v
    experiment = dict(s["experiment"])
    experiment.update(study.experiment)
    what = f"case {index} of" if index is not None else "the base scenario of"
    out = ["format = 2", f"description = {toml_value(f'{what} {study.path.name}')}"]
    if s.get("connections"):
        out.append("connections = [")
        out += [f"    {toml_value(c)}," for c in s["connections"]]
        out.append("]")
    out += ["", "[experiment]"] + [f"{k} = {toml_value(v)}" for k, v in experiment.items()]
    for f in s["fmu"]:
        name = f["name"]
        archive = study.fmus[name] if fmu_dir is None else fmu_dir / study.fmus[name].name
        params = dict(f.get("parameters", {}))
        params.update(over.get(name, {}))
        out += [
            "",
            "[[fmu]]",
            f"name = {toml_value(name)}",
            f"path = {toml_value(str(archive))}",
            "[fmu.parameters]",
        ] + [f"{toml_key(k)} = {toml_value(v)}" for k, v in params.items()]
    out += ["", "[record]", f"outputs = {toml_value(study.record)}"]
    return "\n".join(out) + "\n"


def describe(study: Study) -> str:
    """A short human summary of the cases."""
    parts = []
    for q in study.quantities:
        tgt = " = ".join(f"{i}.{p}" for i, p in q.targets)
        rel = " × base" if q.relative else ""
        if q.random:
            args = ", ".join(f"{k}={v:g}" for k, v in q.args.items())
            parts.append(f"{q.name}: {tgt} ~ {q.distribution}({args}){rel}")
        else:
            parts.append(f"{q.name}: {tgt} over {len(q.values)} values{rel}")
    return f"{study.n_cases} cases ({'; '.join(parts)})"


def all_indices(study: Study):
    return range(study.n_cases)


__all__ = [
    "FORMAT_VERSION",
    "METRIC_COLUMNS",
    "Quantity",
    "Study",
    "StudyError",
    "case_scenario",
    "cases_toml",
    "load",
]
