//! The four-quadrant valve inversion of controller.md against the model it inverts: the
//! steady-state four-orifice bridge of plant.md (orifice law s(Δp), the conductance table),
//! written independently here: no hoses (p_P = p_s, p_T' = p_T), no piston leakage, chambers
//! at the pressures that pass the flows A_1·v_f and A_2·v_f.

use servo_physics::control::law::{valve_current, D_MIN_FRACTION};
use servo_physics::ActuatorParams;

/// plant.md: s(Δp) = Δp / (Δp² + dp_reg²)^(1/4).
fn s(dp: f64, reg: f64) -> f64 {
    dp / (dp * dp + reg * reg).sqrt().sqrt()
}

/// plant.md's table: (k_PA, k_PB, k_BT, k_AT).
fn conductances(k_1: f64, k_0: f64, i: f64) -> (f64, f64, f64, f64) {
    let open = k_1 * i.abs() + k_0;
    if i >= 0.0 {
        (open, k_0, open, k_0)
    } else {
        (k_0, open, k_0, open)
    }
}

/// Root of a decreasing function by bisection on an expanding bracket, to the last bit.
fn decreasing_root(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    while f(lo) < 0.0 {
        lo -= 2.0 * (hi - lo);
    }
    while f(hi) > 0.0 {
        hi += 2.0 * (hi - lo);
    }
    for _ in 0..400 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if f(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Steady-state chamber pressures for current i and piston velocity v:
/// `k_PA·s(p_s − p_1) − k_AT·s(p_1 − p_T) = A_1·v`, `k_PB·s(p_s − p_2) − k_BT·s(p_2 − p_T) = −A_2·v`.
fn chamber_pressures(p: &ActuatorParams, k_1: f64, i: f64, v: f64) -> (f64, f64) {
    let (k_pa, k_pb, k_bt, k_at) = conductances(k_1, p.K_0, i);
    let r = p.dp_reg;
    let p_1 = decreasing_root(
        |p_1| k_pa * s(p.p_s - p_1, r) - k_at * s(p_1 - p.p_T, r) - p.A_1 * v,
        p.p_T,
        p.p_s,
    );
    let p_2 = decreasing_root(
        |p_2| k_pb * s(p.p_s - p_2, r) - k_bt * s(p_2 - p.p_T, r) + p.A_2 * v,
        p.p_T,
        p.p_s,
    );
    (p_1, p_2)
}

/// The piston force the valve makes at current i and velocity v.
fn piston_force(p: &ActuatorParams, k_1: f64, i: f64, v: f64) -> f64 {
    let (p_1, p_2) = chamber_pressures(p, k_1, i, v);
    p.A_1 * p_1 - p.A_2 * p_2
}

/// The velocity at which the valve at current i makes force f (the force falls with v).
fn velocity_at_force(p: &ActuatorParams, k_1: f64, i: f64, f: f64) -> f64 {
    decreasing_root(|v| piston_force(p, k_1, i, v) - f, -1.0, 1.0)
}

/// Leak-free valve with a negligible regularisation: the inversion must be exact.
fn ideal() -> ActuatorParams {
    ActuatorParams {
        K_0: 0.0,
        dp_reg: 1e-6,
        ..ActuatorParams::default()
    }
}

/// Demanded (force, flow velocity) in all four quadrants, several magnitudes, all inside the
/// actuator's force range (D > D_min).
fn demands() -> Vec<(f64, f64)> {
    let forces = [-2500.0, -1000.0, -100.0, 0.0, 300.0, 1031.0, 3000.0, 6500.0];
    let speeds = [1e-4, 1e-3, 0.02, 0.1, 0.375, 0.8];
    let mut out = Vec::new();
    for &f in &forces {
        for &v in &speeds {
            out.push((f, v));
            out.push((f, -v));
        }
    }
    out
}

#[test]
fn inversion_is_exact_for_the_leak_free_valve() {
    let p = ideal();
    let k_1 = p.k_1();
    let scale = p.p_s * p.A_1;
    let mut n = 0;
    for (f, v_f) in demands() {
        for lambda in [false, true] {
            let inv = valve_current(&p, k_1, f, v_f, lambda);
            assert!(!inv.force_saturated, "{f} {v_f}");
            // With K_0 = 0, λ makes no difference.
            assert_eq!(inv.i_v, valve_current(&p, k_1, f, v_f, !lambda).i_v);
            // The current has the sign of the flow (the quadrant).
            assert_eq!(inv.i_v > 0.0, v_f > 0.0, "{f} {v_f} {inv:?}");
            let f_got = piston_force(&p, k_1, inv.i_v, v_f);
            assert!(
                (f_got - f).abs() <= 1e-9 * scale,
                "force: demanded {f} at v_f = {v_f}, valve makes {f_got} (i = {})",
                inv.i_v
            );
            let v_got = velocity_at_force(&p, k_1, inv.i_v, f);
            assert!(
                (v_got - v_f).abs() <= 1e-9 * v_f.abs(),
                "velocity: demanded {v_f} at F = {f}, valve gives {v_got}"
            );
            n += 1;
        }
    }
    assert_eq!(n, 8 * 12 * 2);
}

#[test]
fn inversion_of_the_plant_valve_module() {
    // The same check through the plant's own orifice law and conductance table, at the
    // plant's default dp_reg (1e4 Pa, whose regularisation error is (dp_reg/Δp)²/4 ≲ 1e-4).
    use servo_physics::actuator::valve::{s as plant_s, Conductances};
    let p = ActuatorParams {
        K_0: 0.0,
        ..Default::default()
    };
    let k_1 = p.k_1();
    for (f, v_f) in demands() {
        let i = valve_current(&p, k_1, f, v_f, false).i_v;
        let c = Conductances::new(k_1, 0.0, 1e3, i); // i_N huge: no clamp here
        let p_1 = decreasing_root(
            |p_1| {
                c.k_pa * plant_s(p.p_s - p_1, p.dp_reg)
                    - c.k_at * plant_s(p_1 - p.p_T, p.dp_reg)
                    - p.A_1 * v_f
            },
            p.p_T,
            p.p_s,
        );
        let p_2 = decreasing_root(
            |p_2| {
                c.k_pb * plant_s(p.p_s - p_2, p.dp_reg) - c.k_bt * plant_s(p_2 - p.p_T, p.dp_reg)
                    + p.A_2 * v_f
            },
            p.p_T,
            p.p_s,
        );
        let f_got = p.A_1 * p_1 - p.A_2 * p_2;
        assert!(
            (f_got - f).abs() < 1e-4 * p.p_s * p.A_1,
            "{f} {v_f}: {f_got}"
        );
    }
}

#[test]
fn leakage_on_tolerance() {
    // With the default leakage K_0 = 1e-9 (and dp_reg = 1e4) the bridge's leakage orifices
    // carry flows the inversion ignores (λ = 0) or half-ignores (λ = 1). At the chamber
    // pressures p_j* of the leak-free model (open-orifice drop Δ_j = A_j²·D/S_3) chamber j
    // has a flow error |δQ_j| ≤ K_0·ℓ_j, ℓ_j = √|p_s − p_j*| + √|p_j* − p_T|, which the open
    // orifice (conductance k = |v_f|·√(S_3/D), slope k/(2√Δ_j)) turns into a pressure error
    // |δp_j| ≤ 2√Δ_j·K_0·ℓ_j/k. First-order force bound: |δF| ≤ A_1|δp_1| + A_2|δp_2|,
    // i.e. relative to the force range p_s·A_1 of order K_0/k ≈ (K_0/K_1)/|i| with
    // K_0/K_1 = 0.044 mA: up to ≈ 2 % at 5 mA. It is checked for |i| ≥ 10·K_0/K_1; below, the
    // leakage dominates the valve and the inversion only promises a finite current.
    let p = ActuatorParams::default();
    let k_1 = p.k_1();
    let s_3 = p.A_1.powi(3) + p.A_2.powi(3);
    let mut worst = [0.0f64; 2];
    let mut checked = 0;
    for (f, v_f) in demands() {
        let d = if v_f >= 0.0 {
            p.p_s * p.A_1 - p.p_T * p.A_2 - f
        } else {
            f + p.p_s * p.A_2 - p.p_T * p.A_1
        };
        let (dp_1, dp_2) = (p.A_1 * p.A_1 * d / s_3, p.A_2 * p.A_2 * d / s_3);
        let (p_1, p_2) = if v_f >= 0.0 {
            (p.p_s - dp_1, p.p_T + dp_2)
        } else {
            (p.p_T + dp_1, p.p_s - dp_2)
        };
        let ell = |p_j: f64| (p.p_s - p_j).abs().sqrt() + (p_j - p.p_T).abs().sqrt();
        let k_open = v_f.abs() * (s_3 / d).sqrt();
        let bound = 2.0 * p.K_0 / k_open
            * (p.A_1 * dp_1.sqrt() * ell(p_1) + p.A_2 * dp_2.sqrt() * ell(p_2));
        for (n, lambda) in [false, true].into_iter().enumerate() {
            let i = valve_current(&p, k_1, f, v_f, lambda).i_v;
            assert!(i.is_finite());
            if i.abs() < 10.0 * p.K_0 / k_1 {
                continue;
            }
            let err = (piston_force(&p, k_1, i, v_f) - f).abs();
            // 1e-4·p_s·A_1 covers the regularisation; 1.2 the second-order terms.
            assert!(
                err <= 1.2 * bound + 1e-4 * p.p_s * p.A_1,
                "λ={lambda} F={f} v_f={v_f} i={i}: error {err} > bound {bound}"
            );
            worst[n] = worst[n].max(err / bound);
            checked += 1;
        }
    }
    // The bound is not vacuous: the worst case reaches a fair part of it.
    assert!(
        checked >= 40 && worst[0] > 0.2 && worst[1] > 0.2,
        "{checked} {worst:?}"
    );
    eprintln!(
        "leakage on: worst force error / first-order bound: λ=0 {:.3}, λ=1 {:.3}",
        worst[0], worst[1]
    );
}

#[test]
fn lambda_one_is_the_papers_eq_14_literally() {
    let p = ActuatorParams::default();
    let k_1 = p.k_1();
    for (f, v_f) in demands().into_iter().filter(|d| d.1 >= 0.0) {
        // eq. (14)/(20): i = ẋ_p·K_1⁻¹ / √((p_s A_1 − p_T A_2 − F)(A_1³ + A_2³)⁻¹) − K_0 K_1⁻¹
        let paper = v_f
            / k_1
            / ((p.p_s * p.A_1 - p.p_T * p.A_2 - f) / (p.A_1.powi(3) + p.A_2.powi(3))).sqrt()
            - p.K_0 / k_1;
        let ours = valve_current(&p, k_1, f, v_f, true).i_v;
        assert!(
            (ours - paper).abs() <= 1e-13 * paper.abs().max(1e-6),
            "{f} {v_f}: {ours} vs {paper}"
        );
    }
    // v_f = 0: sign(0) = +1, so λ = 1 gives the paper's −K_0/K_1 and λ = 0 gives 0.
    let at0 = valve_current(&p, k_1, 500.0, 0.0, true).i_v;
    assert!((at0 + p.K_0 / k_1).abs() < 1e-18);
    assert_eq!(valve_current(&p, k_1, 500.0, 0.0, false).i_v, 0.0);
}

#[test]
fn lambda_one_jumps_by_two_k0_over_k1_at_flow_reversal() {
    let p = ActuatorParams::default();
    let k_1 = p.k_1();
    let eps = 1e-9;
    for f in [-1000.0, 0.0, 1031.0, 4000.0] {
        let up = valve_current(&p, k_1, f, eps, true).i_v;
        let down = valve_current(&p, k_1, f, -eps, true).i_v;
        let jump = 2.0 * p.K_0 / k_1; // 88.6 µA
        assert!(
            ((down - up) - jump).abs() < 1e-3 * jump,
            "F={f}: {}",
            down - up
        );
        let up0 = valve_current(&p, k_1, f, eps, false).i_v;
        let down0 = valve_current(&p, k_1, f, -eps, false).i_v;
        // λ = 0 is continuous: the difference is O(ε).
        assert!((up0 - down0).abs() < 1e-6 * jump, "F={f}: {}", up0 - down0);
        assert!(up0 > 0.0 && down0 < 0.0);
    }
}

#[test]
fn force_beyond_the_actuator_saturates_and_stays_finite() {
    let p = ActuatorParams::default();
    let k_1 = p.k_1();
    let s_3 = p.A_1.powi(3) + p.A_2.powi(3);
    let d_min = D_MIN_FRACTION * p.p_s * p.A_1;
    assert!((d_min - 1e-3 * 110e5 * 6.41e-4).abs() < 1e-12);
    // Extending: D = p_s A_1 − p_T A_2 − F ≤ D_min.
    let f_max = p.p_s * p.A_1 - p.p_T * p.A_2;
    for f in [f_max - 0.99 * d_min, f_max, 2.0 * f_max, 1e15] {
        let inv = valve_current(&p, k_1, f, 0.1, false);
        assert!(inv.force_saturated, "{f}");
        let want = 0.1 * (s_3 / d_min).sqrt() / k_1;
        assert!((inv.i_v - want).abs() < 1e-12 * want, "{f}: {inv:?}");
    }
    assert!(!valve_current(&p, k_1, f_max - 1.01 * d_min, 0.1, false).force_saturated);
    // Retracting: D = F + p_s A_2 − p_T A_1 ≤ D_min.
    let f_min = p.p_T * p.A_1 - p.p_s * p.A_2;
    for f in [f_min + 0.99 * d_min, f_min, -1e15] {
        let inv = valve_current(&p, k_1, f, -0.1, true);
        assert!(inv.force_saturated, "{f}");
        assert!(inv.i_v.is_finite() && inv.i_v < 0.0, "{f}: {inv:?}");
    }
    assert!(!valve_current(&p, k_1, f_min + 1.01 * d_min, -0.1, false).force_saturated);
    // The other quadrant is not saturated by the same force.
    assert!(!valve_current(&p, k_1, f_max, -0.1, false).force_saturated);
    // A NaN force cannot produce a NaN current.
    let nan = valve_current(&p, k_1, f64::NAN, 0.1, false);
    assert!(nan.force_saturated && nan.i_v.is_finite());
}
