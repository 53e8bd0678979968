//! Servovalve (plant.md "Servovalve"): conductance table, port-pressure solvers.

use servo_physics::actuator::valve::{
    ds, return_port_pressure, return_port_solve, s, supply_port_pressure, supply_port_solve,
    Conductances,
};
use servo_physics::PlantParams;

const R: f64 = 1e4;

/// Independent regularised root, written from the spec.
fn s_ref(dp: f64, r: f64) -> f64 {
    dp / (dp * dp + r * r).powf(0.25)
}

fn params() -> PlantParams {
    PlantParams::default()
}

/// Residual of the supply equation and its admissible round-off: 1e-12 of the flows plus
/// what an error of a few ulps in p_P itself produces (k·s'·δp).
fn supply_check(q: f64, p_1: f64, p_2: f64, k_a: f64, k_b: f64, r: f64, p_p: f64) -> (f64, f64) {
    let (f_a, f_b) = (k_a * s_ref(p_p - p_1, r), k_b * s_ref(p_p - p_2, r));
    let res = f_a + f_b - q;
    let slope = k_a * ds(p_p - p_1, r) + k_b * ds(p_p - p_2, r);
    let tol = 1e-12 * (q.abs() + f_a.abs() + f_b.abs()) + 8.0 * f64::EPSILON * p_p.abs() * slope;
    (res, tol)
}

fn return_check(q: f64, p_1: f64, p_2: f64, k_a: f64, k_b: f64, r: f64, p_t: f64) -> (f64, f64) {
    let (f_a, f_b) = (k_a * s_ref(p_1 - p_t, r), k_b * s_ref(p_2 - p_t, r));
    let res = f_a + f_b - q;
    let slope = k_a * ds(p_1 - p_t, r) + k_b * ds(p_2 - p_t, r);
    let tol = 1e-12 * (q.abs() + f_a.abs() + f_b.abs()) + 8.0 * f64::EPSILON * p_t.abs() * slope;
    (res, tol)
}

fn same(a: (f64, f64, f64, f64), b: (f64, f64, f64, f64)) -> bool {
    let c = |x: f64, y: f64| (x - y).abs() <= 1e-15 * y.abs();
    c(a.0, b.0) && c(a.1, b.1) && c(a.2, b.2) && c(a.3, b.3)
}

#[test]
fn conductance_table() {
    let (k_1, k_0, i_n) = (2.0e-5, 1e-9, 0.015);
    let c = Conductances::new(k_1, k_0, i_n, 0.004);
    let open = 8.1e-8; // 2e-5·0.004 + 1e-9
    assert!(
        same((c.k_pa, c.k_pb, c.k_bt, c.k_at), (open, k_0, open, k_0)),
        "{c:?}"
    );
    let c = Conductances::new(k_1, k_0, i_n, -0.004);
    assert!(
        same((c.k_pa, c.k_pb, c.k_bt, c.k_at), (k_0, open, k_0, open)),
        "{c:?}"
    );
    let c = Conductances::new(k_1, k_0, i_n, 0.0);
    assert!(
        same((c.k_pa, c.k_pb, c.k_bt, c.k_at), (k_0, k_0, k_0, k_0)),
        "{c:?}"
    );
    // Clamped to ±i_N.
    let full = 3.01e-7; // 2e-5·0.015 + 1e-9
    let c = Conductances::new(k_1, k_0, i_n, 1.0);
    assert!(
        same((c.k_pa, c.k_bt, c.k_pb, c.k_at), (full, full, k_0, k_0)),
        "{c:?}"
    );
    let c = Conductances::new(k_1, k_0, i_n, -1e9);
    assert!(
        same((c.k_pb, c.k_at, c.k_pa, c.k_bt), (full, full, k_0, k_0)),
        "{c:?}"
    );
    // Never panics, even with a NaN bound.
    let _ = Conductances::new(k_1, k_0, f64::NAN, 0.001);
}

#[test]
fn s_is_the_spec_root_with_a_positive_slope() {
    for dp in [-5e7, -1e4, -3.0, 0.0, 2.0, 9e3, 1e6, 1.2e8] {
        assert!((s(dp, R) - s_ref(dp, R)).abs() <= 1e-14 * s_ref(dp, R).abs());
        assert!(ds(dp, R) > 0.0);
    }
    assert_eq!(s(0.0, R), 0.0);
    assert!((ds(0.0, R) - 1.0 / R.sqrt()).abs() < 1e-16);
    // Odd.
    assert_eq!(s(-123.4, R), -s(123.4, R));
}

