"""Valve-current test profiles shared by the FMU-vs-reference test and the scipy benchmark."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

#: Knots (time s, current mA) of the plant test profile, linear in between; "hold" stands for
#: the plant's hold current i_hold. It visits both signs, the null (0 A) and saturation (+-20 mA
#: peaks, which the plant clamps at i_N = 15 mA; |i| >= 15 mA for ~7 ms each), and ends with a
#: slow +-1 mA sweep through null. The rates are chosen with the reference model so that the
#: piston decelerates without cavitation (p_1, p_2 stay above ~1.6 bar absolute and below
#: ~110 bar) and stays well inside the stroke (x_p within 0.100-0.271 m, |v_p| < 1.19 m/s).
#: Abrupt steps down in |i| while the piston moves fast would cavitate the inlet chamber.
TEST_PROFILE_KNOTS_MA: tuple[tuple[float, float | str], ...] = (
    (0.000, "hold"),
    (0.080, "hold"),
    (0.120, 4.0),
    (0.130, 4.0),
    (0.145, 20.0),
    (0.147, 20.0),
    (0.152, 15.0),
    (0.280, 4.0),
    (0.290, 4.0),
    (0.390, 0.0),
    (0.420, 0.0),
    (0.460, -4.0),
    (0.480, -4.0),
    (0.495, -20.0),
    (0.497, -20.0),
    (0.502, -15.0),
    (0.630, -4.0),
    (0.650, -4.0),
    (0.750, 0.0),
    (0.780, 0.0),
    (0.810, 1.0),
    (0.870, -1.0),
    (0.900, "hold"),
    (1.000, "hold"),
)


def piecewise_linear(knots: Sequence[tuple[float, float]]):
    """A function t -> i interpolating the knots linearly, constant outside them."""
    tk = np.array([k[0] for k in knots], dtype=float)
    ik = np.array([k[1] for k in knots], dtype=float)

    def current(t: float) -> float:
        return float(np.interp(t, tk, ik))

    return current


def comparison_profile(i_hold: float):
    """The plant test profile as a function of time, with "hold" replaced by i_hold."""
    return piecewise_linear(
        [(t, i_hold if v == "hold" else v * 1e-3) for t, v in TEST_PROFILE_KNOTS_MA]
    )


def zoh_samples(
    current, stop_time: float = 1.0, step: float = 1e-3
) -> tuple[np.ndarray, np.ndarray]:
    """Communication grid t_n = n*step over [0, stop_time] and the current sampled on it."""
    n = int(round(stop_time / step))
    t = np.arange(n + 1) * step
    return t, np.array([current(tn) for tn in t])


#: Knots (time s, current mA; "hold" = i_hold) of the low-pressure profile: +6 mA for 100 ms,
#: then the valve snaps back to the hold current while the piston moves at speed, later the
#: same retracting. The moving load drains the inlet chamber (and, rebounding, the other) to
#: a few mbar absolute, where the entrained air carries the chambers (plant.md "Entrained air
#: and cavitation"); x_p stays within 0.10-0.17 m.
LOW_PRESSURE_KNOTS_MA: tuple[tuple[float, float | str], ...] = (
    (0.000, "hold"),
    (0.020, "hold"),
    (0.030, 6.0),
    (0.130, 6.0),
    (0.131, "hold"),
    (0.300, "hold"),
    (0.310, -6.0),
    (0.360, -6.0),
    (0.361, "hold"),
    (0.400, "hold"),
)


def low_pressure_profile(i_hold: float):
    """The low-pressure profile as a function of time, with "hold" replaced by i_hold."""
    return piecewise_linear(
        [(t, i_hold if v == "hold" else v * 1e-3) for t, v in LOW_PRESSURE_KNOTS_MA]
    )
