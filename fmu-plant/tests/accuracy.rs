//! Accuracy of the plant FMU's own integrator (`plant.md` "Accuracy"), driven through
//! `Instance<HydraulicServo>` exactly as an FMI master would (set i_v, doStep, get outputs).
//!
//! References are independent runs of the same FMU: a run at tolerance 1e-10 (the spec's
//! reference), runs with other communication steps, a fine zero-order hold of a ramp. The
//! comparison against the independent scipy model lives in
//! `python/tests/test_plant_vs_reference.py`.
//!
//! Run with `cargo test --release -p hydraulic-servo --test accuracy -- --nocapture` to see
//! the measured maxima.

use fmi_export::ffi::{fmi2LastSuccessfulTime, fmi2Status};
use fmi_export::instance::Instance;
use hydraulic_servo::variables::V;
use hydraulic_servo::HydraulicServo;

/// Spec bounds at the default tolerance 1e-6 (plant.md "Accuracy").
const X_TOL: f64 = 1e-6; // m
const P_TOL: f64 = 1e3; // Pa = 0.01 bar

const OUT: [u32; 4] = [V::X_P as u32, V::P_1 as u32, V::P_2 as u32, V::V_P as u32];

mod support;
use support::{interp, HOLD, PROFILE_MA};

/// An initialised plant at tolerance `tol` (None: the default) with the given real
/// parameters set before initialisation.
fn plant(tol: Option<f64>, params: &[(u32, f64)]) -> Instance<HydraulicServo> {
    plant_with_experiment(tol, None, params)
}

/// [`plant`], with `experiment` given to fmi2SetupExperiment as its tolerance.
fn plant_with_experiment(
    tol: Option<f64>,
    experiment: Option<f64>,
    params: &[(u32, f64)],
) -> Instance<HydraulicServo> {
    support::initialised(tol, experiment, params)
}

fn get(inst: &mut Instance<HydraulicServo>, vr: V) -> f64 {
    let mut v = [0.0];
    assert_eq!(inst.get_real(&[vr as u32], &mut v), fmi2Status::OK);
    v[0]
}

fn i_hold(inst: &mut Instance<HydraulicServo>) -> f64 {
    get(inst, V::I_HOLD)
}

/// Outputs at the communication points t_n = n·h.
#[derive(Clone, Debug, Default)]
struct Run {
    h: f64,
    x_p: Vec<f64>,
    p_1: Vec<f64>,
    p_2: Vec<f64>,
    v_p: Vec<f64>,
}

impl Run {
    fn push(&mut self, inst: &mut Instance<HydraulicServo>) {
        let mut y = [0.0; 4];
        assert_eq!(inst.get_real(&OUT, &mut y), fmi2Status::OK);
        self.x_p.push(y[0]);
        self.p_1.push(y[1]);
        self.p_2.push(y[2]);
        self.v_p.push(y[3]);
    }

    /// Max |difference| of x_p, p_1, p_2 to `other` at the common communication points.
    fn max_diff(&self, other: &Run) -> (f64, f64, f64) {
        let (coarse, fine) = if self.h >= other.h {
            (self, other)
        } else {
            (other, self)
        };
        let ratio = (coarse.h / fine.h).round() as usize;
        assert!(
            (ratio as f64 * fine.h - coarse.h).abs() < 1e-12 * coarse.h,
            "grids are not nested"
        );
        let mut d = (0.0f64, 0.0f64, 0.0f64);
        for (n, k) in (0..coarse.x_p.len())
            .map(|n| (n, n * ratio))
            .take_while(|(_, k)| *k < fine.x_p.len())
        {
            d.0 = d.0.max((coarse.x_p[n] - fine.x_p[k]).abs());
            d.1 = d.1.max((coarse.p_1[n] - fine.p_1[k]).abs());
            d.2 = d.2.max((coarse.p_2[n] - fine.p_2[k]).abs());
        }
        d
    }
}

