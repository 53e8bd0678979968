//! Random Model Exchange call sequences through each packaged FMU's raw C API (FMI 2.0
//! §3.2.3), by the engine of `tests/fuzzer/exchange.rs`: the ten ME functions and the common
//! ones that an ME instance meets, directional derivatives included, in legal and illegal
//! orders, with trial states (near, far, non-finite), times, wrong sizes and NULL pointers,
//! and event iterations. Proves that the process survives, every call returns a valid status,
//! fmi2Error exactly where the state table or the arguments demand it (and logged with the
//! instance name), values read with OK are finite, and fmi2Reset plus a legal run reproduces
//! a fresh instance bit for bit.
//!
//! Deterministic per seed; run longer with `FUZZ_SEQUENCES=5000 cargo test --release --test
//! fuzz_exchange`.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;
mod fuzzer;

use common::{open, Which};
use fuzzer::exchange::Exchange;
use fuzzer::SplitMix64;

#[test]
fn random_model_exchange_sequences_keep_to_the_standard() {
    let sequences: u64 = std::env::var("FUZZ_SEQUENCES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(150);
    for which in Which::ALL {
        let fmu = open(which, "fuzz-me");
        let md = fmu.model_description().clone();
        let mut fz = Exchange::new(
            fmu.raw(),
            fmu.exchange_functions().unwrap(),
            &md,
            &fmu.resource_uri(),
        );
        for k in 0..sequences {
            let mut s = SplitMix64(0x3e ^ k.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ which as u64);
            fz.sequence(&mut s, &format!("me-{k}"), 80);
        }
        eprintln!(
            "{which:?}: {sequences} ME sequences, {} calls; OK {}, Warning {}, Discard {}, Error {}, Fatal {}",
            fz.calls, fz.by_status[0], fz.by_status[1], fz.by_status[2], fz.by_status[3], fz.by_status[4]
        );
        assert_eq!(fz.by_status[4], 0, "{which:?}: fmi2Fatal");
        assert!(
            fz.by_status[0] > fz.calls / 4,
            "{which:?}: too few legal calls"
        );
    }
}
