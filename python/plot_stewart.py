"""Pictures of a Stewart platform closed-loop run: time histories, a drawing, an animation.

    python python/plot_stewart.py RESULT.csv OUT.png [--drawing DRAWING.png]
        [--gif ANIMATION.gif] [--scenario SCENARIO.toml] [--title TEXT]
        [--instants T1,T2,...] [--fps FPS]

RESULT.csv is what ``cosim run`` writes for a platform scenario: a header row of column names
and SI values. It needs the columns time, x, y, z, roll, pitch, yaw (the pose: displacement of
the centre of mass from home in m, ZYX Euler angles in rad); everything else is optional and
drawn when present: pose_ref[1..6] (the reference pose, in the same order), e[k] (leg errors,
m), i_v[k] (valve currents, A), p_1[k], p_2[k] (chamber pressures, Pa absolute), F_leg[k] (N),
x_p[k] (piston displacements, m), saturated (0/1), k = 1..6.

OUT.png, in display units: (a) translations x, y, z (mm) and (b) rotations roll, pitch, yaw
(deg), each with its reference dashed; (c) leg errors (mm); (d) valve currents (mA, saturated
intervals shaded); (e) piston-side and (f) rod-side chamber pressures (bar); when recorded,
(g) leg forces (kN) and (h) piston displacements (mm, with the stroke).

DRAWING.png: the platform in 3-D at several instants (by default the instants whose platform
joint positions are farthest apart, so the extremes of the motion are among them; or
--instants): base hexagon through the base joints (z = 0), the legs (thick: cylinder body from
the base joint, thin: rod to the platform joint), the platform hexagon through the platform
joints, its centre of mass with the platform's axes, and the home platform dotted. Below, the
same instants seen along x and along y (2-D, to scale), where heave, roll and pitch are plain.

ANIMATION.gif: the 3-D drawing over the run, subsampled at FPS frames per simulated second
(default 20) and played in real time, with the time and the pose.

Geometry: ``stewart_reference`` (base_joints, platform_joints, z_home, euler_to_R) with the
default parameters, updated by the geometry keys of the platform FMU's parameters in the scenario
when --scenario is given (its ``description`` is then the title, unless --title).
"""

from __future__ import annotations

import argparse
import re
import sys
import tomllib
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.animation import FuncAnimation, PillowWriter
from matplotlib.ticker import MaxNLocator
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

import stewart_reference as sr
from plot_common import CsvError, save_grid
from plot_common import read_columns as _read_columns

POSE = ("x", "y", "z", "roll", "pitch", "yaw")
REQUIRED = ("time", *POSE)
LEGS = range(1, 7)
#: One colour per leg, the same in every picture.
LEG_COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown")
AXIS_COLOURS = ("tab:red", "tab:green", "tab:blue")  # x, y, z / roll, pitch, yaw
#: Parameters of the platform FMU that change the drawing.
GEOMETRY_KEYS = ("r_a", "r_b", "beta_a", "beta_b", "h_c", "l_0", "stroke")
#: Length of a leg's cylinder body, as a fraction of the retracted length l_0.
BODY_FRACTION = 0.55


def read_columns(path: str | Path, required=REQUIRED) -> dict[str, np.ndarray]:
    """Every column of the CSV as a float array; the pose columns must be among them."""
    return _read_columns(path, required)


def read_scenario(path: str | Path) -> tuple[str | None, dict[str, float]]:
    """(description, geometry overrides of the platform's parameters) of a scenario file.

    Format 2 is TOML (tomllib): the platform is the ``[[fmu]]`` whose ``path`` is a
    ``StewartPlatform.fmu`` (else the one named ``plant``), its ``parameters`` give the
    geometry. Format 1 is not TOML (a key and a table both named ``plant``): its one-line
    ``key = value`` entries of ``[plant]`` are read line by line.
    """
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as err:
        raise CsvError(f"{path}: cannot read the scenario: {err}") from None
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError:
        doc = None
    if doc is not None and doc.get("format") != 1:
        fmus = doc.get("fmu", [])
        platform = next(
            (f for f in fmus if str(f.get("path", "")).endswith("StewartPlatform.fmu")), None
        )
        platform = platform or next((f for f in fmus if f.get("name") == "plant"), {})
        geometry = {}
        for key, value in platform.get("parameters", {}).items():
            if key in GEOMETRY_KEYS:
                if isinstance(value, bool) or not isinstance(value, (int, float)):
                    raise CsvError(f"{path}: {key}: not a number: {value!r}")
                geometry[key] = float(value)
        return doc.get("description"), geometry
    return _read_scenario_format_1(path, text.splitlines())