/// Runs `n` communication steps of size `h` from t = 0, holding `current(t_n)` over each step
/// (zero-order hold), or following `current(t_n) + slope(t_n)·(t − t_n)` when `slope` is
/// given (fmi2SetRealInputDerivatives). Checks that each step lands exactly on t_{n+1} = (n+1)·h:
/// the next doStep is called with exactly that communication point.
fn simulate(
    inst: &mut Instance<HydraulicServo>,
    h: f64,
    n: usize,
    current: &dyn Fn(f64) -> f64,
    slope: Option<&dyn Fn(f64) -> f64>,
) -> Run {
    let mut run = Run {
        h,
        ..Run::default()
    };
    run.push(inst);
    for k in 0..n {
        let t = k as f64 * h;
        assert_eq!(
            inst.set_real(&[V::I_V as u32], &[current(t)]),
            fmi2Status::OK
        );
        if let Some(slope) = slope {
            assert_eq!(
                inst.set_real_input_derivatives(&[V::I_V as u32], &[1], &[slope(t)]),
                fmi2Status::OK
            );
        }
        assert_eq!(
            inst.do_step(t, h),
            fmi2Status::OK,
            "doStep at t = {t}, h = {h}"
        );
        let reached = inst.real_status(fmi2LastSuccessfulTime).unwrap_or(f64::NAN);
        let next = (k + 1) as f64 * h;
        assert!(
            (reached - next).abs() <= 1e-12 * next,
            "step {k} reached {reached}, not {next}"
        );
        run.push(inst);
    }
    run
}

fn profile(i_hold: f64) -> impl Fn(f64) -> f64 {
    move |t| interp(PROFILE_MA, i_hold, t)
}

/// One second of the test profile, zero-order hold on a 1 ms grid, at tolerance `tol`.
fn profile_run(tol: f64) -> Run {
    let mut inst = plant(Some(tol), &[]);
    let ih = i_hold(&mut inst);
    simulate(&mut inst, 1e-3, 1000, &profile(ih), None)
}

fn fmt3(d: (f64, f64, f64)) -> String {
    format!("x_p {:.3e} m, p_1 {:.3e} Pa, p_2 {:.3e} Pa", d.0, d.1, d.2)
}

#[test]
fn profile_visits_both_signs_null_and_saturation_inside_the_stroke() {
    let mut inst = plant(None, &[]);
    let ih = i_hold(&mut inst);
    let f = profile(ih);
    let u: Vec<f64> = (0..=1000).map(|k| f(k as f64 * 1e-3)).collect();
    assert!(
        u.iter().any(|&i| i >= 15e-3) && u.iter().any(|&i| i <= -15e-3),
        "saturation both ways"
    );
    assert!(u.contains(&0.0), "valve null");
    let run = simulate(&mut inst, 1e-3, 1000, &f, None);
    let lo = run.x_p.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = run.x_p.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let p_min = run
        .p_1
        .iter()
        .chain(&run.p_2)
        .copied()
        .fold(f64::INFINITY, f64::min);
    let v_max = run.v_p.iter().map(|v| v.abs()).fold(0.0, f64::max);
    eprintln!(
        "profile: x_p in [{lo:.4}, {hi:.4}] m, min pressure {:.2} bar, max |v_p| {v_max:.3} m/s",
        p_min * 1e-5
    );
    assert!(lo > 0.02 && hi < 0.28, "x_p left 0.02–0.28 m: [{lo}, {hi}]");
    assert!(hi - lo > 0.1, "the piston hardly moved: [{lo}, {hi}]");
    assert!(p_min > 0.0, "cavitation: min pressure {p_min} Pa");
    assert!(
        run.v_p.iter().any(|&v| v > 0.5) && run.v_p.iter().any(|&v| v < -0.5),
        "both directions"
    );
}