/// Grid over flows (both signs, 0, up to 10× rated), currents (both signs, 0, ±i_N, beyond),
/// chamber pressures (equal, near-equal, far apart) and warm starts (good, zero, NaN, far).
#[test]
fn flow_conservation_to_round_off() {
    let p = params();
    let q_n = p.actuator.Q_N;
    let flows = [
        -10.0 * q_n,
        -q_n,
        -1e-3 * q_n,
        -1e-9,
        0.0,
        1e-12,
        1e-6,
        0.3 * q_n,
        q_n,
        10.0 * q_n,
    ];
    let currents = [
        -0.02,
        -p.actuator.i_N,
        -1e-3,
        -1e-7,
        0.0,
        1e-7,
        2e-3,
        p.actuator.i_N,
    ];
    let pressures = [
        (43e5, 68e5),
        (68e5, 43e5),
        (50e5, 50e5),
        (50e5, 50e5 + 1.0),
        (1e5, 110e5),
        (-2e5, 3e5),
    ];
    let mut n = 0;
    for &q in &flows {
        for &i in &currents {
            let k = Conductances::new(p.k_1(), p.actuator.K_0, p.actuator.i_N, i);
            for &(p_1, p_2) in &pressures {
                let mut prev = f64::NAN;
                for guess in [0.0, f64::NAN, 0.5 * (p_1 + p_2), 1e12, -1e12, f64::INFINITY] {
                    let p_p = supply_port_pressure(q, p_1, p_2, k.k_pa, k.k_pb, R, guess);
                    let (res, tol) = supply_check(q, p_1, p_2, k.k_pa, k.k_pb, R, p_p);
                    assert!(
                        res.abs() <= tol,
                        "supply q={q} i={i} p=({p_1},{p_2}) g={guess}: res {res} tol {tol}"
                    );
                    let p_t = return_port_pressure(q, p_1, p_2, k.k_at, k.k_bt, R, guess);
                    let (res, tol) = return_check(q, p_1, p_2, k.k_at, k.k_bt, R, p_t);
                    assert!(
                        res.abs() <= tol,
                        "return q={q} i={i} p=({p_1},{p_2}) g={guess}: res {res} tol {tol}"
                    );
                    if prev.is_finite() {
                        assert!(
                            (p_p - prev).abs() <= 1e-12 * p_p.abs().max(1e5),
                            "guess dependence"
                        );
                    }
                    prev = p_p;
                    n += 1;
                }
            }
        }
    }
    assert_eq!(n, flows.len() * currents.len() * pressures.len() * 6);
}

#[test]
fn solution_is_monotone_in_the_flow() {
    let p = params();
    for i in [-p.actuator.i_N, -1e-5, 0.0, 1e-5, 4e-3] {
        let k = Conductances::new(p.k_1(), p.actuator.K_0, p.actuator.i_N, i);
        let (p_1, p_2) = (43e5, 68e5);
        let mut last_p = f64::NEG_INFINITY;
        let mut last_t = f64::INFINITY;
        let mut guess = (0.0, 0.0);
        for j in -200..=200 {
            let q = 10.0 * p.actuator.Q_N * f64::from(j) / 200.0;
            let p_p = supply_port_pressure(q, p_1, p_2, k.k_pa, k.k_pb, R, guess.0);
            let p_t = return_port_pressure(q, p_1, p_2, k.k_at, k.k_bt, R, guess.1);
            assert!(p_p > last_p, "p_P not increasing at i={i} q={q}");
            assert!(p_t < last_t, "p_T' not decreasing at i={i} q={q}");
            last_p = p_p;
            last_t = p_t;
            guess = (p_p, p_t);
        }
    }
}

