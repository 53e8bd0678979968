//! The packaged plant at the edges of its validity (`plant.md` "Entrained air and cavitation",
//! "Validity"), through the C API: `cavitating` follows `p_cavitation`, its warning comes once
//! per excursion with the time, a chamber below 0 Pa without air is logged as unphysical, and
//! all four FMUs refuse a negative air fraction or threshold by name.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;
use common::*;

/// p_1, p_2, cavitating at every point of `n` 1 ms steps at current `i_v`, and the log.
fn run(
    air_fraction: f64,
    p_cavitation: f64,
    i_v: f64,
    n: usize,
) -> (Vec<(f64, f64, bool)>, Vec<LogRecord>) {
    let fmu = open(Which::Plant, "air");
    let inst = fmu.instantiate("air", false, true).unwrap();
    set_ok(&inst, vr(&fmu, "air_fraction"), air_fraction);
    set_ok(&inst, vr(&fmu, "p_cavitation"), p_cavitation);
    start(&inst);
    set_ok(&inst, vr(&fmu, "i_v"), i_v);
    let (p_1, p_2, cav) = (vr(&fmu, "p_1"), vr(&fmu, "p_2"), vr(&fmu, "cavitating"));
    let mut rows = Vec::new();
    let mut t = 0.0;
    for k in 0..=n {
        let mut flag = [false];
        assert_eq!(inst.get_boolean(&[cav], &mut flag).unwrap(), Status::Ok);
        let p = get_all(&inst, &[p_1, p_2]);
        rows.push((p[0], p[1], flag[0]));
        if k < n {
            assert_eq!(inst.do_step(t, 1e-3, true), Status::Ok, "{:?}", inst.log());
            t = (k + 1) as f64 * 1e-3;
        }
    }
    (rows, inst.take_log())
}

/// The records whose message contains `needle`.
fn with<'a>(log: &'a [LogRecord], needle: &str) -> Vec<&'a LogRecord> {
    log.iter().filter(|r| r.message.contains(needle)).collect()
}

/// The number of excursions (false → true edges) of `flags`.
fn excursions(flags: impl Iterator<Item = bool>) -> usize {
    let mut last = false;
    flags.fold(0, |n, f| {
        let rise = f && !last;
        last = f;
        n + usize::from(rise)
    })
}

#[test]
fn cavitating_follows_the_threshold_and_warns_once_per_excursion() {
    // Saturated retract from the equilibrium at 0.10 m: p_1 drains to the air's edge.
    let (rows, log) = run(1e-4, 0.3e5, -20e-3, 300);
    for (k, &(p_1, p_2, flag)) in rows.iter().enumerate() {
        assert_eq!(
            flag,
            p_1.min(p_2) < 0.3e5,
            "point {k}: p_1 = {p_1} Pa, p_2 = {p_2} Pa"
        );
        assert!(p_1 > 0.0 && p_2 > 0.0, "point {k}");
    }
    let n = excursions(rows.iter().map(|r| r.2));
    assert!(n >= 1, "the chamber never went below 0.3 bar");
    let warned = with(&log, "cavitation at t = ");
    assert_eq!(warned.len(), n, "{log:#?}");
    assert!(warned
        .iter()
        .all(|r| r.status == Status::Warning && r.message.contains("p_cavitation = 0.3000 bar")));
    assert!(with(&log, "unphysical").is_empty(), "{log:#?}");

    // A lower threshold: raised later and for fewer points, still consistent.
    let (low, _) = run(1e-4, 0.01e5, -20e-3, 300);
    let count = |r: &[(f64, f64, bool)]| r.iter().filter(|r| r.2).count();
    assert!(
        count(&low) < count(&rows),
        "{} vs {}",
        count(&low),
        count(&rows)
    );
    assert!(low
        .iter()
        .all(|&(p_1, p_2, f)| f == (p_1.min(p_2) < 0.01e5)));
}

#[test]
fn without_air_a_negative_pressure_is_logged_as_unphysical() {
    let (rows, log) = run(0.0, 0.0, -20e-3, 300);
    // With threshold 0 the flag is exactly "below zero".
    assert!(rows.iter().all(|&(p_1, p_2, f)| f == (p_1.min(p_2) < 0.0)));
    let lowest = rows
        .iter()
        .map(|r| r.0.min(r.1))
        .fold(f64::INFINITY, f64::min);
    assert!(lowest < -100e5, "{lowest}");
    let n = excursions(rows.iter().map(|r| r.0.min(r.1) < 0.0));
    let unphysical = with(&log, "unphysical pressure at t = ");
    assert_eq!(unphysical.len(), n, "{log:#?}");
    assert!(unphysical
        .iter()
        .all(|r| r.status == Status::Warning && r.message.contains("air_fraction = 0")));
    // With air the same run logs nothing unphysical (see above); the flag's own warning
    // comes as well.
    assert_eq!(with(&log, "cavitation at t = ").len(), n);
}

#[test]
fn every_fmu_refuses_a_negative_air_fraction_or_threshold_by_name() {
    for which in Which::ALL {
        let fmu = open(which, "air-refusal");
        let inst = fmu.instantiate("refusal", false, true).unwrap();
        for (name, bad) in [
            ("air_fraction", -1e-6),
            ("air_fraction", 1.0),
            ("p_cavitation", -1.0),
            ("air_fraction", f64::NAN),
        ] {
            let s = set(&inst, vr(&fmu, name), bad);
            expect_error(&inst, s, "fmi2SetReal", &[name]);
            assert_eq!(inst.reset(), Status::Ok);
        }
        // Zero is admissible for both (the paper's constant beta; no threshold).
        set_ok(&inst, vr(&fmu, "air_fraction"), 0.0);
        set_ok(&inst, vr(&fmu, "p_cavitation"), 0.0);
        start(&inst);
    }
}
