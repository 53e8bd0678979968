//! A serialized state may hold an input slope only for Real inputs, as
//! fmi2SetRealInputDerivatives allows: a state resealed with a slope on a parameter or an
//! output is refused (every step would otherwise move that value along it).

// Helpers outside #[test] functions parse a blob this test wrote: failing loudly is right.
#![allow(clippy::unwrap_used)]

use fmi_export::bytes::{fnv1a64, ByteReader};
use fmi_export::instance::Instance;
use hydraulic_servo::variables::{PARAM_BASE, V};
use hydraulic_servo::HydraulicServo;

mod support;

fn initialised() -> Instance<HydraulicServo> {
    support::initialised(None, None, &[])
}

/// Byte offset of each variable's slope in a serialized state (the layout of
/// `Instance::serialize` and `Store::write`).
fn slope_offsets(blob: &[u8]) -> Vec<usize> {
    let mut r = ByteReader::new(blob);
    let at = |r: &ByteReader| blob.len() - r.remaining();
    r.u32().unwrap(); // magic
    r.u32().unwrap(); // version
    r.str().unwrap(); // model identifier
    r.str().unwrap(); // GUID
    r.u32().unwrap(); // interface
    r.u32().unwrap(); // phase
    r.f64s::<5>().unwrap(); // time, tolerance, start, stop, last successful time
    r.bool().unwrap(); // dirty
    let n = r.u64().unwrap() as usize;
    (0..n)
        .map(|_| {
            r.f64().unwrap();
            r.i32().unwrap();
            r.bool().unwrap();
            r.str().unwrap();
            let offset = at(&r);
            r.f64().unwrap();
            offset
        })
        .collect()
}

/// `blob` with the slope of `vr` set to `slope` and the checksum redone.
fn with_slope(blob: &[u8], vr: usize, slope: f64) -> Vec<u8> {
    let mut b = blob.to_vec();
    let k = slope_offsets(blob)[vr];
    b[k..k + 8].copy_from_slice(&slope.to_le_bytes());
    let body = b.len() - 8;
    let sum = fnv1a64(&b[..body], 0);
    b[body..].copy_from_slice(&sum.to_le_bytes());
    b
}

#[test]
fn only_real_inputs_may_have_a_slope_in_a_state() {
    let inst = initialised();
    let blob = inst.serialize(&inst.snapshot());
    assert!(inst.deserialize(&blob).is_ok());
    // The input i_v: allowed (and the layout above is right, or this would not parse).
    assert!(inst
        .deserialize(&with_slope(&blob, V::I_V as usize, 1e-3))
        .is_ok());
    for (vr, name) in [
        (PARAM_BASE, "a physical parameter"),
        (V::X_P as usize, "an output"),
        (V::TOLERANCE as usize, "tolerance"),
    ] {
        match inst.deserialize(&with_slope(&blob, vr, 1e-3)) {
            Err(e) => assert!(e.contains("not a Real input"), "{name}: {e}"),
            Ok(_) => panic!("{name}: a slope on vr {vr} was accepted"),
        }
    }
}