/// With no leakage (K_0 = 0) and i > 0 only orifices 1 and 3 conduct: the port equations are
/// the paper's series orifices, p_P = p_1 + C_R1·Q_11·|Q_11|, p_T' = p_2 − C_R3·Q_12·|Q_12|,
/// C_R = (K_1 i + K_0)^−2 (eq. 17e, f), exactly when dp_reg → 0.
#[test]
fn no_leak_limit_is_the_paper_series_orifice() {
    let p = params();
    let k_1 = p.k_1();
    let r_tiny = 1e-6;
    for i in [1e-4, 3e-3, p.actuator.i_N] {
        let k = Conductances::new(k_1, 0.0, p.actuator.i_N, i);
        assert_eq!((k.k_pb, k.k_at), (0.0, 0.0));
        let c_r = (k_1 * i).powi(-2);
        for q in [
            -p.actuator.Q_N,
            -1e-5,
            2e-6,
            1e-4,
            p.actuator.Q_N,
            10.0 * p.actuator.Q_N,
        ] {
            let (p_1, p_2) = (47e5, 62e5);
            let p_p = supply_port_pressure(q, p_1, p_2, k.k_pa, k.k_pb, r_tiny, 0.0);
            let expect = p_1 + c_r * q * q.abs();
            assert!(
                (p_p - expect).abs() <= 1e-9 * expect.abs(),
                "i={i} q={q}: {p_p} vs {expect}"
            );
            let p_t = return_port_pressure(q, p_1, p_2, k.k_at, k.k_bt, r_tiny, 0.0);
            let expect = p_2 - c_r * q * q.abs();
            assert!(
                (p_t - expect).abs() <= 1e-9 * expect.abs(),
                "i={i} q={q}: {p_t} vs {expect}"
            );
            // With the regularisation: the exact inverse of s, Δp⁴ = w⁴(Δp² + r²).
            let w = q / k.k_pa;
            let dp = w.signum() * (0.5 * w * w * (w * w + (w.powi(4) + 4.0 * R * R).sqrt())).sqrt();
            let p_p = supply_port_pressure(q, p_1, p_2, k.k_pa, k.k_pb, R, 0.0);
            assert!(
                (p_p - (p_1 + dp)).abs() <= 1e-12 * (p_1 + dp.abs()),
                "regularised i={i} q={q}"
            );
        }
        // Conductances passed as K_1 i + K_0 with the leak path absent (k_PB = 0).
        let k_0 = 1e-9;
        let c_r = (k_1 * i + k_0).powi(-2);
        let q = 2e-4;
        let p_p = supply_port_pressure(q, 40e5, 60e5, k_1 * i + k_0, 0.0, r_tiny, 40e5);
        assert!((p_p - (40e5 + c_r * q * q)).abs() <= 1e-9 * p_p);
    }
}

/// i < 0 opens P→B and A→T: the no-leak limit is p_P = p_2 + C·Q|Q|, p_T' = p_1 − C·Q|Q|.
#[test]
fn no_leak_negative_current() {
    let p = params();
    let k_1 = p.k_1();
    for i in [-p.actuator.i_N, -2e-3] {
        let k = Conductances::new(k_1, 0.0, p.actuator.i_N, i);
        let c_r = (k_1 * i.abs()).powi(-2);
        for q in [-3e-4, 1e-4, 6e-3] {
            let (p_1, p_2) = (70e5, 30e5);
            let p_p = supply_port_pressure(q, p_1, p_2, k.k_pa, k.k_pb, 1e-6, p_2);
            assert!((p_p - (p_2 + c_r * q * q.abs())).abs() <= 1e-9 * p_p.abs());
            let p_t = return_port_pressure(q, p_1, p_2, k.k_at, k.k_bt, 1e-6, p_1);
            assert!((p_t - (p_1 - c_r * q * q.abs())).abs() <= 1e-9 * p_t.abs());
        }
    }
}

