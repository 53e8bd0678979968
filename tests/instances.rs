//! Many instances of each of the four FMUs in one process: 50 side by side with different parameters,
//! stepped interleaved, and 4 threads × 6 instances of one loaded library stepping at the same
//! time. Proves the instances are independent: each reproduces, bit for bit, a run of a lone
//! instance with its parameter, and different parameters give different results.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use std::sync::{Arc, Barrier};

use common::*;

const H: f64 = 1e-3;
const STEPS: usize = 40;

/// An initialized instance with parameter value `k`.
fn instance(which: Which, fmu: &Fmu, k: usize, name: &str) -> Instance {
    let inst = fmu.instantiate(name, false, true).unwrap();
    // The parameter each instance gets its own value of ([`Which::parameter`]).
    let (p, value) = which.parameter(k);
    set_ok(&inst, vr(fmu, p), value);
    start(&inst);
    inst
}

/// Runs the instances interleaved, one step of each in turn; the output bits of each.
fn interleaved(which: Which, fmu: &Fmu, instances: &[Instance]) -> Vec<Vec<u64>> {
    let mut out = vec![vec![]; instances.len()];
    let mut t = 0.0;
    for _ in 0..STEPS {
        for (inst, bits) in instances.iter().zip(&mut out) {
            bits.extend(run_signals(which, fmu, inst, t, H, 1).1);
        }
        t += H;
    }
    out
}

/// The output bits of a lone instance with parameter value `k`, in its own copy of the library.
fn alone(which: Which, k: usize) -> Vec<u64> {
    let fmu = open(which, "alone");
    let inst = instance(which, &fmu, k, "alone");
    run_signals(which, &fmu, &inst, 0.0, H, STEPS).1
}

#[test]
fn fifty_instances_side_by_side_are_independent() {
    const N: usize = 50;
    for which in Which::ALL {
        let fmu = open(which, "fifty");
        let instances: Vec<Instance> = (0..N)
            .map(|k| instance(which, &fmu, k, &format!("side-{k}")))
            .collect();
        let runs = interleaved(which, &fmu, &instances);
        for inst in &instances {
            assert!(
                inst.log().iter().all(|r| r.instance_name == inst.name()),
                "{which:?}: a message went astray"
            );
        }
        // Each against a lone run in this library (after the others were freed), and three
        // against a lone run in a fresh copy of the library.
        drop(instances);
        for (k, run) in runs.iter().enumerate() {
            let inst = instance(which, &fmu, k, "lone");
            let lone = run_signals(which, &fmu, &inst, 0.0, H, STEPS).1;
            assert!(
                *run == lone,
                "{which:?}: instance {k} differs from a lone run"
            );
        }
        for k in [0, N / 2, N - 1] {
            assert!(
                runs[k] == alone(which, k),
                "{which:?}: instance {k} differs from a lone run in another copy"
            );
        }
        for k in 1..N {
            assert_ne!(
                runs[k],
                runs[k - 1],
                "{which:?}: instances {k} and {} gave the same run",
                k - 1
            );
        }
        println!(
            "{which:?}: {N} instances side by side, {STEPS} steps each, bit-identical to lone runs"
        );
    }
}

#[test]
fn instances_on_four_threads_at_once_are_independent() {
    const THREADS: usize = 4;
    const PER_THREAD: usize = 6;
    for which in Which::ALL {
        let loaded = open(which, "threads");
        let fmu: Fmu = loaded.fmu.clone();
        let barrier = Arc::new(Barrier::new(THREADS));
        let handles: Vec<_> = (0..THREADS)
            .map(|thread| {
                let (fmu, barrier) = (fmu.clone(), Arc::clone(&barrier));
                std::thread::spawn(move || {
                    let ks: Vec<usize> = (0..PER_THREAD).map(|j| thread * PER_THREAD + j).collect();
                    barrier.wait();
                    let instances: Vec<Instance> = ks
                        .iter()
                        .map(|&k| instance(which, &fmu, k, &format!("thread-{thread}-{k}")))
                        .collect();
                    let runs = interleaved(which, &fmu, &instances);
                    ks.into_iter().zip(runs).collect::<Vec<_>>()
                })
            })
            .collect();
        let mut results: Vec<(usize, Vec<u64>)> = handles
            .into_iter()
            .flat_map(|h| h.join().unwrap())
            .collect();
        results.sort_by_key(|r| r.0);
        assert_eq!(results.len(), THREADS * PER_THREAD);
        // The same parameter on one thread alone, in this very library, gives the same bits.
        let lone: Vec<Vec<u64>> = (0..THREADS * PER_THREAD)
            .map(|k| {
                let inst = instance(which, &fmu, k, "lone");
                run_signals(which, &fmu, &inst, 0.0, H, STEPS).1
            })
            .collect();
        for (k, bits) in &results {
            assert!(
                *bits == lone[*k],
                "{which:?}: instance {k} on a thread differs from a lone run"
            );
        }
        println!("{which:?}: {THREADS} threads × {PER_THREAD} instances at once, bit-identical to lone runs");
        drop(loaded);
    }
}