#[test]
fn converges_with_tolerance_and_meets_the_spec_at_the_default() {
    let reference = profile_run(1e-10);
    let tols = [1e-4, 1e-6, 1e-8];
    let diffs: Vec<(f64, f64, f64)> = tols
        .iter()
        .map(|&tol| profile_run(tol).max_diff(&reference))
        .collect();
    for (tol, d) in tols.iter().zip(&diffs) {
        eprintln!(
            "tolerance {tol:.0e}: max |Δ| to the 1e-10 run: {}",
            fmt3(*d)
        );
    }
    // How far the 1e-10 run itself is from a tighter one (it must be a valid reference).
    let tighter = profile_run(1e-12);
    let d_ref = reference.max_diff(&tighter);
    eprintln!("tolerance 1e-10 vs 1e-12: {}", fmt3(d_ref));

    // Monotone: every tightening by 100× shrinks every difference (x_p, p_1, p_2).
    for w in diffs.windows(2) {
        assert!(
            w[1].0 < w[0].0 && w[1].1 < w[0].1 && w[1].2 < w[0].2,
            "not monotone: {w:?}"
        );
    }
    // ... and by a real factor (at least 3× per 100× in tolerance).
    for w in diffs.windows(2) {
        assert!(w[1].0 * 3.0 < w[0].0, "x_p barely converges: {w:?}");
    }
    // Spec at the default tolerance 1e-6.
    let d = diffs[1];
    assert!(d.0 < X_TOL, "x_p: {} m ≥ 1 µm", d.0);
    assert!(
        d.1 < P_TOL && d.2 < P_TOL,
        "p_1 {} Pa, p_2 {} Pa ≥ 0.01 bar",
        d.1,
        d.2
    );
    // The reference is far more accurate than the bound it checks.
    assert!(
        d_ref.0 < 0.01 * X_TOL && d_ref.1 < 0.01 * P_TOL && d_ref.2 < 0.01 * P_TOL,
        "{d_ref:?}"
    );
}

#[test]
fn default_tolerance_is_1e_6() {
    let mut inst = plant(None, &[]);
    assert_eq!(get(&mut inst, V::TOLERANCE), 1e-6);
    assert_eq!(get(&mut inst, V::TOLERANCE_IN_USE), 1e-6);
}

/// fmi2SetupExperiment's tolerance tightens the integrator (as fmpy's `relative_tolerance`
/// expects) but never loosens it below the parameter: the run equals the one with the
/// parameter set to the tighter value, bit for bit.
#[test]
fn a_tighter_experiment_tolerance_is_used_a_looser_one_is_not() {
    let run = |tol: Option<f64>, experiment: Option<f64>| {
        let mut inst = plant_with_experiment(tol, experiment, &[]);
        let in_use = get(&mut inst, V::TOLERANCE_IN_USE);
        let ih = i_hold(&mut inst);
        (
            in_use,
            simulate(&mut inst, 1e-3, 200, &profile(ih), None).x_p,
        )
    };
    let (in_use, tight) = run(None, Some(1e-9));
    assert_eq!(in_use, 1e-9);
    assert_eq!(tight, run(Some(1e-9), None).1);
    let (in_use, loose) = run(None, Some(1e-3));
    assert_eq!(in_use, 1e-6);
    let default = run(None, None).1;
    assert_eq!(loose, default);
    assert_ne!(
        tight, default,
        "the tighter tolerance must change the trajectory"
    );
}

/// Piecewise constant on a 0.1 s grid (mA): both signs, null, hold. Abrupt steps excite the
/// lightly damped oil columns: steps of 3 mA, or 1 mA → 0 while moving at 0.1 m/s, drive
/// p_1 or p_2 below 0 Pa (cavitation, outside the model's validity), so the steps are small.
const BLOCKS_MA: [f64; 10] = [1.0, 0.5, 0.0, -1.0, -0.5, HOLD, 0.5, 0.25, -0.5, HOLD];

fn blocks(i_hold: f64) -> impl Fn(f64) -> f64 {
    move |t| {
        let k = ((t / 0.1 + 1e-9).floor() as usize).min(BLOCKS_MA.len() - 1);
        let v = BLOCKS_MA[k];
        if v.is_nan() {
            i_hold
        } else {
            v * 1e-3
        }
    }
}