#[test]
fn tiny_and_zero_conductances() {
    // k_PB tiny or exactly 0 with k_PA > 0.
    for k_b in [0.0, 1e-300, 1e-25, 1e-15] {
        let p_p = supply_port_pressure(1e-4, 40e5, 60e5, 3e-7, k_b, R, 0.0);
        let (res, tol) = supply_check(1e-4, 40e5, 60e5, 3e-7, k_b, R, p_p);
        assert!(res.abs() <= tol, "k_b = {k_b}");
        let p_p = supply_port_pressure(1e-4, 40e5, 60e5, k_b, 3e-7, R, 0.0);
        let (res, tol) = supply_check(1e-4, 40e5, 60e5, k_b, 3e-7, R, p_p);
        assert!(res.abs() <= tol, "k_a = {k_b}");
    }
    // Only a tiny conductance: a huge but finite pressure drop, still conserving flow.
    let p_p = supply_port_pressure(1e-4, 40e5, 60e5, 1e-12, 1e-12, R, 0.0);
    assert!(p_p.is_finite() && p_p > 1e15);
    let (res, tol) = supply_check(1e-4, 40e5, 60e5, 1e-12, 1e-12, R, p_p);
    assert!(res.abs() <= tol);
    // Both zero: no root for Q ≠ 0; the guess is held, or the mean of p_1, p_2 without one.
    assert_eq!(
        supply_port_pressure(1e-4, 40e5, 60e5, 0.0, 0.0, R, 77e5),
        77e5
    );
    assert_eq!(
        supply_port_pressure(1e-4, 40e5, 60e5, 0.0, 0.0, R, f64::NAN),
        50e5
    );
    assert_eq!(
        return_port_pressure(-1e-4, 40e5, 60e5, 0.0, 0.0, R, 2e5),
        2e5
    );
    assert_eq!(
        return_port_pressure(0.0, 40e5, 60e5, 0.0, 0.0, R, f64::INFINITY),
        50e5
    );
    // Negative conductances are treated as 0, never NaN.
    let p_p = supply_port_pressure(1e-4, 40e5, 60e5, -1e-7, 3e-7, R, 0.0);
    assert!((p_p - supply_port_pressure(1e-4, 40e5, 60e5, 0.0, 3e-7, R, 0.0)).abs() < 1e-6);
}

#[test]
fn near_zero_pressure_drop() {
    let (k_a, k_b) = (2e-7, 5e-8);
    // Equal chamber pressures: p_P = p + s⁻¹(Q/(k_a + k_b)) exactly; zero flow gives p.
    let p = 55e5;
    assert_eq!(supply_port_pressure(0.0, p, p, k_a, k_b, R, 0.0), p);
    assert_eq!(return_port_pressure(0.0, p, p, k_a, k_b, R, 1.0), p);
    for q in [1e-13, -1e-11, 1e-9, 3e-6] {
        let p_p = supply_port_pressure(q, p, p, k_a, k_b, R, p);
        // Linearised near Δp = 0: Q ≈ (k_a + k_b)·Δp/√r.
        let w = q / (k_a + k_b);
        let dp = p_p - p;
        assert!((s_ref(dp, R) - w).abs() <= 1e-9 * w.abs() + 8.0 * f64::EPSILON * p / R.sqrt());
        if q.abs() < 1e-9 {
            assert!((dp - w * R.sqrt()).abs() <= 1e-4 * (w * R.sqrt()).abs() + 1e-8);
        }
    }
    // Near-equal chamber pressures and zero flow: the root lies between them.
    let p_p = supply_port_pressure(0.0, p, p + 10.0, k_a, k_b, R, 0.0);
    assert!(p_p >= p && p_p <= p + 10.0);
    // Here k_a s(x−p) = −k_b s(x−p−10) and s is linear to 1e-12 over 10 Pa: x = p + 10·k_b/(k_a+k_b).
    assert!((p_p - (p + 10.0 * k_b / (k_a + k_b))).abs() < 1e-6);
}

#[test]
fn extreme_currents_and_flows() {
    let p = params();
    for i in [-p.actuator.i_N, p.actuator.i_N, 10.0, -10.0] {
        let k = Conductances::new(p.k_1(), p.actuator.K_0, p.actuator.i_N, i);
        for q in [-10.0 * p.actuator.Q_N, 10.0 * p.actuator.Q_N] {
            for (p_1, p_2) in [(1e5, 110e5), (110e5, 1e5)] {
                let p_p = supply_port_pressure(q, p_1, p_2, k.k_pa, k.k_pb, R, 0.0);
                let p_t = return_port_pressure(q, p_1, p_2, k.k_at, k.k_bt, R, 0.0);
                assert!(p_p.is_finite() && p_t.is_finite());
                let (res, tol) = supply_check(q, p_1, p_2, k.k_pa, k.k_pb, R, p_p);
                assert!(res.abs() <= tol);
                let (res, tol) = return_check(q, p_1, p_2, k.k_at, k.k_bt, R, p_t);
                assert!(res.abs() <= tol);
                // 10× rated flow through the open land (rated at dp_N per land): about 100·dp_N.
                let dp_open = if i > 0.0 { p_p - p_1 } else { p_p - p_2 };
                assert!(
                    dp_open.abs() > 50.0 * p.actuator.dp_N
                        && dp_open.abs() < 101.0 * p.actuator.dp_N,
                    "{dp_open}"
                );
            }
        }
    }
}

