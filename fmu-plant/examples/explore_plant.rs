//! Where the plant's time goes, and what would cut it (figures, not a test).
//!
//! `cargo run --release -p hydraulic-servo --example explore_plant`
//!
//! Mirrors the FMU's step (same `Plant`, `Rosenbrock`, warm starts) over 1 s of the test
//! profile (ZOH, 1 ms), and varies one thing at a time:
//! * the Jacobian: forward differences (the FMU today, 8 RHS per step) against a prototype
//!   "hybrid" analytic Jacobian through `System::jacobian` (7 columns analytic, the port
//!   pressures differentiated implicitly; the x_p column — C_1, C_2, mechanism, stops — by one
//!   forward difference), checked against the difference quotients first;
//! * the absolute-tolerance scales `atol_i = rtol·scale_i` (the FMU's `SCALES`);
//! * the relative tolerance.
//!
//! Each variant prints wall time, work, and the max deviation of x_p, p_1, p_2 at the
//! communication points from a reference run at rtol 1e-10 (spec bounds: 1 µm, 1000 Pa).

// A measurement program: any failure should stop it loudly.
#![allow(clippy::expect_used, clippy::unwrap_used)]

use hydraulic_servo::tolerances;
use nalgebra::SMatrix;
use ode::{Rosenbrock, Stats, System, Tolerances};
use servo_physics::friction::friction_force;
use servo_physics::plant::{Plant, PortPressures, State, N_STATES, P_1, P_2, X_P};
use servo_physics::valve::{s_ds, supply_port_pressure};
use servo_physics::PlantParams;
use std::time::Instant;

const H: f64 = 1e-3;
const N: usize = 1000;
const HOLD: f64 = f64::NAN;
const PROFILE_MA: &[(f64, f64)] = &[
    (0.000, HOLD),
    (0.080, HOLD),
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
    (0.900, HOLD),
    (1.000, HOLD),
];

fn interp(i_hold: f64, t: f64) -> f64 {
    let val = |v: f64| if v.is_nan() { i_hold } else { v * 1e-3 };
    for w in PROFILE_MA.windows(2) {
        let ((ta, va), (tb, vb)) = (w[0], w[1]);
        if t <= tb {
            let (a, b) = (val(va), val(vb));
            return if t <= ta { a } else { a + (b - a) * (t - ta) / (tb - ta) };
        }
    }
    val(PROFILE_MA[PROFILE_MA.len() - 1].1)
}

#[derive(Clone, Copy, PartialEq)]
enum Jac {
    Fd,
    Hybrid,
}

struct Mirror<'a> {
    plant: &'a Plant,
    ports: PortPressures,
    i_v: f64,
    jac: Jac,
}

impl System<N_STATES> for Mirror<'_> {
    fn rhs(&mut self, _t: f64, x: &State) -> State {
        self.plant.derivatives(x, self.i_v, &mut self.ports)
    }

    fn jacobian(&mut self, _t: f64, x: &State, j: &mut SMatrix<f64, N_STATES, N_STATES>) -> bool {
        if self.jac == Jac::Fd {
            return false;
        }
        hybrid_jacobian(self.plant, x, self.i_v, &mut self.ports, j);
        true
    }

    fn autonomous(&self) -> bool {
        true
    }
}