def _read_scenario_format_1(path: Path, lines: list[str]) -> tuple[str | None, dict[str, float]]:
    """Format 1: ``description`` and the geometry keys of ``[plant]``, line by line."""
    description, geometry, table = None, {}, None
    for lineno, line in enumerate(lines, start=1):
        line = line.strip()
        if m := re.fullmatch(r"\[\s*([A-Za-z0-9_-]+)\s*\]\s*(#.*)?", line):
            table = m.group(1)
            continue
        m = re.match(r"([A-Za-z0-9_-]+)\s*=\s*(.*)", line)
        if not m:
            continue
        key, value = m.groups()
        if table is None and key == "description":
            v = re.match(r'"((?:[^"\\]|\\.)*)"', value)
            if v:
                description = re.sub(r"\\(.)", r"\1", v.group(1))
        elif table == "plant" and key in GEOMETRY_KEYS:
            try:
                geometry[key] = float(value.split("#")[0])
            except ValueError:
                raise CsvError(f"{path}:{lineno}: {key}: not a number: {value}") from None
    return description, geometry


def leg_columns(d: dict[str, np.ndarray], name: str) -> list[tuple[int, np.ndarray]]:
    """[(k, column name[k])] of the legs recorded."""
    return [(k, d[f"{name}[{k}]"]) for k in LEGS if f"{name}[{k}]" in d]


