//! Serialized FMU states across processes, and hostile state bytes. Proves that a state
//! serialized to a file by one process and restored by a fresh process continues the
//! simulation bit for bit (mid-run, and before initialization with changed parameters), that
//! two processes serialize the same run to the same bytes, and that every truncation, every
//! single-bit flip and every re-checksummed byte change of a state is refused with fmi2Error
//! and a message, or accepted only as a state whose outputs are finite, leaving the instance's
//! values as they were and its continuation identical. (Same-process round trips and the
//! basic corruptions are in tests/fmi_api.rs.)
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use std::path::{Path, PathBuf};

use common::*;
use fmi_import::ImportError;

const H: f64 = 1e-3;
const BEFORE: usize = 40;
const AFTER: usize = 40;
/// The parameter changed before initialization, and its new value.
fn parameter(which: Which) -> (&'static str, f64) {
    match which {
        Which::Plant => ("m_load", 30.0),
        Which::Controller | Which::StewartController => ("omega", 40.0),
        Which::StewartPlant => ("m_pl", 300.0),
    }
}

fn which_of(name: &str) -> Which {
    Which::from_name(name)
}

fn write_bits(path: &Path, bits: &[u64]) {
    let bytes: Vec<u8> = bits.iter().flat_map(|b| b.to_le_bytes()).collect();
    std::fs::write(path, bytes).unwrap();
}

