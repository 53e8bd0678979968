//! Random call sequences through each packaged FMU's raw C API (the engine is
//! `tests/fuzzer/mod.rs`): every fmi2 function, hostile arguments, every state. Proves that
//! the process survives, every call returns a valid status (fmi2Error where the standard's
//! state table or the arguments demand it), every refused call is logged with the instance
//! name, no Real is ever read as NaN/inf, and fmi2Reset plus a legal run reproduces a fresh
//! instance bit for bit.
//!
//! Deterministic: the seed and the sequence index make each sequence. Run longer with
//! `FUZZ_SEQUENCES=20000 FUZZ_SEED=7 cargo test --release --test fuzz_api -- --nocapture`;
//! replay one failing sequence with `FUZZ_FIRST=<index> FUZZ_SEQUENCES=1` (see
//! docs/reliability.md).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;
mod fuzzer;

use common::*;
use fuzzer::{recipes, Fuzzer, SplitMix64, Stats, Target};

fn env(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn fuzz(which: Which, default_sequences: u64) -> Stats {
    let seed = env("FUZZ_SEED", 0x5eed);
    let first = env("FUZZ_FIRST", 0);
    let sequences = env("FUZZ_SEQUENCES", default_sequences);
    let max_calls = env("FUZZ_CALLS", 60) as usize;
    let fmu = open(which, "fuzz");
    let target = Target::new(&fmu, &signals(which), &recipes(which.identifier()));
    // FUZZ_KEEP_GOING=1: report every failing sequence (with a fresh fuzzer after each) and
    // fail at the end, instead of stopping at the first.
    let keep_going = std::env::var_os("FUZZ_KEEP_GOING").is_some();
    let mut fuzzer = Fuzzer::new(&target);
    let mut s = Stats::default();
    let mut failures = 0;
    let clock = std::time::Instant::now();
    for k in first..first + sequences {
        let salt = match which {
            Which::Plant => 1,
            Which::Controller => 2,
            Which::StewartPlant => 3,
            Which::StewartController => 4,
        };
        let mut source = SplitMix64(seed ^ k.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ salt);
        let label = format!("{which:?}, FUZZ_SEED={seed} FUZZ_FIRST={k} FUZZ_SEQUENCES=1");
        if !keep_going {
            fuzzer.sequence(&mut source, &label, max_calls);
            continue;
        }
        let run = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            fuzzer.sequence(&mut source, &label, max_calls)
        }));
        if run.is_err() {
            failures += 1;
            s.add(&fuzzer.stats);
            fuzzer = Fuzzer::new(&target);
        }
    }
    s.add(&fuzzer.stats);
    assert_eq!(failures, 0, "{which:?}: {failures} failing sequences");
    println!(
        "{which:?}: {} sequences, {} calls in {:.2} s (seed {seed}); statuses OK/Warning/Discard/Error/Fatal {:?}; \
         {} instances ({} refused instantiations); {} reset checks ({} after an error); {} states deserialized",
        s.sequences,
        s.calls,
        clock.elapsed().as_secs_f64(),
        s.by_status,
        s.instantiations,
        s.refused_instantiations,
        s.reset_checks,
        s.reset_checks_after_error,
        s.states_deserialized
    );
    println!("{which:?}: calls by state {:?}", s.by_phase);
    println!("{which:?}: calls by function {:?}", s.by_function);
    s
}

/// The run must have exercised what it claims to: every function, every state, every status
/// the FMUs return, and resets after errors.
fn assert_coverage(which: Which, s: &Stats) {
    if std::env::var_os("FUZZ_FIRST").is_some() {
        return; // a replay of a few sequences
    }
    assert_eq!(
        s.by_function.len(),
        34,
        "{which:?}: functions called {:?}",
        s.by_function.keys()
    );
    for phase in [
        "Instantiated",
        "InitializationMode",
        "StepComplete",
        "StepFailed",
        "Terminated",
        "Error",
    ] {
        assert!(
            s.by_phase.contains_key(phase),
            "{which:?}: no call in {phase}: {:?}",
            s.by_phase
        );
    }
    assert!(
        s.by_status[0] > 0 && s.by_status[2] > 0 && s.by_status[3] > 0,
        "{:?}",
        s.by_status
    );
    assert!(
        s.reset_checks_after_error > s.sequences / 2,
        "{which:?}: {s:?}"
    );
    assert!(
        s.states_deserialized > 0 && s.refused_instantiations > 0,
        "{which:?}: {s:?}"
    );
}

/// The default number of sequences per FMU: the budget of 8,000 sequences (the two 1-dof
/// FMUs had 4,000 each) split over the four FMUs.
const SEQUENCES: u64 = 2000;

#[test]
fn plant_survives_random_call_sequences() {
    let s = fuzz(Which::Plant, SEQUENCES);
    assert_coverage(Which::Plant, &s);
}

#[test]
fn controller_survives_random_call_sequences() {
    let s = fuzz(Which::Controller, SEQUENCES);
    assert_coverage(Which::Controller, &s);
}

#[test]
fn stewart_platform_survives_random_call_sequences() {
    let s = fuzz(Which::StewartPlant, SEQUENCES);
    assert_coverage(Which::StewartPlant, &s);
}

#[test]
fn stewart_controller_survives_random_call_sequences() {
    let s = fuzz(Which::StewartController, SEQUENCES);
    assert_coverage(Which::StewartController, &s);
}
