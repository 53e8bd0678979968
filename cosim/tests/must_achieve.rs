//! controller.md, "What it must achieve": the four results, each asserted from a closed-loop
//! run of its scenario file (scenarios/achieve*.toml). The measured figures are printed
//! (`cargo test --release -p cosim --test must_achieve -- --nocapture`).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use std::f64::consts::PI;

use cosim::analysis::{
    crossing_frequency, peak_abs, peak_to_peak, settling_time, value_at, window,
};
use cosim::RunResult;

fn col<'a>(r: &'a RunResult, name: &str) -> &'a [f64] {
    r.recording.require(name).unwrap()
}

fn min_max(x: &[f64]) -> (f64, f64) {
    x.iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        })
}

/// (1) Quintic 0.10 → 0.20 m: peak |e| < 0.1 mm, |e(1 s)| < 0.01 mm, |i_v| < 5 mA,
/// p_1, p_2 within 10–90 bar.
#[test]
fn achieve1_quintic_tracking() {
    let r = run_scenario_checked("achieve1_quintic.toml");
    let (t, e, i_v) = (r.recording.time(), col(&r, "e"), col(&r, "i_v"));
    let peak_e = peak_abs(e);
    let e_end = value_at(t, e, 1.0).unwrap();
    let peak_i = peak_abs(i_v);
    let (p1, p2) = (min_max(col(&r, "p_1")), min_max(col(&r, "p_2")));
    println!(
        "achieve1: peak |e| = {:.4} mm, e(1 s) = {:.5} mm, peak |i_v| = {:.3} mA, p_1 = {:.2}..{:.2} bar, p_2 = {:.2}..{:.2} bar",
        peak_e * 1e3, e_end * 1e3, peak_i * 1e3, p1.0 * 1e-5, p1.1 * 1e-5, p2.0 * 1e-5, p2.1 * 1e-5
    );
    assert_eq!(t.last().copied(), Some(1.0));
    // The reference really moved 0.10 → 0.20 m and the piston followed.
    assert!((col(&r, "x_ref").last().unwrap() - 0.20).abs() < 1e-12);
    assert!((col(&r, "x_p").last().unwrap() - 0.20).abs() < 1e-5);
    assert!(peak_e < 0.1e-3, "peak |e| = {peak_e} m, must be < 0.1 mm");
    assert!(
        e_end.abs() < 0.01e-3,
        "|e(1 s)| = {e_end} m, must be < 0.01 mm"
    );
    assert!(peak_i < 5e-3, "peak |i_v| = {peak_i} A, must be < 5 mA");
    for (name, (lo, hi)) in [("p_1", p1), ("p_2", p2)] {
        assert!(
            lo >= 10e5 && hi <= 90e5,
            "{name} spans {lo}..{hi} Pa, must stay within 10–90 bar"
        );
    }
}

/// (2) Rigid limit: the 2 % settling time of e from a 2 mm initial error is
/// 5.83/omega = 0.186 s within ±15 %.
#[test]
fn achieve2_rigid_settling_time() {
    let r = run_scenario_checked("achieve2_rigid.toml");
    let (t, e) = (r.recording.time(), col(&r, "e"));
    let omega = 10.0 * PI;
    assert!(
        (e[0] - 2e-3).abs() < 1e-9,
        "e(0) = {} m, expected 2 mm",
        e[0]
    );
    let ts = settling_time(t, e, 0.02).expect("e does not settle into the 2 % band");
    let target = 5.83 / omega;
    println!(
        "achieve2: 2 % settling time = {ts:.4} s = {:.3}/omega ({:+.1} % from 5.83/omega = {target:.4} s; ideal corrected law 5.39/omega = {:.4} s); peak |i_v| = {:.3} mA",
        ts * omega,
        (ts / target - 1.0) * 100.0,
        5.39 / omega,
        peak_abs(col(&r, "i_v")) * 1e3
    );
    assert!(
        (ts - target).abs() <= 0.15 * target,
        "settling time {ts} s is not within ±15 % of 5.83/omega = {target} s"
    );
    // With the corrected law z(0) = 0 gives ė(0) = −K_v·e(0), so even the ideal critically
    // damped error e(0)·(1 − ωt)·exp(−ωt) undershoots, to −e(0)·exp(−2) = −13.5 % at ωt = 2.
    let (lo, _) = min_max(e);
    let at = t[e.iter().position(|&x| x == lo).unwrap()];
    println!(
        "achieve2: undershoot {:.4} mm = {:.1} % of e(0) at t = {at} s = {:.2}/omega (ideal −13.5 % at 2/omega)",
        lo * 1e3,
        lo / e[0] * 100.0,
        at * omega
    );
    assert!(
        (-0.25 * e[0]..=-0.05 * e[0]).contains(&lo),
        "undershoot {lo} m is far from the ideal −e(0)·exp(−2)"
    );
}

