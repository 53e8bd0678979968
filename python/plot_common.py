"""What the plot scripts share: reading the results a `cosim run` writes (CSV: a header
`time,<columns>`, one row per communication point, SI values) and finishing a grid of axes."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np


class CsvError(ValueError):
    """The CSV cannot be plotted (missing columns, no rows, non-numeric values)."""


def read_columns(path: str | Path, required) -> dict[str, np.ndarray]:
    """Every column of the CSV as a float array; ``required`` must be among them."""
    path = Path(path)
    if not path.is_file():
        raise CsvError(f"{path}: no such file")
    with path.open(newline="") as f:
        reader = csv.reader(f)
        try:
            header = [h.strip() for h in next(reader)]
        except StopIteration:
            raise CsvError(f"{path}: empty file (expected a header row)") from None
        missing = [c for c in required if c not in header]
        if missing:
            raise CsvError(
                f"{path}: missing column(s) {', '.join(missing)}; "
                f"need {', '.join(required)}; found {', '.join(header)}"
            )
        rows = []
        for lineno, row in enumerate(reader, start=2):
            if not row or all(not cell.strip() for cell in row):
                continue
            if len(row) != len(header):
                raise CsvError(f"{path}:{lineno}: {len(row)} fields, the header has {len(header)}")
            try:
                rows.append([float(cell) for cell in row])
            except ValueError:
                raise CsvError(f"{path}:{lineno}: not a number: {row}") from None
    if len(rows) < 2:
        raise CsvError(f"{path}: need at least two data rows, found {len(rows)}")
    data = np.array(rows)
    if not np.all(np.isfinite(data[:, [header.index(c) for c in required]])):
        raise CsvError(f"{path}: non-finite values in the column(s) {', '.join(required)}")
    return {c: data[:, j] for j, c in enumerate(header)}


def save_grid(fig, axes, png_path: str | Path, title: str | None, dpi: int) -> Path:
    """Grids every axis, labels the bottom row's time axes, titles the figure, writes the PNG
    and closes the figure."""
    for ax in axes.flat:
        ax.grid(True, alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("time (s)")
    if title:
        fig.suptitle(title)
    png_path = Path(png_path)
    fig.savefig(png_path, dpi=dpi)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return png_path