#[test]
fn communication_steps_from_1_us_to_1_s_agree() {
    // Input piecewise constant on 0.1 s: identical for h = 1 ms, 10 ms, 100 ms.
    let mut base = plant(None, &[]);
    let ih = i_hold(&mut base);
    let f = blocks(ih);
    let ms = simulate(&mut base, 1e-3, 1000, &f, None);
    let p_min = ms
        .p_1
        .iter()
        .chain(&ms.p_2)
        .copied()
        .fold(f64::INFINITY, f64::min);
    let (lo, hi) = ms
        .x_p
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    eprintln!(
        "block profile: x_p in [{lo:.4}, {hi:.4}] m, min pressure {:.2} bar",
        p_min * 1e-5
    );
    assert!(
        p_min > 0.0 && lo > 0.02 && hi < 0.28,
        "block profile invalid: x_p [{lo}, {hi}], p_min {p_min}"
    );

    let mut worst = (0.0f64, 0.0f64, 0.0f64);
    for (h, n) in [(1e-2, 100), (0.1, 10)] {
        let mut inst = plant(None, &[]);
        let d = simulate(&mut inst, h, n, &f, None).max_diff(&ms);
        eprintln!("h = {h:e} s vs 1 ms: {}", fmt3(d));
        worst = (worst.0.max(d.0), worst.1.max(d.1), worst.2.max(d.2));
    }

    // 1 µs steps over the first 5 ms (the pressure transient after the step to +3 mA).
    let mut inst = plant(None, &[]);
    let us = simulate(&mut inst, 1e-6, 5000, &f, None);
    let first5 = Run {
        h: 1e-3,
        x_p: ms.x_p[..=5].to_vec(),
        p_1: ms.p_1[..=5].to_vec(),
        p_2: ms.p_2[..=5].to_vec(),
        v_p: ms.v_p[..=5].to_vec(),
    };
    let d = us.max_diff(&first5);
    eprintln!("h = 1e-6 s vs 1 ms over 5 ms: {}", fmt3(d));
    worst = (worst.0.max(d.0), worst.1.max(d.1), worst.2.max(d.2));

    // One step of 1 s against 1000 steps of 1 ms, constant +1 mA (the only input a 1 s
    // step can hold); also 10 × 0.1 s.
    let one_ma = |_t: f64| 1e-3;
    let mut inst = plant(None, &[]);
    let c_ms = simulate(&mut inst, 1e-3, 1000, &one_ma, None);
    let moved = c_ms.x_p[1000] - c_ms.x_p[0];
    assert!(
        moved > 0.02 && c_ms.x_p[1000] < 0.28,
        "+1 mA should extend: moved {moved} m"
    );
    for (h, n) in [(0.1, 10), (1.0, 1)] {
        let mut inst = plant(None, &[]);
        let d = simulate(&mut inst, h, n, &one_ma, None).max_diff(&c_ms);
        eprintln!("constant +1 mA, h = {h} s vs 1 ms: {}", fmt3(d));
        worst = (worst.0.max(d.0), worst.1.max(d.1), worst.2.max(d.2));
    }

    // Within the spec bounds themselves (no loosening factor).
    assert!(worst.0 < X_TOL, "x_p differs by {} m", worst.0);
    assert!(
        worst.1 < P_TOL && worst.2 < P_TOL,
        "p differs by {} / {} Pa",
        worst.1,
        worst.2
    );
}

/// A ramp with knots on the 1 ms grid (s, mA): hold, up to +5 mA, down to −5 mA, back. Slow
/// enough through null that the inlet chamber stays above 4.9 bar (a faster reversal pulls
/// p_1 towards zero, where the entrained air's compliance dominates).
const RAMP_MA: &[(f64, f64)] = &[
    (0.0, HOLD),
    (0.020, HOLD),
    (0.070, 5.0),
    (0.220, -5.0),
    (0.270, HOLD),
    (0.300, HOLD),
];