/// ∂f/∂x of `Plant::derivatives`: columns p_1, p_2, p_C11, p_C12, Q_11, Q_12, v_p analytic
/// (implicit differentiation of the two port equations), column x_p by a forward difference.
/// Costs 2 RHS evaluations (one to pin the port pressures at x, one for x_p).
fn hybrid_jacobian(plant: &Plant, x: &State, i_v: f64, ports: &mut PortPressures, j: &mut SMatrix<f64, 8, 8>) {
    let p = &plant.params;
    let r = p.dp_reg;
    // Both evaluations start from the same warm start: the port pressures do not depend on
    // x_p, so the two port solves take identical paths and their round-off cancels in the
    // x_p difference quotient below.
    let start = *ports;
    let f = plant.derivatives(x, i_v, ports);
    let k = plant.conductances(i_v);
    let (p_1, p_2, v_p, x_p) = (x[P_1], x[P_2], x[6], x[X_P]);
    let (pp, pt) = (ports.p_p, ports.p_r);
    let a1 = k.k_pa * s_ds(pp - p_1, r).1; // ∂q_PA/∂p_P
    let a2 = k.k_pb * s_ds(pp - p_2, r).1;
    let b1 = k.k_at * s_ds(p_1 - pt, r).1; // ∂q_AT/∂p_1
    let b2 = k.k_bt * s_ds(p_2 - pt, r).1;
    let d_p = a1 + a2;
    let d_t = b1 + b2;
    let (c_1, c_2) = plant.chamber_capacitances(x_p);
    let mt = plant.mech.mass_terms(x_p);
    let m = mt.m;
    j.fill(0.0);

    // Port sensitivities: p_P(Q_11, p_1, p_2), p_T'(Q_12, p_1, p_2).
    let pp_p1 = a1 / d_p;
    let pp_p2 = a2 / d_p;
    let pp_q11 = 1.0 / d_p;
    let pt_p1 = b1 / d_t;
    let pt_p2 = b2 / d_t;
    let pt_q12 = -1.0 / d_t;

    // Chamber flows q_PA − q_AT − leak and q_PB − q_BT + leak, per column.
    // Column p_1.
    let dq1 = a1 * (pp_p1 - 1.0) - b1 * (1.0 - pt_p1) - p.C_pin;
    let dq2 = a2 * pp_p1 - b2 * (-pt_p1) + p.C_pin;
    j[(0, 0)] = dq1 / c_1;
    j[(1, 0)] = dq2 / c_2;
    j[(4, 0)] = -pp_p1 / p.I_11;
    j[(5, 0)] = pt_p1 / p.I_12;
    j[(6, 0)] = p.A_1 / m;
    // Column p_2.
    let dq1 = a1 * pp_p2 - b1 * (-pt_p2) + p.C_pin;
    let dq2 = a2 * (pp_p2 - 1.0) - b2 * (1.0 - pt_p2) - p.C_pin;
    j[(0, 1)] = dq1 / c_1;
    j[(1, 1)] = dq2 / c_2;
    j[(4, 1)] = -pp_p2 / p.I_11;
    j[(5, 1)] = pt_p2 / p.I_12;
    j[(6, 1)] = -p.A_2 / m;
    // Column p_C11.
    j[(2, 2)] = -1.0 / (p.R_11 * p.C_11);
    j[(4, 2)] = 1.0 / p.I_11;
    // Column p_C12.
    j[(3, 3)] = -1.0 / (p.R_12 * p.C_12);
    j[(5, 3)] = -1.0 / p.I_12;
    // Column Q_11.
    j[(0, 4)] = a1 * pp_q11 / c_1;
    j[(1, 4)] = a2 * pp_q11 / c_2;
    j[(2, 4)] = -1.0 / p.C_11;
    j[(4, 4)] = -pp_q11 / p.I_11;
    // Column Q_12.
    j[(0, 5)] = b1 * pt_q12 / c_1;
    j[(1, 5)] = b2 * pt_q12 / c_2;
    j[(3, 5)] = 1.0 / p.C_12;
    j[(5, 5)] = pt_q12 / p.I_12;
    // Column v_p.
    let rv = v_p / p.v_s;
    let e = (-rv * rv).exp();
    let stribeck = (p.F_s - p.F_c) * e + p.F_c;
    let th = (v_p / p.v_th).tanh();
    let dfr = (p.F_s - p.F_c) * e * (-2.0 * v_p / (p.v_s * p.v_s)) * th
        + stribeck * (1.0 - th * th) / p.v_th
        + p.sigma
        + p.b_pin * mt.dphi * mt.dphi;
    let stop_active = if x_p < 0.0 {
        p.k_stop * (-x_p) - p.c_stop * v_p > 0.0
    } else if x_p > p.stroke {
        p.k_stop * (x_p - p.stroke) + p.c_stop * v_p > 0.0
    } else {
        false
    };
    let dstop = if stop_active { -p.c_stop } else { 0.0 };
    j[(0, 6)] = -p.A_1 / c_1;
    j[(1, 6)] = p.A_2 / c_2;
    j[(6, 6)] = (-2.0 * mt.v_coeff * v_p - dfr + dstop) / m;
    j[(7, 6)] = 1.0;
    // Column x_p: one forward difference, √ε·max(|x_p|, 0.1 m).
    let dx = 1.490_116_119_384_765_6e-8 * x_p.abs().max(0.1);
    let mut xp = *x;
    xp[X_P] = x_p + dx;
    let d = xp[X_P] - x_p;
    let mut pw = start;
    let fp = plant.derivatives(&xp, i_v, &mut pw);
    j.set_column(7, &((fp - f) / d));
    let _ = friction_force; // (the friction law differentiated above)
}