fn read_bits(path: &Path) -> Vec<u64> {
    std::fs::read(path)
        .unwrap()
        .chunks(8)
        .map(|c| u64::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

/// The two halves of the uninterrupted run: `BEFORE` steps, then `AFTER` more; with the
/// parameter changed first when `changed`.
fn uninterrupted(which: Which, changed: bool) -> (Vec<u64>, Vec<u64>, Vec<u8>) {
    let fmu = open(which, "whole");
    let inst = fmu.instantiate("whole", false, true).unwrap();
    if changed {
        let (name, value) = parameter(which);
        set_ok(&inst, vr(&fmu, name), value);
    }
    start(&inst);
    let (t, first) = run_signals(which, &fmu, &inst, 0.0, H, BEFORE);
    let state = inst.get_fmu_state().unwrap();
    let bytes = inst.serialize_fmu_state(&state).unwrap();
    let (_, second) = run_signals(which, &fmu, &inst, t, H, AFTER);
    (first, second, bytes)
}

/// The child processes (a no-op in the normal test run): `STATE_CHILD=save` simulates and
/// writes the serialized state to `STATE_FILE`; `STATE_CHILD=save-early` sets the parameter
/// and writes the state before initialization; `STATE_CHILD=restore` reads it into a fresh
/// instance, continues and writes the output bits to `STATE_OUT`.
#[test]
fn child_process_entry() {
    let Ok(role) = std::env::var("STATE_CHILD") else {
        return;
    };
    let which = which_of(&std::env::var("STATE_WHICH").unwrap());
    let file = PathBuf::from(std::env::var("STATE_FILE").unwrap());
    let fmu = open(which, "child");
    let inst = fmu.instantiate("child", false, true).unwrap();
    match role.as_str() {
        "save" => {
            start(&inst);
            run_signals(which, &fmu, &inst, 0.0, H, BEFORE);
            let state = inst.get_fmu_state().unwrap();
            std::fs::write(&file, inst.serialize_fmu_state(&state).unwrap()).unwrap();
        }
        "save-early" => {
            let (name, value) = parameter(which);
            set_ok(&inst, vr(&fmu, name), value);
            let state = inst.get_fmu_state().unwrap();
            std::fs::write(&file, inst.serialize_fmu_state(&state).unwrap()).unwrap();
        }
        "restore" | "restore-early" => {
            let bytes = std::fs::read(&file).unwrap();
            let state = inst.deserialize_fmu_state(&bytes).unwrap();
            assert_eq!(inst.set_fmu_state(&state).unwrap(), Status::Ok);
            let out = if role == "restore" {
                // The state holds the time of the uninterrupted run.
                let t = steps_time(BEFORE);
                assert_eq!(
                    inst.get_real_status(StatusKind::LastSuccessfulTime),
                    (Status::Ok, t)
                );
                run_signals(which, &fmu, &inst, t, H, AFTER).1
            } else {
                start(&inst);
                run_signals(which, &fmu, &inst, 0.0, H, BEFORE + AFTER).1
            };
            write_bits(Path::new(&std::env::var("STATE_OUT").unwrap()), &out);
        }
        other => panic!("unknown STATE_CHILD {other}"),
    }
}

/// The time after `n` steps of `H` from 0, summed as the steps sum it.
fn steps_time(n: usize) -> f64 {
    (0..n).fold(0.0, |t, _| t + H)
}

fn child(role: &str, which: Which, file: &Path, out: &Path) {
    run_child(
        "child_process_entry",
        &[
            ("STATE_CHILD", role.to_owned()),
            ("STATE_WHICH", format!("{which:?}")),
            ("STATE_FILE", file.display().to_string()),
            ("STATE_OUT", out.display().to_string()),
        ],
    );
}

#[test]
fn a_state_saved_by_one_process_continues_bit_for_bit_in_another() {
    for which in Which::ALL {
        let dir = TempDir::new("state-files");
        let (file, out) = (dir.path().join("state.bin"), dir.path().join("out.bin"));
        let (_, second, bytes) = uninterrupted(which, false);

        child("save", which, &file, &out);
        let saved = std::fs::read(&file).unwrap();
        assert_eq!(
            saved, bytes,
            "{which:?}: two processes serialize the same run differently"
        );
        child("restore", which, &file, &out);
        let continued = read_bits(&out);
        assert_eq!(continued.len(), second.len());
        assert!(
            continued == second,
            "{which:?}: the restored process diverges from the uninterrupted run"
        );
        println!(
            "{which:?}: {} state bytes, {} output values identical across processes",
            saved.len(),
            continued.len()
        );
    }
}

#[test]
fn a_state_saved_before_initialization_carries_the_parameters_to_another_process() {
    for which in Which::ALL {
        let dir = TempDir::new("state-early");
        let (file, out) = (dir.path().join("state.bin"), dir.path().join("out.bin"));
        let (first, second, _) = uninterrupted(which, true);
        let (default_first, _, _) = uninterrupted(which, false);
        assert_ne!(first, default_first, "{which:?}: the parameter must matter");

        child("save-early", which, &file, &out);
        child("restore-early", which, &file, &out);
        let whole: Vec<u64> = first.into_iter().chain(second).collect();
        assert!(
            read_bits(&out) == whole,
            "{which:?}: the parameters did not travel with the state"
        );
    }
}

/// Every Real (outputs and the rest) of `inst`.
fn all_reals(fmu: &Fmu) -> Vec<u32> {
    fmu.model_description()
        .model_variables
        .iter()
        .filter(|v| matches!(v.kind, model_description::VariableKind::Real { .. }))
        .map(|v| v.value_reference)
        .collect()
}

/// Deserializes `bad` into `inst`: it must be refused with fmi2Error and a logged message,
/// with the values unchanged. Returns false when it was accepted instead (the state is freed).
fn refused(inst: &Instance, bad: &[u8], reals: &[u32], now: &[u64], label: &str) -> bool {
    match inst.deserialize_fmu_state(bad) {
        Err(ImportError::CallFailed {
            status: Status::Error,
            ..
        }) => {
            let log = inst.take_log();
            expect_logged(&log, Status::Error, "fmi2DeSerializeFMUstate", &[]);
            assert_eq!(
                bits(&get_all(inst, reals)),
                now,
                "{label}: the values changed"
            );
            true
        }
        Err(e) => panic!("{label}: {e}"),
        Ok(state) => {
            drop(state);
            false
        }
    }
}

#[test]
fn truncated_flipped_and_rechecksummed_states_are_refused_or_harmless() {
    for which in Which::ALL {
        let fmu = open(which, "hostile-state");
        let reals = all_reals(&fmu);
        let inst = initialized(&fmu, "target");
        let (t, _) = run_signals(which, &fmu, &inst, 0.0, H, 10);
        let good = inst.get_fmu_state().unwrap();
        let bytes = inst.serialize_fmu_state(&good).unwrap();
        let now = bits(&get_all(&inst, &reals));
        let (_, expected) = run_signals(which, &fmu, &inst, t, H, 10);
        assert_eq!(inst.set_fmu_state(&good).unwrap(), Status::Ok);
        let scratch = fmu.instantiate("scratch", false, true).unwrap();

        let mut refusals = 0;
        // Every truncation.
        for n in 0..bytes.len() {
            assert!(refused(
                &inst,
                &bytes[..n],
                &reals,
                &now,
                &format!("truncated to {n}")
            ));
            refusals += 1;
        }
        // Every single-bit flip: the checksum catches it.
        for k in 0..bytes.len() {
            for bit in 0..8 {
                let mut bad = bytes.clone();
                bad[k] ^= 1 << bit;
                assert!(refused(
                    &inst,
                    &bad,
                    &reals,
                    &now,
                    &format!("bit {bit} of byte {k}")
                ));
                refusals += 1;
            }
        }
        // Every byte inverted under a recomputed checksum: refused by the parser, or accepted
        // as a state that, restored in another instance, reads finite or is refused there.
        // Also NaN and infinity written over every 8 bytes (where a Real may sit).
        let mut accepted = 0;
        let n = bytes.len() - 8;
        let nan = f64::NAN.to_le_bytes();
        let inf = f64::NEG_INFINITY.to_le_bytes();
        for case in 0..3 * n {
            let k = case % n;
            let mut bad = bytes.clone();
            match case / n {
                0 => bad[k] = !bad[k],
                1 if k + 8 <= n => bad[k..k + 8].copy_from_slice(&nan),
                2 if k + 8 <= n => bad[k..k + 8].copy_from_slice(&inf),
                _ => continue,
            }
            reseal(&mut bad);
            if refused(&inst, &bad, &reals, &now, &format!("resealed case {case}")) {
                refusals += 1;
                continue;
            }
            accepted += 1;
            let state = scratch.deserialize_fmu_state(&bad).unwrap();
            assert_eq!(scratch.set_fmu_state(&state).unwrap(), Status::Ok);
            let mut values = vec![f64::NAN; reals.len()];
            let s = scratch.get_real(&reals, &mut values).unwrap();
            let log = scratch.take_log();
            match s {
                Status::Ok => assert!(
                    values.iter().all(|x| x.is_finite()),
                    "{which:?}: resealed case {case} gives non-finite values {values:?}"
                ),
                Status::Error => expect_logged(&log, Status::Error, "fmi2GetReal", &[]),
                other => panic!("{which:?}: resealed case {case}: fmi2GetReal returned {other:?}"),
            }
            let _ = scratch.reset();
            scratch.take_log();
        }
        // The instance is in the error state after the refusals; the state it had restores
        // it, and it continues as if nothing had happened.
        assert_eq!(inst.set_fmu_state(&good).unwrap(), Status::Ok);
        assert_eq!(bits(&get_all(&inst, &reals)), now);
        let (_, after) = run_signals(which, &fmu, &inst, t, H, 10);
        assert!(
            after == expected,
            "{which:?}: continues differently after the refusals"
        );
        println!(
            "{which:?}: {} state bytes; {refusals} hostile byte strings refused, {accepted} re-checksummed ones accepted (finite or refused on use)",
            bytes.len()
        );
    }
}