#[test]
fn input_derivatives_follow_the_ramp() {
    const T_END: f64 = 0.30;
    let tol = Some(1e-8);
    let mut inst = plant(tol, &[]);
    let ih = i_hold(&mut inst);
    let ramp = move |t: f64| interp(RAMP_MA, ih, t);
    let h = 1e-3;
    // Slope over [t, t + h]: exact, the ramp is linear between 1 ms knots.
    let slope = move |t: f64| (ramp(t + h) - ramp(t)) / h;
    let n = (T_END / h).round() as usize;
    let ramped = simulate(&mut inst, h, n, &ramp, Some(&slope));

    // The same ramp as a fine zero-order hold: 1 µs steps holding the ramp's value at the
    // middle of each step (second-order accurate in the hold width).
    let mut fine_inst = plant(tol, &[]);
    let dt = 1e-6;
    let fine = simulate(
        &mut fine_inst,
        dt,
        (T_END / dt).round() as usize,
        &move |t| ramp(t + 0.5 * dt),
        None,
    );

    // The unramped run: hold the knot values over each 1 ms step.
    let mut held_inst = plant(tol, &[]);
    let held = simulate(&mut held_inst, h, n, &ramp, None);

    let d_fine = ramped.max_diff(&fine);
    let d_held = held.max_diff(&fine);
    eprintln!("ramp via input derivatives vs 1 µs hold: {}", fmt3(d_fine));
    eprintln!("1 ms hold (no derivatives) vs 1 µs hold:  {}", fmt3(d_held));
    let (lo, hi) = ramped
        .x_p
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    assert!(
        hi - lo > 0.01,
        "the ramp should move the piston: [{lo}, {hi}]"
    );
    // Tight: 1/100 of the spec bounds.
    assert!(d_fine.0 < 1e-8, "x_p: ramp vs fine hold {} m", d_fine.0);
    assert!(
        d_fine.1 < 10.0 && d_fine.2 < 10.0,
        "p: ramp vs fine hold {} / {} Pa",
        d_fine.1,
        d_fine.2
    );
    // Clearly different without the derivatives (half a step of lag).
    assert!(
        d_held.0 > 100.0 * d_fine.0 && d_held.0 > 1e-6,
        "x_p: held {} vs ramped {}",
        d_held.0,
        d_fine.0
    );
    assert!(
        d_held.1 > 100.0 * d_fine.1,
        "p_1: held {} vs ramped {}",
        d_held.1,
        d_fine.1
    );
}

#[test]
fn snapshot_restore_continues_bit_for_bit() {
    let mut inst = plant(None, &[]);
    let f = profile(i_hold(&mut inst));
    let h = 1e-3;
    let step = |inst: &mut Instance<HydraulicServo>, k: usize| {
        let t = k as f64 * h;
        assert_eq!(inst.set_real(&[V::I_V as u32], &[f(t)]), fmi2Status::OK);
        assert_eq!(inst.do_step(t, h), fmi2Status::OK);
    };
    let all: Vec<u32> = (V::X_P as u32..=V::Y_TIP as u32).collect();
    let outputs = |inst: &mut Instance<HydraulicServo>| {
        let mut y = vec![0.0; all.len()];
        assert_eq!(inst.get_real(&all, &mut y), fmi2Status::OK);
        y.iter().map(|v| v.to_bits()).collect::<Vec<u64>>()
    };
    // Mid-run: in the +20 mA peak region where the step-size history matters.
    for k in 0..140 {
        step(&mut inst, k);
    }
    let snap = inst.snapshot();
    let bytes = inst.serialize(&snap);
    let at_snap = outputs(&mut inst);
    let mut first = Vec::new();
    for k in 140..400 {
        step(&mut inst, k);
        first.push(outputs(&mut inst));
    }
    // Restore the in-memory snapshot.
    inst.restore(&snap);
    assert_eq!(outputs(&mut inst), at_snap);
    let mut second = Vec::new();
    for k in 140..400 {
        step(&mut inst, k);
        second.push(outputs(&mut inst));
    }
    assert!(first == second, "restore did not continue bit-for-bit");
    // Through the serialized form (fmi2SerializeFMUstate / DeSerialize), into a new instance.
    let mut other = plant(None, &[]);
    let back = other.deserialize(&bytes).expect("deserialize");
    other.restore(&back);
    assert_eq!(outputs(&mut other), at_snap);
    let mut third = Vec::new();
    for k in 140..400 {
        step(&mut other, k);
        third.push(outputs(&mut other));
    }
    assert!(
        first == third,
        "deserialized state did not continue bit-for-bit"
    );
}

