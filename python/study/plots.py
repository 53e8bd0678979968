"""The pictures of a study (``[[plot]]`` tables of the study file): heat maps with contour
lines over two grid quantities, histograms and scatter plots, axes labelled with units."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from . import spec as specmod

#: How a column is shown: (label, scale from SI, unit shown).
DISPLAY = {
    "e_peak": ("peak |e|", 1e3, "mm"),
    "e_rms": ("RMS e", 1e3, "mm"),
    "e_end": ("|e| at the end", 1e3, "mm"),
    "t_settle": ("2 % settling time", 1.0, "s"),
    "osc_amplitude": ("oscillation amplitude", 1e3, "mm"),
    "osc_frequency": ("oscillation frequency", 1.0, "Hz"),
    "i_peak": ("peak |i_v|", 1e3, "mA"),
    "saturated_fraction": ("time saturated", 100.0, "%"),
    "p_min": ("min chamber pressure", 1e-5, "bar"),
    "p_max": ("max chamber pressure", 1e-5, "bar"),
    "cavitation_fraction": ("time cavitating", 100.0, "%"),
    "oscillating": ("sustained oscillation", 1.0, ""),
    "failed": ("failed", 1.0, ""),
    "cavitation": ("cavitation", 1.0, ""),
}


def _label(study: specmod.Study, col: str) -> tuple[str, float]:
    for q in study.quantities:
        if q.name == col:
            tgt = " = ".join(f"{i}.{p}" for i, p in q.targets)
            unit = "× nominal" if q.relative else q.unit
            return (f"{q.name} ({tgt})" + (f" [{unit}]" if unit else "")), 1.0
    label, scale, unit = DISPLAY.get(col, (col, 1.0, specmod.METRIC_COLUMNS.get(col, "")))
    return (f"{label} [{unit}]" if unit else label), scale


def _values(table, col, scale=1.0):
    out = []
    for row in table:
        v = row.get(col)
        out.append(float("nan") if v is None or isinstance(v, str) else float(v) * scale)
    return np.array(out)


def draw(study: specmod.Study, table: list[dict], out: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    written = []
    for p in study.plots:
        fig, ax = plt.subplots(figsize=(7.0, 5.0))
        kind = p["kind"]
        if kind == "heatmap":
            _heatmap(study, table, p, fig, ax)
        elif kind == "histogram":
            xl, xs = _label(study, p["x"])
            x = _values(table, p["x"], xs)
            x = x[np.isfinite(x)]
            bins = int(p.get("bins", 40))
            if p.get("log_x") and x.size and x.min() > 0:
                bins = np.geomspace(x.min(), x.max(), bins + 1)
            ax.hist(x, bins=bins, color="tab:blue", alpha=0.8)
            ax.set_xlabel(xl)
            ax.set_ylabel("cases")
            if p.get("log_y"):
                ax.set_yscale("log")
            if x.size:
                q = np.percentile(x, [50, 95, 99])
                for v, name, style in zip(
                    q, ("median", "95th percentile", "99th percentile"), ("-", "--", ":")
                ):
                    ax.axvline(v, color="k", lw=1.0, ls=style, label=f"{name}: {v:.3g}")
                ax.legend(fontsize=8)
            failed = sum(1 for r in table if r.get("failed"))
            ax.set_title(
                p.get("title", f"{len(x)} cases" + (f", {failed} failed" if failed else ""))
            )
        elif kind == "scatter":
            xl, xs = _label(study, p["x"])
            yl, ys = _label(study, p["y"])
            x, y = _values(table, p["x"], xs), _values(table, p["y"], ys)
            ax.scatter(x, y, s=6, alpha=0.6)
            ax.set_xlabel(xl)
            ax.set_ylabel(yl)
            if p.get("log_y"):
                ax.set_yscale("log")
        if p.get("log_x") and kind != "heatmap":
            ax.set_xscale("log")
        if kind != "histogram" and "title" in p:
            ax.set_title(p["title"])
        ax.grid(True, alpha=0.3)
        fig.tight_layout()
        path = out / p["file"]
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written.append(path)
    return written


def _heatmap(study, table, p, fig, ax):
    xq, yq = p["x"], p["y"]
    xs = sorted({row[xq] for row in table})
    ys = sorted({row[yq] for row in table})
    zl, zs = _label(study, p["z"])
    grid = np.full((len(ys), len(xs)), np.nan)
    failed = np.zeros_like(grid, dtype=bool)
    for row in table:
        i, j = ys.index(row[yq]), xs.index(row[xq])
        v = row.get(p["z"])
        if "where" in p and not row.get(p["where"]):
            v = None  # blank: the condition does not hold
        grid[i, j] = float("nan") if v is None else float(v) * zs
        failed[i, j] = bool(row.get("failed"))
    X, Y = np.array(xs, float), np.array(ys, float)
    Z = np.log10(np.maximum(grid, 1e-12)) if p.get("log_z") else grid
    mesh = ax.pcolormesh(X, Y, Z, shading="nearest", cmap="viridis")
    cb = fig.colorbar(mesh, ax=ax)
    cb.set_label(("log10 " if p.get("log_z") else "") + zl)
    if len(xs) > 1 and len(ys) > 1 and np.isfinite(Z).sum() > 3:
        levels = p.get("contours")
        if levels is not None:
            levels = [math.log10(v * zs) if p.get("log_z") else v * zs for v in levels]
        cs = ax.contour(X, Y, Z, levels=levels or 6, colors="w", linewidths=0.8)
        ax.clabel(cs, fontsize=7, fmt=(lambda v: f"{10**v:.3g}") if p.get("log_z") else "%.3g")
    if failed.any():
        fy, fx = np.nonzero(failed)
        ax.plot(X[fx], Y[fy], "rx", ms=5, label="failed")
    if p.get("overlay") == "kv_bound":
        _kv_bound(study, ax, xq, yq, ys)
    xl, _ = _label(study, xq)
    yl, _ = _label(study, yq)
    ax.set_xlabel(xl)
    ax.set_ylabel(yl)
    if p.get("log_x"):
        ax.set_xscale("log")
    if p.get("log_y"):
        ax.set_yscale("log")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="upper right", fontsize=8)


def _kv_bound(study, ax, xq, yq, ys):
    """omega = ζ_h·ω_h/ζ over the y quantity (plant parameters of the scenario, the y
    quantity's plant targets set), i.e. K_v = 2·ζ·omega = 2·ζ_h·ω_h: from the plant FMU's
    own linearisation at each value (``cosim linearize``), beside the same bound from the
    reference model (dashed); the reference's alone when cosim is not found."""
    from .hydraulics import omega_bound
    from .runner import RunError, find_cosim

    try:
        cosim = find_cosim(None)
    except RunError:
        cosim = None
    fmu = study.fmus.get("plant")

    plant = dict(
        next(f for f in study.scenario["fmu"] if f["name"] == "plant").get("parameters", {})
    )
    ctrl = dict(
        next(f for f in study.scenario["fmu"] if f["name"] == "controller").get("parameters", {})
    )
    yquant = next(q for q in study.quantities if q.name == yq)
    zeta = float(ctrl.get("zeta", 1.0))
    bounds, from_fmu = [], []
    for y in ys:
        params = dict(plant)
        for (inst, par), base in zip(yquant.targets, yquant.bases):
            if inst == "plant":
                params[par] = float(base) * y if yquant.relative else y
        params = {
            k: v
            for k, v in params.items()
            if isinstance(v, (int, float)) and not isinstance(v, bool)
        }
        bounds.append(omega_bound(params, zeta))
        if cosim is not None and fmu is not None:
            from_fmu.append(omega_bound(params, zeta, fmu, cosim))
    label = f"K_v = 2ζ_hω_h (ω = ζ_hω_h/ζ, ζ = {zeta:g})"
    if from_fmu:
        ax.plot(from_fmu, ys, "r-", lw=2, label=label + ", the FMU's linearisation")
        ax.plot(bounds, ys, "k--", lw=1, label="the same from the reference model")
    else:
        ax.plot(bounds, ys, "r-", lw=2, label=label + ", the reference model")
