"""The parameter tables of the shipped documentation (docs/*.md), read for the tests.

A parameter table is a Markdown table whose header starts with ``parameter`` and has the columns
``unit`` and ``default (SI)``. A name cell may list several names (``x_0, y_0``). The heading
above a table (its group, e.g. "Servovalve") is kept, so that a test can take the groups that
make up one model.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from conftest import REPO_ROOT

DOCS = REPO_ROOT / "docs"

#: The groups of docs/plant.md that make up the hydraulic actuator (the 1-dof cylinder and
#: each leg of the Stewart platform).
ACTUATOR_GROUPS = (
    "Supply and cylinder",
    "Oil and chambers",
    "Hoses",
    "Servovalve",
    "Friction and end stops",
)


@dataclass
class Row:
    name: str
    group: str
    unit: str | None
    default: str
    where: str


def _cells(line: str) -> list[str]:
    inner = line.strip()
    inner = inner[1:] if inner.startswith("|") else inner
    inner = inner[:-1] if inner.endswith("|") and not inner.endswith("\\|") else inner
    parts = re.split(r"(?<!\\)\|", inner)
    return [p.replace("\\|", "|").replace("`", "").strip() for p in parts]


def parameter_rows(page: str) -> list[Row]:
    """Every row of every parameter table of docs/<page>, one per name."""
    path = DOCS / page
    lines = path.read_text(encoding="utf-8").splitlines()
    rows: list[Row] = []
    group = ""
    fenced = False
    i = 0
    while i < len(lines):
        line = lines[i]
        if line.lstrip().startswith("```"):
            fenced = not fenced
        elif not fenced:
            m = re.match(r"^ {0,3}#{1,6} (.*)$", line)
            if m:
                group = m.group(1).replace("`", "").strip()
            separator = i + 1 < len(lines) and re.fullmatch(r"\s*\|[-|: ]+", lines[i + 1])
            if line.strip().startswith("|") and separator:
                header = _cells(line)
                i += 2
                body = []
                while i < len(lines) and lines[i].strip().startswith("|"):
                    body.append((i + 1, _cells(lines[i])))
                    i += 1
                if header and header[0] == "parameter":
                    unit, default = header.index("unit"), header.index("default (SI)")
                    for number, cells in body:
                        assert len(cells) == len(header), f"docs/{page}:{number}: {cells}"
                        for name in (n.strip() for n in cells[0].split(",")):
                            u = cells[unit]
                            rows.append(
                                Row(
                                    name,
                                    group,
                                    None if u in ("", "—", "-") else u,
                                    cells[default],
                                    f"docs/{page}:{number}",
                                )
                            )
                continue
        i += 1
    assert rows, f"docs/{page} has no parameter table"
    return rows


def defaults(
    rows: list[Row], groups: tuple[str, ...] | None = None
) -> dict[str, tuple[float, Row]]:
    """The numeric defaults of ``rows`` (those of ``groups`` only, if given), by name.

    The default cell's first word is the number; a name listed twice is an error."""
    out: dict[str, tuple[float, Row]] = {}
    for row in rows:
        if groups is not None and row.group not in groups:
            continue
        assert row.name not in out, (
            f"{row.name} listed twice: {out[row.name][1].where}, {row.where}"
        )
        out[row.name] = (float(row.default.split()[0]), row)
    return out


def rounds_to(shown: str, value: float) -> bool:
    """``value`` rounded to the significant digits of ``shown`` (a number as the page writes
    it) is ``shown``."""
    word = shown.split()[0]
    mantissa = re.split(r"[eE]", word.lstrip("+-"))[0]
    digits = mantissa.replace(".", "").lstrip("0")
    if not digits:
        return float(word) == 0.0 and value == 0.0
    return float(f"{value:.{len(digits) - 1}e}") == float(word)