#[test]
fn drives_into_the_end_stop_and_stays_near_it() {
    let stroke = 0.30;
    // Extend into the top stop from x_0 = 0.25 at +15 mA.
    let mut inst = plant(None, &[(V::X_0 as u32, 0.25)]);
    let run = simulate(&mut inst, 1e-3, 1000, &|_| 15e-3, None);
    let all_finite = run
        .x_p
        .iter()
        .chain(&run.p_1)
        .chain(&run.p_2)
        .chain(&run.v_p)
        .all(|v| v.is_finite());
    let x_max = run.x_p.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let x_end = run.x_p[1000];
    eprintln!(
        "top stop: max x_p {x_max:.6} m, end x_p {x_end:.6} m, end p_1 {:.2} bar, p_2 {:.2} bar",
        run.p_1[1000] * 1e-5,
        run.p_2[1000] * 1e-5
    );
    assert!(all_finite, "non-finite outputs");
    assert!(
        x_max < stroke + 3e-3,
        "x_p went {} mm past the stroke",
        (x_max - stroke) * 1e3
    );
    assert!(
        x_end > stroke - 1e-3,
        "the piston should rest at the stop: {x_end}"
    );
    assert!(
        run.v_p[1000].abs() < 1e-3,
        "at rest at the stop: v_p = {}",
        run.v_p[1000]
    );

    // Retract into the bottom stop from x_0 = 0.05 at −15 mA.
    let mut inst = plant(None, &[(V::X_0 as u32, 0.05)]);
    let run = simulate(&mut inst, 1e-3, 1000, &|_| -15e-3, None);
    let x_min = run.x_p.iter().copied().fold(f64::INFINITY, f64::min);
    eprintln!(
        "bottom stop: min x_p {x_min:.6} m, end x_p {:.6} m",
        run.x_p[1000]
    );
    assert!(run
        .x_p
        .iter()
        .chain(&run.p_1)
        .chain(&run.p_2)
        .all(|v| v.is_finite()));
    assert!(x_min > -3e-3, "x_p went {} mm below 0", -x_min * 1e3);
    assert!(
        run.x_p[1000] < 1e-3,
        "the piston should rest at the bottom stop: {}",
        run.x_p[1000]
    );
}

#[test]
fn valve_null_for_a_second_completes() {
    let mut inst = plant(None, &[]);
    let run = simulate(&mut inst, 1e-3, 1000, &|_| 0.0, None);
    assert!(run
        .x_p
        .iter()
        .chain(&run.p_1)
        .chain(&run.p_2)
        .chain(&run.v_p)
        .all(|v| v.is_finite()));
    let drift = (run.x_p[1000] - run.x_p[0]).abs();
    eprintln!(
        "valve null: x_p drift {drift:.3e} m over 1 s, p_1 {:.2} bar",
        run.p_1[1000] * 1e-5
    );
    assert!((0.0..=0.30).contains(&run.x_p[1000]));
    // With the valve closed only leakage moves the piston: very slowly.
    assert!(drift < 0.01, "x_p drifted {drift} m at valve null");
    // And one 1 s step at null, too.
    let mut inst = plant(None, &[]);
    let one = simulate(&mut inst, 1.0, 1, &|_| 0.0, None);
    let d = one.max_diff(&run);
    eprintln!("valve null, one 1 s step vs 1 ms steps: {}", fmt3(d));
    assert!(d.0 < X_TOL && d.1 < P_TOL && d.2 < P_TOL, "{d:?}");
}

#[test]
fn reading_the_outputs_does_not_change_the_trajectory() {
    // fmi2GetReal re-solves the port pressures, which also warm-start the next step's
    // solves: a master that reads every step and one that reads every 10th step must see
    // the same trajectory, bit for bit (the getter must not touch the model's state).
    let h = 1e-3;
    let mut every = plant(None, &[]);
    let f = profile(i_hold(&mut every));
    let all = simulate(&mut every, h, 1000, &f, None);
    let mut sparse = plant(None, &[]);
    let mut worst = (0.0f64, 0.0f64);
    for k in 0..1000 {
        let t = k as f64 * h;
        assert_eq!(sparse.set_real(&[V::I_V as u32], &[f(t)]), fmi2Status::OK);
        assert_eq!(sparse.do_step(t, h), fmi2Status::OK);
        if (k + 1) % 10 == 0 {
            let (x, p) = (get(&mut sparse, V::X_P), get(&mut sparse, V::P_2));
            worst.0 = worst.0.max((x - all.x_p[k + 1]).abs());
            worst.1 = worst.1.max((p - all.p_2[k + 1]).abs());
        }
    }
    eprintln!(
        "outputs read every step vs every 10th: max |Δx_p| {:.2e} m, |Δp_2| {:.2e} Pa",
        worst.0, worst.1
    );
    assert!(worst.0 == 0.0 && worst.1 == 0.0, "{worst:?}");
}