def reference_pose(d: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The reference of each pose coordinate recorded (pose_ref[1..6] = x, y, z, roll, ...)."""
    return {c: d[f"pose_ref[{j}]"] for j, c in enumerate(POSE, start=1) if f"pose_ref[{j}]" in d}


# --------------------------------------------------------------------------------------------
# Geometry
# --------------------------------------------------------------------------------------------


class Geometry:
    """The platform's joints and home height (mm) from ``stewart_reference``."""

    def __init__(self, overrides: dict[str, float] | None = None):
        p = sr.params_with(overrides or {})
        self.a = sr.base_joints(p) * 1e3  # (6, 3), base frame, z = 0
        self.b = sr.platform_joints(p) * 1e3  # (6, 3), platform frame
        self.z_home = sr.z_home(p) * 1e3
        self.l_0 = p["l_0"] * 1e3
        self.stroke = p["stroke"] * 1e3
        self.h_c = p["h_c"] * 1e3
        self.r_a = p["r_a"] * 1e3
        self.body = BODY_FRACTION * self.l_0
        # hexagon orders: by angle about the z axis
        self.base_order = np.argsort(np.arctan2(self.a[:, 1], self.a[:, 0]))
        self.platform_order = np.argsort(np.arctan2(self.b[:, 1], self.b[:, 0]))

    def frame(self, pose) -> dict[str, np.ndarray]:
        """Everything to draw of one pose (x, y, z in m, roll, pitch, yaw in rad), in mm."""
        x, y, z, roll, pitch, yaw = (float(v) for v in pose)
        R = sr.euler_to_R(roll, pitch, yaw)
        com = np.array([1e3 * x, 1e3 * y, self.z_home + 1e3 * z])
        B = com + self.b @ R.T  # platform joints, base frame
        d = B - self.a
        length = np.linalg.norm(d, axis=1)
        n = d / length[:, None]
        body_end = self.a + n * np.minimum(self.body, length)[:, None]
        return {"com": com, "R": R, "B": B, "body_end": body_end, "length": length}

    def joint_cloud(self, poses: np.ndarray) -> np.ndarray:
        """Platform joint positions (n, 18) of n poses: the metric for picking instants."""
        return np.array([self.frame(q)["B"].ravel() for q in poses])

    def limits(self) -> tuple[tuple[float, float], ...]:
        r = 1.08 * self.r_a
        return (-r, r), (-r, r), (0.0, self.z_home + self.h_c + 0.6 * self.stroke)


def pick_instants(t: np.ndarray, poses: np.ndarray, geom: Geometry, n: int) -> np.ndarray:
    """Row indices of n instants spread over the motion: the first row, then again and again
    the row whose platform joints are farthest from those of every row picked (so both ends of
    a motion are in), sorted by time."""
    step = max(1, len(t) // 1500)
    rows = np.arange(0, len(t), step)
    cloud = geom.joint_cloud(poses[rows])
    picked = [0]
    dist = np.linalg.norm(cloud - cloud[0], axis=1)
    while len(picked) < min(n, len(rows)):
        k = int(np.argmax(dist))
        if dist[k] < 1e-6 * geom.r_a:  # the platform hardly moves
            break
        picked.append(k)
        dist = np.minimum(dist, np.linalg.norm(cloud - cloud[k], axis=1))
    if len(picked) < n:  # fill in evenly in time
        extra = np.linspace(0, len(rows) - 1, n + 2)[1:-1].round().astype(int)
        picked += [k for k in extra if k not in picked][: n - len(picked)]
    return np.sort(rows[picked])


def rows_at(t: np.ndarray, times) -> np.ndarray:
    """Index of the row nearest to each time."""
    return np.array([int(np.argmin(np.abs(t - s))) for s in times])


# --------------------------------------------------------------------------------------------
# (1) Time histories
# --------------------------------------------------------------------------------------------


def _not_recorded(ax, what: str):
    ax.text(
        0.5,
        0.5,
        f"{what}: not recorded",
        transform=ax.transAxes,
        ha="center",
        va="center",
        color="0.4",
    )
    ax.set_yticks([])


def _legend_on_top(ax, room=0.22):
    """The legend in one row above the curves, in room made for it at the top."""
    handles, labels = ax.get_legend_handles_labels()
    if not handles:
        return
    lo, hi = ax.get_ylim()
    ax.set_ylim(lo, hi + room * (hi - lo))
    ax.legend(
        handles,
        labels,
        loc="upper center",
        fontsize=7,
        ncol=len(handles),
        handlelength=1.5,
        columnspacing=1.0,
        borderaxespad=0.3,
    )


def _legs_panel(ax, d, name, scale, ylabel, title, style="-"):
    cols = leg_columns(d, name)
    if not cols:
        _not_recorded(ax, name)
    for k, v in cols:
        ax.plot(d["time"], v * scale, style, color=LEG_COLOURS[k - 1], lw=0.9, label=f"leg {k}")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    return cols


def plot_history(
    d: dict[str, np.ndarray],
    png_path: str | Path,
    title: str | None = None,
    stroke_mm: float | None = None,
) -> Path:
    t = d["time"]
    extra = any(f"{c}[{k}]" in d for c in ("F_leg", "x_p") for k in LEGS)
    nrows = 4 if extra else 3
    fig, axes = plt.subplots(
        nrows, 2, figsize=(11, 2.9 * nrows + 0.4), sharex=True, constrained_layout=True
    )
    ref = reference_pose(d)

    a, b = axes[0]
    for ax, names, scale, unit, what in (
        (a, POSE[:3], 1e3, "mm", "translations"),
        (b, POSE[3:], 180.0 / np.pi, "deg", "rotations"),
    ):
        for c, colour in zip(names, AXIS_COLOURS):
            # the reference wide and pale under the response, so that it shows where they meet
            if c in ref:
                ax.plot(t, ref[c] * scale, "--", color=colour, lw=2.6, alpha=0.45, label=f"{c} ref")
            ax.plot(t, d[c] * scale, "-", color=colour, lw=1.1, label=c)
        ax.set_ylabel(f"{what} ({unit})")
    a.set_title("(a) Platform translations" + (" (dashed: reference)" if ref else ""))
    b.set_title("(b) Platform rotations" + (" (dashed: reference)" if ref else ""))

    c, dd = axes[1]
    _legs_panel(c, d, "e", 1e3, "$e_k$ (mm)", "(c) Leg errors")
    _legs_panel(dd, d, "i_v", 1e3, "$i_v$ (mA)", "(d) Valve currents")
    if "saturated" in d and np.any(d["saturated"] > 0.5):
        sat = d["saturated"] > 0.5
        edges = np.flatnonzero(np.diff(np.concatenate([[0], sat.astype(int), [0]])))
        for s, e in zip(edges[::2], edges[1::2]):
            dd.axvspan(t[s], t[min(e, len(t) - 1)], color="0.85", zorder=0, lw=0)
        dd.plot([], [], "s", color="0.85", label="saturated")

    e, f = axes[2]
    _legs_panel(e, d, "p_1", 1e-5, "$p_1$ (bar)", "(e) Piston-side chamber pressures")
    _legs_panel(f, d, "p_2", 1e-5, "$p_2$ (bar)", "(f) Rod-side chamber pressures")
    lo = min([ax.get_ylim()[0] for ax in (e, f)])
    hi = max([ax.get_ylim()[1] for ax in (e, f)])
    for ax in (e, f):
        ax.set_ylim(lo, hi)

    if extra:
        g, h = axes[3]
        _legs_panel(g, d, "F_leg", 1e-3, "$F_{leg}$ (kN)", "(g) Leg forces")
        cols = _legs_panel(h, d, "x_p", 1e3, "$x_p$ (mm)", "(h) Piston displacements")
        if cols and stroke_mm is not None:
            for lim in (0.0, stroke_mm):
                h.axhline(lim, color="k", lw=0.8, ls=":")
            h.text(
                0.99,
                stroke_mm,
                f"stroke 0 to {stroke_mm:.0f} mm (dotted) ",
                transform=h.get_yaxis_transform(),
                fontsize=7,
                ha="right",
                va="bottom",
            )

    for ax in axes.flat:
        _legend_on_top(ax)
    return save_grid(fig, axes, png_path, title, dpi=110)


# --------------------------------------------------------------------------------------------
# (2), (3) The platform drawn
# --------------------------------------------------------------------------------------------


def _closed(points: np.ndarray, order: np.ndarray) -> np.ndarray:
    return points[np.concatenate([order, order[:1]])]


class PlatformArtist:
    """The platform's artists on a 3-D axes (its view set first); ``update(pose)`` moves them."""

    def __init__(self, ax, geom: Geometry, labels: bool = True):
        self.ax, self.geom = ax, geom
        base = _closed(geom.a, geom.base_order)
        # drawn in this order (base, legs, home outline, platform, centre of mass and axes):
        # depth sorting would put the translucent base over the legs
        ax.computed_zorder = False
        ax.add_collection3d(
            Poly3DCollection([base], facecolor="0.8", edgecolor="0.3", alpha=0.5, lw=1.0, zorder=0)
        )
        ax.scatter(*geom.a.T, color="k", s=10, depthshade=False, zorder=1)
        home = geom.frame(np.zeros(6))
        ax.plot(*_closed(home["B"], geom.platform_order).T, ":", color="0.35", lw=1.1, zorder=3)
        if labels:
            for k in LEGS:
                p = geom.a[k - 1] * 1.14
                ax.text(
                    p[0],
                    p[1],
                    0.0,
                    str(k),
                    color=LEG_COLOURS[k - 1],
                    fontsize=8,
                    ha="center",
                    va="center",
                    fontweight="bold",
                    zorder=7,
                )
        # legs nearer the viewer over those farther away (2 < zorder < 3)
        el, az = np.radians(ax.elev), np.radians(ax.azim)
        view = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
        middle = 0.5 * (geom.a + home["B"])
        rank = np.argsort(np.argsort(middle @ view))
        self.body = [
            ax.plot(
                [],
                [],
                [],
                "-",
                color=LEG_COLOURS[k],
                lw=6.0,
                solid_capstyle="butt",
                zorder=2.05 + 0.1 * rank[k],
            )[0]
            for k in range(6)
        ]
        self.rod = [
            ax.plot([], [], [], "-", color="0.25", lw=1.8, zorder=2.0 + 0.1 * rank[k])[0]
            for k in range(6)
        ]
        self.plate = Poly3DCollection(
            [base], facecolor="tab:cyan", edgecolor="k", alpha=0.35, lw=1.2, zorder=4
        )
        ax.add_collection3d(self.plate)
        self.joints = ax.plot([], [], [], "o", color="k", ms=2.5, zorder=5)[0]
        self.com = ax.plot([], [], [], "o", color="k", ms=4, zorder=6)[0]
        self.axes = [ax.plot([], [], [], "-", color=c, lw=1.5, zorder=5)[0] for c in AXIS_COLOURS]

    def update(self, pose):
        fr = self.geom.frame(pose)
        a, B, m = self.geom.a, fr["B"], fr["body_end"]
        for k in range(6):
            self.body[k].set_data_3d(*np.array([a[k], m[k]]).T)
            self.rod[k].set_data_3d(*np.array([m[k], B[k]]).T)
        self.joints.set_data_3d(*B.T)
        self.plate.set_verts([B[self.geom.platform_order]])
        com = fr["com"]
        self.com.set_data_3d([com[0]], [com[1]], [com[2]])
        arm = 0.45 * self.geom.r_a
        for j, line in enumerate(self.axes):
            line.set_data_3d(*np.array([com, com + arm * fr["R"][:, j]]).T)
        return [*self.body, *self.rod, self.joints, self.plate, self.com, *self.axes]


def setup_3d(ax, geom: Geometry, elev=15.0, azim=40.0, zoom=1.15):
    (x0, x1), (y0, y1), (z0, z1) = geom.limits()
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_zlim(z0, z1)
    ax.set_box_aspect((x1 - x0, y1 - y0, z1 - z0), zoom=zoom)
    ax.view_init(elev=elev, azim=azim)
    ax.set_xlabel("x (mm)", fontsize=7, labelpad=-4)
    ax.set_ylabel("y (mm)", fontsize=7, labelpad=-4)
    ax.set_zlabel("z (mm)", fontsize=7, labelpad=-4)
    ax.tick_params(labelsize=6, pad=-2)
    ax.xaxis.set_major_locator(MaxNLocator(3))
    ax.yaxis.set_major_locator(MaxNLocator(3))
    ax.zaxis.set_major_locator(MaxNLocator(4))


def pose_text(pose) -> str:
    """The pose in mm and degrees, on two lines (no "-0.0")."""
    mm = [np.round(1e3 * v, 1) + 0.0 for v in pose[:3]]
    deg = [np.round(np.degrees(v), 2) + 0.0 for v in pose[3:]]
    return (
        f"x, y, z = {mm[0]:+.1f}, {mm[1]:+.1f}, {mm[2]:+.1f} mm\n"
        f"roll, pitch, yaw = {deg[0]:+.2f}, {deg[1]:+.2f}, {deg[2]:+.2f}°"
    )


def _side_view(ax, geom: Geometry, frames, times, horizontal: int, title: str):
    """The platform of each frame projected on the plane (horizontal axis, z), to scale and
    cropped to the platform: the hexagon through its joints, the centre of mass with the
    the rods; the home platform dotted."""
    name = "xy"[horizontal]
    cmap = plt.get_cmap("viridis")
    n = len(frames)
    home = geom.frame(np.zeros(6))
    zs = [home["B"][:, 2], home["com"][2:]]
    for i, (fr, t) in enumerate(zip(frames, times)):
        colour = cmap(0.9 * i / max(1, n - 1))
        B, com = fr["B"], fr["com"]
        for k in range(6):
            ax.plot(
                [fr["body_end"][k, horizontal], B[k, horizontal]],
                [fr["body_end"][k, 2], B[k, 2]],
                "-",
                color=colour,
                lw=0.6,
                alpha=0.4,
            )
        ax.plot(
            *_closed(B, geom.platform_order)[:, [horizontal, 2]].T,
            "-",
            color=colour,
            lw=1.8,
            label=f"t = {t:.2f} s",
        )
        ax.plot(com[horizontal], com[2], "o", color=colour, ms=4)
        zs += [B[:, 2], com[2:]]
    ax.plot(
        *_closed(home["B"], geom.platform_order)[:, [horizontal, 2]].T,
        ":",
        color="k",
        lw=1.2,
        label="home",
    )
    zs = np.concatenate(zs)
    margin = 0.08 * geom.r_a
    ax.set_ylim(zs.min() - margin, zs.max() + margin)
    span = 1.25 * np.max(np.abs(home["B"][:, :2]))
    ax.set_xlim(-span, span)
    ax.set_aspect("equal")
    ax.set_xlabel(f"{name} (mm)")
    ax.set_ylabel("z (mm)")
    ax.set_title(title, fontsize=9)
    ax.grid(True, alpha=0.3)


def draw_platform(
    d: dict[str, np.ndarray],
    geom: Geometry,
    png_path: str | Path,
    title: str | None = None,
    instants=None,
    n: int = 6,
) -> Path:
    t = d["time"]
    poses = np.column_stack([d[c] for c in POSE])
    idx = rows_at(t, instants) if instants else pick_instants(t, poses, geom, n)
    n = len(idx)
    ncol = 3 if n > 4 else n
    nrow = int(np.ceil(n / ncol))
    fig = plt.figure(figsize=(4.4 * max(ncol, 2), 0.7 + 4.0 * nrow + 2.8))
    top, mid, bottom = fig.subfigures(3, 1, height_ratios=[0.7, 4.0 * nrow, 2.8])

    handles = [
        plt.Line2D(
            [],
            [],
            color="0.5",
            lw=6,
            solid_capstyle="butt",
            label=f"cylinder body ({BODY_FRACTION:g} $l_0$ = {geom.body:.0f} mm)",
        ),
        plt.Line2D([], [], color="0.25", lw=1.8, label="rod"),
        plt.Line2D([], [], ls=":", color="0.45", label="platform at home"),
        plt.Line2D([], [], marker="o", ls="", color="k", label="centre of mass"),
        *[
            plt.Line2D([], [], color=c, lw=1.5, label=f"platform {a} axis")
            for c, a in zip(AXIS_COLOURS, "xyz")
        ],
        *[plt.Line2D([], [], color=LEG_COLOURS[k - 1], lw=4, label=f"leg {k}") for k in LEGS],
    ]
    top.legend(handles=handles, loc="lower center", ncol=7, fontsize=7.5, frameon=False)
    top.suptitle(title or "Stewart platform", fontsize=11, y=0.98)

    for i, k in enumerate(idx):
        ax = mid.add_subplot(nrow, ncol, i + 1, projection="3d")
        setup_3d(ax, geom)
        PlatformArtist(ax, geom).update(poses[k])
        ax.set_title(f"t = {t[k]:.3f} s\n{pose_text(poses[k])}", fontsize=8, y=0.96)
    mid.subplots_adjust(left=0.0, right=1.0, bottom=0.0, top=0.97, wspace=0.0, hspace=0.08)

    frames = [geom.frame(poses[k]) for k in idx]
    axes = bottom.subplots(1, 2)
    for ax, horizontal, look in (
        (axes[0], 1, "along x (roll tilts it)"),
        (axes[1], 0, "along y (pitch tilts it)"),
    ):
        _side_view(
            ax, geom, frames, t[idx], horizontal, f"the platform seen {look}; to scale, cropped"
        )
    bottom.legend(
        *axes[0].get_legend_handles_labels(),
        loc="lower center",
        ncol=n + 1,
        fontsize=8,
        frameon=False,
    )
    bottom.subplots_adjust(left=0.07, right=0.98, bottom=0.2, top=0.92, wspace=0.18)
    png_path = Path(png_path)
    fig.savefig(png_path, dpi=100)
    plt.close(fig)
    return png_path


def animate_platform(
    d: dict[str, np.ndarray],
    geom: Geometry,
    gif_path: str | Path,
    title: str | None = None,
    fps: float = 20.0,
) -> Path:
    t = d["time"]
    poses = np.column_stack([d[c] for c in POSE])
    idx = np.unique(rows_at(t, np.arange(t[0], t[-1] + 0.5 / fps, 1.0 / fps)))
    fig = plt.figure(figsize=(5.4, 5.0))
    ax = fig.add_axes([0.06, -0.02, 0.96, 0.92], projection="3d")
    setup_3d(ax, geom)
    artist = PlatformArtist(ax, geom)
    if title:
        fig.text(0.5, 0.975, title, ha="center", va="top", fontsize=7.5, wrap=True)
    label = fig.text(0.03, 0.91, "", fontsize=8, va="top", family="monospace")

    def frame(i):
        k = idx[i]
        label.set_text(f"t = {t[k]:6.3f} s\n{pose_text(poses[k])}")
        return [*artist.update(poses[k]), label]

    anim = FuncAnimation(fig, frame, frames=len(idx), blit=False)
    gif_path = Path(gif_path)
    anim.save(gif_path, writer=PillowWriter(fps=fps), dpi=80)
    plt.close(fig)
    return gif_path


# --------------------------------------------------------------------------------------------
# Command line
# --------------------------------------------------------------------------------------------


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="plot_stewart.py",
        description="Pictures of a Stewart platform run: time histories (OUT.png), "
        "a 3-D drawing at several instants and an animated GIF.",
    )
    parser.add_argument("csv", metavar="RESULT.csv")
    parser.add_argument("png", metavar="OUT.png")
    parser.add_argument("--drawing", metavar="DRAWING.png", help="the platform at several instants")
    parser.add_argument("--gif", metavar="ANIMATION.gif", help="the platform's motion, animated")
    parser.add_argument(
        "--scenario",
        metavar="SCENARIO.toml",
        help="title from its description, geometry from the platform FMU's parameters",
    )
    parser.add_argument(
        "--title", help="title of the pictures (default: the scenario's description)"
    )
    parser.add_argument(
        "--instants",
        metavar="T1,T2,...",
        help="times (s) of the drawing (default: 6 spread over the motion)",
    )
    parser.add_argument(
        "--fps",
        type=float,
        default=20.0,
        help="GIF frames per simulated second, played in real time (default 20; "
        "GIF delays are whole centiseconds, so 10, 20, 25 are exact)",
    )
    args = parser.parse_args(argv)
    try:
        title, geometry = args.title, {}
        if args.scenario:
            description, geometry = read_scenario(args.scenario)
            title = title or description
        instants = None
        if args.instants:
            try:
                instants = [float(s) for s in args.instants.split(",") if s.strip()]
            except ValueError:
                raise CsvError(
                    f"--instants {args.instants!r}: expected times in s, separated by commas"
                ) from None
        if not args.fps > 0:
            raise CsvError(f"--fps {args.fps}: must be positive")
        d = read_columns(args.csv)
        geom = Geometry(geometry)
        plot_history(d, args.png, title, stroke_mm=geom.stroke)
        written = [args.png]
        if args.drawing:
            draw_platform(d, geom, args.drawing, title, instants)
            written.append(args.drawing)
        if args.gif:
            animate_platform(d, geom, args.gif, title, args.fps)
            written.append(args.gif)
    except (CsvError, KeyError, ValueError) as err:
        print(f"plot_stewart.py: error: {err}", file=sys.stderr)
        return 2
    print(f"plot_stewart.py: wrote {', '.join(map(str, written))}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