#[test]
fn rated_point_of_the_data_sheet() {
    // At i = i_N without leakage the rated flow passes one land at dp_N.
    let p = params();
    let k = Conductances::new(p.k_1(), 0.0, p.actuator.i_N, p.actuator.i_N);
    let p_p = supply_port_pressure(p.actuator.Q_N, 40e5, 60e5, k.k_pa, k.k_pb, 1e-3, 0.0);
    assert!((p_p - 40e5 - p.actuator.dp_N).abs() < 1e-6 * p.actuator.dp_N);
}

/// The sensitivities returned with a root are the implicit derivatives (checked by central
/// differences of the round-off solver), and a loose tolerance stays within its bound.
#[test]
fn port_solve_sensitivities_and_tolerance() {
    let p = params();
    let k_1 = p.actuator.Q_N / (p.actuator.i_N * p.actuator.dp_N.sqrt());
    let cases = [
        (4e-3, 2.5e-4, 60e5, 30e5),
        (-4e-3, -1e-4, 30e5, 70e5),
        (0.0, 1e-7, 50e5, 50.001e5),
        (15e-3, 6e-4, 20e5, 80e5),
    ];
    for (i, q, p_1, p_2) in cases {
        let k = Conductances::new(k_1, p.actuator.K_0, p.actuator.i_N, i);
        let sup = |q: f64, p_1: f64, p_2: f64| {
            supply_port_pressure(q, p_1, p_2, k.k_pa, k.k_pb, R, f64::NAN)
        };
        let ret = |q: f64, p_1: f64, p_2: f64| {
            return_port_pressure(q, p_1, p_2, k.k_at, k.k_bt, R, f64::NAN)
        };
        let (a, _) =
            supply_port_solve(q, p_1, p_2, k.k_pa, k.k_pb, R, f64::NAN, 4.0 * f64::EPSILON);
        let (b, _) =
            return_port_solve(q, p_1, p_2, k.k_at, k.k_bt, R, f64::NAN, 4.0 * f64::EPSILON);
        assert_eq!(a.p, sup(q, p_1, p_2));
        assert_eq!(b.p, ret(q, p_1, p_2));
        let (hq, hp) = (1e-6 * q.abs().max(1e-8), 1.0);
        for (solve, grad, name) in [
            (&sup as &dyn Fn(f64, f64, f64) -> f64, a.grad, "p_P"),
            (&ret, b.grad, "p_T'"),
        ] {
            let fd = [
                (solve(q + hq, p_1, p_2) - solve(q - hq, p_1, p_2)) / (2.0 * hq),
                (solve(q, p_1 + hp, p_2) - solve(q, p_1 - hp, p_2)) / (2.0 * hp),
                (solve(q, p_1, p_2 + hp) - solve(q, p_1, p_2 - hp)) / (2.0 * hp),
            ];
            for c in 0..3 {
                // ∂p/∂p_j is dimensionless and lies in [0, 1]: judge it against 1e-6 at least.
                let floor = if c == 0 { 0.0 } else { 1e-6 };
                let scale = fd[c].abs().max(grad[c].abs()).max(floor);
                assert!(
                    (grad[c] - fd[c]).abs() <= 1e-5 * scale,
                    "{name} at i = {i}: ∂/∂[{c}] {:e} vs {:e}",
                    grad[c],
                    fd[c]
                );
            }
        }
        // Warm-started 100 Pa off, a loose tolerance keeps its bound.
        for rel in [1e-12, 1e-9] {
            let (loose, _) = supply_port_solve(q, p_1, p_2, k.k_pa, k.k_pb, R, a.p + 100.0, rel);
            let bound = rel * a.p.abs().max(p_1.abs()).max(p_2.abs()).max(R);
            assert!(
                (loose.p - a.p).abs() <= bound,
                "rel {rel}: {} vs {}",
                loose.p,
                a.p
            );
        }
        // The quadratic model: a move of 1 % in Q and of 1 % of the pressure drop in p_1, p_2
        // is predicted far better than by its linear part alone.
        let dp = 0.01 * (a.p - p_1).abs().max((a.p - p_2).abs()).max(R);
        let (q2, p_12, p_22) = (q * 1.01, p_1 + dp, p_2 - dp);
        let exact = sup(q2, p_12, p_22);
        let predicted = a.predict(q2, p_12, p_22);
        let linear = servo_physics::actuator::valve::PortModel {
            curv: [0.0; 2],
            ..a
        }
        .predict(q2, p_12, p_22);
        let (e2, e1) = ((predicted - exact).abs(), (linear - exact).abs());
        assert!(
            e2 <= 0.1 * e1 || e2 < 1e-3,
            "i = {i}: second order off by {e2} Pa, first order by {e1} Pa"
        );
    }
}

