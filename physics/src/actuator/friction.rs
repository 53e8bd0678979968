//! Piston friction and end stops (`plant.md` "The one-dof mechanism": F_fr and F_stop).

use super::params::ActuatorParams;

/// `exp(−r²)`, short-cut to its exact value 0 where it underflows (`r² > 746`).
#[inline]
fn gauss(r: f64) -> f64 {
    let r2 = r * r;
    if r2 > 746.0 {
        0.0
    } else {
        (-r2).exp()
    }
}

/// `tanh(y)`, short-cut to its exact value ±1 for `|y| ≥ 22` (where f64 tanh is ±1).
#[inline]
fn tanh(y: f64) -> f64 {
    if y.abs() >= 22.0 {
        y.signum()
    } else {
        y.tanh()
    }
}

/// Friction force opposing the piston, N (`plant.md`, F_fr of eq. 16/17g):
/// `[F_c + (F_s − F_c)·exp(−(v_p/v_s)²)]·tanh(v_p/v_th) + (sigma + damping)·v_p`,
/// a tanh-smoothed Stribeck curve plus the cylinder's viscous term and the mechanism's joint
/// friction reflected to the piston axis (`damping`: the beam's `b_pin·φ′²`, N·s/m). Odd in
/// `v_p`, zero at `v_p = 0`.
#[inline]
pub fn friction_force(p: &ActuatorParams, v_p: f64, damping: f64) -> f64 {
    let r = v_p / p.v_s;
    let stribeck = (p.F_s - p.F_c) * gauss(r) + p.F_c;
    let viscous = damping + p.sigma;
    stribeck * tanh(v_p / p.v_th) + viscous * v_p
}

/// `∂F_fr/∂v_p` of [`friction_force`]: with `r = v_p/v_s`, `e = exp(−r²)`, `τ = tanh(v_p/v_th)`,
/// `−2r/v_s·(F_s − F_c)·e·τ + [F_c + (F_s − F_c)·e]·(1 − τ²)/v_th + sigma + damping`.
#[inline]
pub fn friction_slope(p: &ActuatorParams, v_p: f64, damping: f64) -> f64 {
    let r = v_p / p.v_s;
    let e = gauss(r);
    let tau = tanh(v_p / p.v_th);
    let stribeck = (p.F_s - p.F_c) * e + p.F_c;
    let d_stribeck = -2.0 * r / p.v_s * (p.F_s - p.F_c) * e;
    d_stribeck * tau + stribeck * (1.0 - tau * tau) / p.v_th + (damping + p.sigma)
}

/// End-stop force on the piston, N (`plant.md` "End stops"): with penetration `d` (−x_p below
/// 0, x_p − stroke above the stroke) and its rate `ḋ`, magnitude `max(0, k_stop·d + c_stop·ḋ)`,
/// directed back into the stroke (positive below 0, negative above); 0 within `[0, stroke]`.
#[inline]
pub fn end_stop_force(p: &ActuatorParams, x_p: f64, v_p: f64) -> f64 {
    if x_p < 0.0 {
        (-p.k_stop * x_p - p.c_stop * v_p).max(0.0)
    } else if x_p > p.stroke {
        -(p.k_stop * (x_p - p.stroke) + p.c_stop * v_p).max(0.0)
    } else {
        0.0
    }
}

/// `(∂F_stop/∂x_p, ∂F_stop/∂v_p)` of [`end_stop_force`]: `(−k_stop, −c_stop)` while a stop
/// pushes, else `(0, 0)` (one-sided at the kinks).
#[inline]
pub fn end_stop_slopes(p: &ActuatorParams, x_p: f64, v_p: f64) -> (f64, f64) {
    if end_stop_force(p, x_p, v_p) != 0.0 {
        (-p.k_stop, -p.c_stop)
    } else {
        (0.0, 0.0)
    }
}