struct Result {
    x_p: Vec<f64>,
    p_1: Vec<f64>,
    p_2: Vec<f64>,
    stats: Stats,
    wall: f64,
}

fn run(tol: Tolerances<N_STATES>, jac: Jac, u: &[f64], reps: usize) -> Result {
    let plant = Plant::new(PlantParams::default());
    let eq = plant.equilibrium(0.10).expect("equilibrium");
    let mut best = f64::INFINITY;
    let mut out = None;
    for _ in 0..reps {
        let t0 = Instant::now();
        let mut solver = Rosenbrock::new(tol);
        let (mut x, mut ports) = (eq.state, eq.ports);
        let (mut x_p, mut p_1, mut p_2) = (vec![x[X_P]], vec![x[P_1]], vec![x[P_2]]);
        for (k, &i) in u.iter().enumerate() {
            let mut t = k as f64 * H;
            let mut sys = Mirror { plant: &plant, ports, i_v: i, jac };
            solver.advance(&mut sys, &mut t, &mut x, k as f64 * H + H).expect("advance");
            ports = sys.ports;
            x_p.push(x[X_P]);
            p_1.push(x[P_1]);
            p_2.push(x[P_2]);
        }
        best = best.min(t0.elapsed().as_secs_f64());
        out = Some(Result { x_p, p_1, p_2, stats: solver.stats(), wall: 0.0 });
    }
    let mut r = out.expect("reps > 0");
    r.wall = best;
    r
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

fn scaled(rtol: f64, scales: [f64; 8]) -> Tolerances<N_STATES> {
    Tolerances::new(rtol, State::from_fn(|i, _| rtol * scales[i]))
}

fn main() {
    let plant = Plant::new(PlantParams::default());
    let eq = plant.equilibrium(0.10).expect("equilibrium");
    let u: Vec<f64> = (0..N).map(|k| interp(eq.i_hold, k as f64 * H)).collect();

    // 1. The prototype Jacobian against central differences along the run.
    let mut worst = 0.0f64;
    {
        let mut solver = Rosenbrock::new(tolerances(1e-6));
        let (mut x, mut ports) = (eq.state, eq.ports);
        for (k, &i) in u.iter().enumerate() {
            let mut t = k as f64 * H;
            let mut sys = Mirror { plant: &plant, ports, i_v: i, jac: Jac::Fd };
            solver.advance(&mut sys, &mut t, &mut x, k as f64 * H + H).expect("advance");
            ports = sys.ports;
            if k % 50 == 25 {
                let mut ja = SMatrix::<f64, 8, 8>::zeros();
                let mut pw = ports;
                hybrid_jacobian(&plant, &x, i, &mut pw, &mut ja);
                for c in 0..8 {
                    let dx = 1e-6 * x[c].abs().max([1e5, 1e5, 1e5, 1e5, 1e-4, 1e-4, 1e-2, 1e-1][c]);
                    let (mut xp, mut xm) = (x, x);
                    xp[c] += dx;
                    xm[c] -= dx;
                    let (mut w1, mut w2) = (ports, ports);
                    let col = (plant.derivatives(&xp, i, &mut w1) - plant.derivatives(&xm, i, &mut w2)) / (2.0 * dx);
                    for rr in 0..8 {
                        let scale = col.abs().max().max(ja.column(c).abs().max()).max(1e-300);
                        let rel = (ja[(rr, c)] - col[rr]).abs() / scale;
                        if rel > 1e-4 {
                            println!("  t = {:.3} s, row {rr}, column {c}: analytic {:e}, central difference {:e}", t, ja[(rr, c)], col[rr]);
                        }
                        worst = worst.max(rel);
                    }
                }
            }
        }
    }
    println!("hybrid Jacobian vs central differences (20 points of the run): max relative deviation {worst:.2e} (per column)");

    // 2. Cost of one port-pressure solve by warm-start quality (mid-stroke, +4 mA, moving).
    {
        let k = plant.conductances(4e-3);
        let (p_1, p_2, q) = (60e5, 30e5, 2.5e-4);
        let r = plant.params.dp_reg;
        let root = supply_port_pressure(q, p_1, p_2, k.k_pa, k.k_pb, r, f64::NAN);
        let n = 1_000_000;
        let mut line = String::from("port solve (p_P) by warm start:");
        for (name, off) in [("exact", 0.0), ("+1 Pa", 1.0), ("+1 kPa", 1e3), ("+1 bar", 1e5), ("cold", f64::NAN)] {
            let t0 = Instant::now();
            let mut acc = 0.0;
            for j in 0..n {
                let g = root + off + 1e-9 * (j % 3) as f64;
                acc += supply_port_pressure(std::hint::black_box(q), p_1, p_2, k.k_pa, k.k_pb, r, std::hint::black_box(g));
            }
            std::hint::black_box(acc);
            line += &format!("  {name} {:.1} ns", t0.elapsed().as_secs_f64() / n as f64 * 1e9);
        }
        println!("{line}");
        let mut ports = eq.ports;
        let mut x = eq.state;
        let t0 = Instant::now();
        for j in 0..n {
            x[X_P] = 0.1 + 1e-12 * (j % 3) as f64;
            std::hint::black_box(plant.mech.mass_terms(std::hint::black_box(x[X_P])));
        }
        let mech = t0.elapsed().as_secs_f64() / n as f64 * 1e9;
        let t0 = Instant::now();
        for j in 0..n {
            x[X_P] = 0.1 + 1e-12 * (j % 3) as f64;
            std::hint::black_box(plant.derivatives(std::hint::black_box(&x), 2e-3, &mut ports));
        }
        let rhs = t0.elapsed().as_secs_f64() / n as f64 * 1e9;
        let mut j = SMatrix::<f64, 8, 8>::zeros();
        let t0 = Instant::now();
        for jj in 0..n {
            x[X_P] = 0.1 + 1e-12 * (jj % 3) as f64;
            hybrid_jacobian(&plant, std::hint::black_box(&x), 2e-3, &mut ports, &mut j);
            std::hint::black_box(&j);
        }
        let jac = t0.elapsed().as_secs_f64() / n as f64 * 1e9;
        println!("mechanism mass_terms {mech:.1} ns; RHS (warm ports) {rhs:.1} ns; hybrid Jacobian {jac:.1} ns");
    }

    // 3. Work per 1 ms call: how many calls have a rejected step, and where the steps go.
    {
        let mut solver = Rosenbrock::new(tolerances(1e-6));
        let (mut x, mut ports) = (eq.state, eq.ports);
        let (mut with_reject, mut steady_calls, mut steady_steps, mut ramp_calls, mut ramp_steps) = (0, 0, 0, 0, 0);
        let mut hist = [0usize; 12];
        for (k, &i) in u.iter().enumerate() {
            let before = solver.stats();
            let mut t = k as f64 * H;
            let mut sys = Mirror { plant: &plant, ports, i_v: i, jac: Jac::Fd };
            solver.advance(&mut sys, &mut t, &mut x, k as f64 * H + H).expect("advance");
            ports = sys.ports;
            let after = solver.stats();
            let (steps, rej) = ((after.steps - before.steps) as usize, after.rejected - before.rejected);
            hist[steps.min(11)] += 1;
            if rej > 0 {
                with_reject += 1;
            }
            let changed = k > 0 && u[k] != u[k - 1];
            if changed {
                ramp_calls += 1;
                ramp_steps += steps;
            } else {
                steady_calls += 1;
                steady_steps += steps;
            }
        }
        println!(
            "per 1 ms call: {with_reject} of {N} calls reject a step; input changed at the call: {ramp_calls} calls, {:.2} steps each; \
             input unchanged: {steady_calls} calls, {:.2} steps each",
            ramp_steps as f64 / ramp_calls.max(1) as f64,
            steady_steps as f64 / steady_calls.max(1) as f64
        );
        println!("  accepted steps per call (histogram 0..=10, 11+): {hist:?}");
    }

    // 4. The same profile as a ramp through fmi2SetRealInputDerivatives (no jumps at the
    //    communication points): what the ZOH jumps cost.
    {
        struct Ramp<'a> {
            plant: &'a Plant,
            ports: PortPressures,
            i_0: f64,
            slope: f64,
            t_0: f64,
        }
        impl System<N_STATES> for Ramp<'_> {
            fn rhs(&mut self, t: f64, x: &State) -> State {
                self.plant.derivatives(x, self.i_0 + self.slope * (t - self.t_0), &mut self.ports)
            }
            fn autonomous(&self) -> bool {
                self.slope == 0.0
            }
        }
        let mut best = f64::INFINITY;
        let mut stats = Stats::default();
        for _ in 0..10 {
            let t0 = Instant::now();
            let mut solver = Rosenbrock::new(tolerances(1e-6));
            let (mut x, mut ports) = (eq.state, eq.ports);
            for k in 0..N {
                let t_k = k as f64 * H;
                let (i_0, i_1) = (interp(eq.i_hold, t_k), interp(eq.i_hold, t_k + H));
                let mut sys = Ramp { plant: &plant, ports, i_0, slope: (i_1 - i_0) / H, t_0: t_k };
                let mut t = t_k;
                solver.advance(&mut sys, &mut t, &mut x, t_k + H).expect("advance");
                ports = sys.ports;
            }
            best = best.min(t0.elapsed().as_secs_f64());
            stats = solver.stats();
        }
        println!(
            "same profile with input derivatives (no jumps): {:.3} ms, steps {} rej {} rhs {} jac {} lu {}",
            best * 1e3,
            stats.steps,
            stats.rejected,
            stats.rhs_evals,
            stats.jacobians,
            stats.lu
        );
    }

    let defaults = [1e5, 1e5, 1e5, 1e5, 1e-4, 1e-4, 1e-2, 1e-1];
    let reference = run(scaled(1e-10, defaults), Jac::Fd, &u, 1);
    let report = |name: &str, r: &Result| {
        println!(
            "{name:<44} {:>7.3} ms  steps {:>5} rej {:>4} rhs {:>6} jac {:>5} lu {:>5}  Δx_p {:.1e} m  Δp_1 {:.1e} Pa  Δp_2 {:.1e} Pa",
            r.wall * 1e3,
            r.stats.steps,
            r.stats.rejected,
            r.stats.rhs_evals,
            r.stats.jacobians,
            r.stats.lu,
            max_diff(&r.x_p, &reference.x_p),
            max_diff(&r.p_1, &reference.p_1),
            max_diff(&r.p_2, &reference.p_2)
        );
    };
    println!("variant (1 s of the profile, 1 ms ZOH)       wall (min of 10)  work  max deviation from rtol 1e-10");
    let variants = [
        ("FMU today: rtol 1e-6, FD Jacobian", scaled(1e-6, defaults), Jac::Fd),
        ("rtol 1e-6, hybrid analytic Jacobian", scaled(1e-6, defaults), Jac::Hybrid),
        ("rtol 1e-6, FD, pressure scale 1e6 Pa", scaled(1e-6, [1e6, 1e6, 1e6, 1e6, 1e-4, 1e-4, 1e-2, 1e-1]), Jac::Fd),
        ("rtol 1e-6, FD, pressures 1e6, flows 1e-3", scaled(1e-6, [1e6, 1e6, 1e6, 1e6, 1e-3, 1e-3, 1e-2, 1e-1]), Jac::Fd),
        ("rtol 1e-6, FD, hose states ×10 only", scaled(1e-6, [1e5, 1e5, 1e6, 1e6, 1e-3, 1e-3, 1e-2, 1e-1]), Jac::Fd),
        ("rtol 1e-6, FD, v_p 1e-1, x_p 1", scaled(1e-6, [1e5, 1e5, 1e5, 1e5, 1e-4, 1e-4, 1e-1, 1.0]), Jac::Fd),
        ("rtol 3e-6, FD (default scales)", scaled(3e-6, defaults), Jac::Fd),
        ("rtol 1e-5, FD (default scales)", scaled(1e-5, defaults), Jac::Fd),
        ("rtol 1e-5, hybrid", scaled(1e-5, defaults), Jac::Hybrid),
        ("rtol 1e-6, hybrid, pressures 1e6, flows 1e-3", scaled(1e-6, [1e6, 1e6, 1e6, 1e6, 1e-3, 1e-3, 1e-2, 1e-1]), Jac::Hybrid),
        ("rtol 1e-8, FD", scaled(1e-8, defaults), Jac::Fd),
        ("rtol 1e-8, hybrid", scaled(1e-8, defaults), Jac::Hybrid),
    ];
    // Interleaved rounds, min per variant (the machine is shared).
    let mut results: Vec<Option<Result>> = variants.iter().map(|_| None).collect();
    for _ in 0..10 {
        for (slot, (_, tol, jac)) in results.iter_mut().zip(&variants) {
            let r = run(*tol, *jac, &u, 1);
            match slot {
                Some(best) if best.wall <= r.wall => {}
                _ => *slot = Some(r),
            }
        }
    }
    for ((name, _, _), r) in variants.iter().zip(&results) {
        if let Some(r) = r {
            report(name, r);
        }
    }
}