/// Any warm start gives the root: near ones through the free Newton steps, far or wrong-side
/// ones (where plain Newton overshoots) through the bracket that takes over.
#[test]
fn every_warm_start_reaches_the_root() {
    let p = params();
    let k_1 = p.actuator.Q_N / (p.actuator.i_N * p.actuator.dp_N.sqrt());
    for (i, q, p_1, p_2) in [
        (4e-3, 2.5e-4, 60e5, 30e5),
        (-4e-3, -1e-4, 30e5, 70e5),
        (0.0, 1e-7, 50e5, 50.001e5),
        (15e-3, -6e-4, 20e5, 80e5),
    ] {
        let k = Conductances::new(k_1, p.actuator.K_0, p.actuator.i_N, i);
        let exact = supply_port_pressure(q, p_1, p_2, k.k_pa, k.k_pb, R, f64::NAN);
        let exact_r = return_port_pressure(q, p_1, p_2, k.k_at, k.k_bt, R, f64::NAN);
        for offset in [0.0, 1e-3, -1.0, 1e2, -1e4, 1e6, -3e7, 1e9, f64::INFINITY] {
            let got = supply_port_pressure(q, p_1, p_2, k.k_pa, k.k_pb, R, exact + offset);
            let got_r = return_port_pressure(q, p_1, p_2, k.k_at, k.k_bt, R, exact_r + offset);
            let bound = 16.0 * f64::EPSILON * exact.abs().max(p_1.abs()).max(p_2.abs());
            assert!(
                (got - exact).abs() <= bound,
                "p_P, i = {i}, guess {offset:e} off: {got} vs {exact}"
            );
            assert!(
                (got_r - exact_r).abs() <= bound,
                "p_T', i = {i}, guess {offset:e} off: {got_r} vs {exact_r}"
            );
        }
    }
}

/// A non-finite chamber pressure or flow gives no root: the solvers return the (finite) warm
/// start, as documented for degenerate equations, never a non-finite pressure.
#[test]
fn non_finite_arguments_return_the_warm_start() {
    let (k, guess) = (1e-9, 50e5);
    for (q, p_1, p_2) in [
        (1e-4, f64::INFINITY, 1e6),
        (1e-4, 1e6, f64::NEG_INFINITY),
        (f64::INFINITY, 1e6, 2e6),
        (f64::NAN, 1e6, 2e6),
    ] {
        assert_eq!(
            supply_port_pressure(q, p_1, p_2, k, k, R, guess),
            guess,
            "p_P at {q} {p_1} {p_2}"
        );
        assert_eq!(
            return_port_pressure(q, p_1, p_2, k, k, R, guess),
            guess,
            "p_T' at {q} {p_1} {p_2}"
        );
    }
}

#[test]
fn a_leakage_below_the_floor_is_none() {
    use servo_physics::actuator::{Actuator, LEAK_FLOOR};
    let p = params().actuator;
    let rated = p.k_1() * p.i_N;
    for (k_0, want) in [
        (1e-9, 1e-9),
        (2.0 * LEAK_FLOOR * rated, 2.0 * LEAK_FLOOR * rated),
        (0.5 * LEAK_FLOOR * rated, 0.0),
        (1e-300, 0.0),
        (5e-324, 0.0),
        (0.0, 0.0),
    ] {
        let a = Actuator::new(servo_physics::ActuatorParams { K_0: k_0, ..p });
        assert_eq!(a.k_0, want, "K_0 = {k_0:e}");
        let k = a.conductances(0.0);
        assert_eq!([k.k_pa, k.k_pb, k.k_at, k.k_bt], [want; 4], "K_0 = {k_0:e}");
    }
}