/// Dominant frequency over the last 0.5 s and peak-to-peak of e in the last two half
/// seconds.
fn oscillation(r: &RunResult) -> (Option<f64>, f64, f64) {
    let (t, e) = (r.recording.time(), col(r, "e"));
    let end = *t.last().unwrap();
    let f = crossing_frequency(t, e, end - 0.5, end);
    let last = peak_to_peak(t, e, end - 0.5, end);
    let before = peak_to_peak(t, e, end - 1.0, end - 0.5);
    (f, last, before)
}

fn assert_sustained_oscillation(name: &str, omega_label: &str) {
    let r = run_scenario_checked(name);
    let (f, last, before) = oscillation(&r);
    let p1 = min_max(col(&r, "p_1"));
    let cavitation = r
        .log
        .iter()
        .filter(|l| l.record.message.contains("cavitation at"))
        .count();
    println!(
        "achieve3 omega = {omega_label}: dominant frequency over the last 0.5 s = {:.2} Hz, e peak-to-peak {:.4} mm (previous 0.5 s: {:.4} mm, ratio {:.4}); p_1 = {:.1}..{:.1} bar; {cavitation} cavitation warnings",
        f.unwrap_or(f64::NAN), last * 1e3, before * 1e3, last / before, p1.0 * 1e-5, p1.1 * 1e-5
    );
    let f = f.expect("no oscillation in the last 0.5 s");
    assert!(
        (25.0..=45.0).contains(&f),
        "dominant frequency {f} Hz, expected ≈ 34 Hz (25–45)"
    );
    assert!(
        last > 0.1e-3,
        "peak-to-peak of e over the last 0.5 s is only {last} m: no sustained oscillation"
    );
    assert!(
        last >= 0.9 * before,
        "the oscillation decays: {before} m then {last} m peak-to-peak"
    );
}

/// (3) Compliant plant, omega = 10π: a sustained oscillation of ≈ 34 Hz.
#[test]
fn achieve3_compliant_10pi_oscillates() {
    assert_sustained_oscillation("achieve3_compliant_10pi.toml", "10π");
}

/// (3) Compliant plant, omega = 5π: a sustained oscillation of ≈ 34 Hz.
#[test]
fn achieve3_compliant_5pi_oscillates() {
    assert_sustained_oscillation("achieve3_compliant_5pi.toml", "5π");
}

/// (3) Compliant plant, omega = 2.5π: it settles (2 % in ≈ 0.7 s; asserted < 1 s).
#[test]
fn achieve3_compliant_2p5pi_settles() {
    let r = run_scenario_checked("achieve3_compliant_2p5pi.toml");
    let (t, e) = (r.recording.time(), col(&r, "e"));
    let ts = settling_time(t, e, 0.02);
    let (_, last, _) = oscillation(&r);
    println!(
        "achieve3 omega = 2.5π: 2 % settling time = {:.4} s, e peak-to-peak over the last 0.5 s = {:.6} mm",
        ts.unwrap_or(f64::NAN),
        last * 1e3
    );
    let ts = ts.expect("e does not settle into the 2 % band by the end of the run");
    assert!(
        ts < 1.0,
        "2 % settling time {ts} s, expected < 1 s (≈ 0.7 s)"
    );
    assert!(
        last < 0.02 * 2e-3,
        "still oscillating: {last} m peak-to-peak"
    );
}

/// (4) flow_velocity = measured: peak |e| > 5 mm on the quintic.
#[test]
fn achieve4_measured_flow_velocity_lags() {
    let r = run_scenario_checked("achieve4_measured.toml");
    let (t, e) = (r.recording.time(), col(&r, "e"));
    let peak = peak_abs(e);
    let at = t[e.iter().position(|x| x.abs() == peak).unwrap()];
    let before_move = peak_abs(&e[window(t, 0.0, 0.1)]);
    let during = peak_abs(&e[window(t, 0.1, 0.6)]);
    let after = peak_abs(&e[window(t, 0.6, 1.0)]);
    println!(
        "achieve4: peak |e| = {:.3} mm at t = {at} s (before the move {:.3} mm, during 0.1–0.6 s {:.3} mm, after {:.3} mm); x_p(0.1 s) = {:.3} mm",
        peak * 1e3, before_move * 1e3, during * 1e3, after * 1e3,
        value_at(t, col(&r, "x_p"), 0.1).unwrap() * 1e3
    );
    assert!(
        peak > 5e-3,
        "peak |e| = {peak} m, expected > 5 mm with flow_velocity = measured"
    );
}

fn run_scenario_checked(name: &str) -> RunResult {
    let r = common::run_scenario(name);
    for entry in &r.log {
        println!("  {name}: {entry}");
    }
    r
}
