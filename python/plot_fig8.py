"""Draw the paper's Fig. 8 (simulation results) from a closed-loop CSV.

    python python/plot_fig8.py results.csv fig8.png

The CSV has a header row of column names and SI values; it needs at least the columns
time, x_p, v_p, x_ref, v_ref, e, i_v, p_1, p_2 (others are ignored). Panels, in display units:
(a) piston displacement with reference, (b) piston velocity with reference, (c) position
error, (d) velocity error v_ref - v_p, (e) input signal (valve current), (f) chamber pressures.
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from plot_common import CsvError, save_grid
from plot_common import read_columns as _read_columns

REQUIRED = ("time", "x_p", "v_p", "x_ref", "v_ref", "e", "i_v", "p_1", "p_2")


def read_columns(path: str | Path, required=REQUIRED) -> dict[str, np.ndarray]:
    """Every column of the CSV as a float array; the Fig. 8 columns must be among them."""
    return _read_columns(path, required)


def plot_fig8(csv_path: str | Path, png_path: str | Path, title: str | None = None) -> Path:
    d = read_columns(csv_path)
    t = d["time"]
    fig, axes = plt.subplots(3, 2, figsize=(10, 9), sharex=True, constrained_layout=True)
    (a, b), (c, dd), (e, f) = axes

    a.plot(t, d["x_ref"] * 1e3, "k--", lw=1.0, label="desired $x_{ref}$")
    a.plot(t, d["x_p"] * 1e3, "b-", lw=1.2, label="actual $x_p$")
    a.set_ylabel("displacement (mm)")
    a.set_title("(a) Piston displacement response")
    a.legend(loc="best", fontsize=8)

    b.plot(t, d["v_ref"] * 1e3, "k--", lw=1.0, label="desired $v_{ref}$")
    b.plot(t, d["v_p"] * 1e3, "b-", lw=1.2, label="actual $v_p$")
    b.set_ylabel("velocity (mm/s)")
    b.set_title("(b) Piston velocity response")
    b.legend(loc="best", fontsize=8)

    c.plot(t, d["e"] * 1e3, "r-", lw=1.2)
    c.set_ylabel("$e = x_{ref} - x_p$ (mm)")
    c.set_title("(c) Position error")

    dd.plot(t, (d["v_ref"] - d["v_p"]) * 1e3, "r-", lw=1.2)
    dd.set_ylabel(r"$\dot e = v_{ref} - v_p$ (mm/s)")
    dd.set_title("(d) Velocity error")

    e.plot(t, d["i_v"] * 1e3, "g-", lw=1.2)
    e.set_ylabel("$i_v$ (mA)")
    e.set_title("(e) Input signal")

    f.plot(t, d["p_1"] * 1e-5, "b-", lw=1.2, label="$p_1$ (piston side)")
    f.plot(t, d["p_2"] * 1e-5, "m-", lw=1.2, label="$p_2$ (rod side)")
    f.set_ylabel("pressure (bar)")
    f.set_title("(f) Chamber pressures histories")
    f.legend(loc="best", fontsize=8)

    return save_grid(fig, axes, png_path, title, dpi=120)


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 2:
        print("usage: plot_fig8.py CSV PNG", file=sys.stderr)
        return 2
    try:
        plot_fig8(argv[0], argv[1])
    except CsvError as err:
        print(f"plot_fig8.py: error: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
