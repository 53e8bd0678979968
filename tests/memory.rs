//! 1,000 instantiate / simulate / free cycles of each of the four FMUs leave no growth in memory: the heap
//! in use (glibc `mallinfo2`; the FMU libraries use the same system malloc) and the resident
//! set (`/proc/self/statm`) are measured after a warm-up and after the cycles. Each cycle
//! initializes, steps, reads, takes, serializes, deserializes and frees FMU states and logs
//! (a refused call), so every allocation path of a run is exercised. The test re-runs itself
//! in a child process with glibc's per-thread cache off (`GLIBC_TUNABLES=
//! glibc.malloc.tcache_count=0`), whose freed-but-cached blocks count as in use and would
//! hide a small leak in noise; it is the only test of this binary, so nothing else allocates.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use common::*;

/// glibc's `struct mallinfo2` (glibc ≥ 2.33).
#[repr(C)]
#[derive(Debug)]
struct Mallinfo2 {
    arena: usize,
    ordblks: usize,
    smblks: usize,
    hblks: usize,
    hblkhd: usize,
    usmblks: usize,
    fsmblks: usize,
    uordblks: usize,
    fordblks: usize,
    keepcost: usize,
}

extern "C" {
    fn mallinfo2() -> Mallinfo2;
}

/// Bytes of heap in use: allocated small blocks plus mmapped large ones.
fn heap_in_use() -> usize {
    // SAFETY: no arguments; reads the allocator's statistics.
    let m = unsafe { mallinfo2() };
    m.uordblks + m.hblkhd
}

/// Resident set size in bytes.
fn rss() -> usize {
    let statm = std::fs::read_to_string("/proc/self/statm").unwrap();
    let pages: usize = statm.split_whitespace().nth(1).unwrap().parse().unwrap();
    pages * 4096
}

/// One full life of an instance.
fn cycle(which: Which, fmu: &Fmu, k: usize) {
    let inst = fmu.instantiate(&format!("cycle-{k}"), false, true).unwrap();
    start(&inst);
    let (t, _) = run_signals(which, fmu, &inst, 0.0, 1e-3, 5);
    let state = inst.get_fmu_state().unwrap();
    let bytes = inst.serialize_fmu_state(&state).unwrap();
    let copy = inst.deserialize_fmu_state(&bytes).unwrap();
    assert_eq!(inst.set_fmu_state(&copy).unwrap(), Status::Ok);
    drop(copy);
    run_signals(which, fmu, &inst, t, 1e-3, 2);
    // A refused call: an error message through the logger, then a reset.
    assert_eq!(inst.do_step(-1.0, 1e-3, true), Status::Error);
    assert_eq!(inst.reset(), Status::Ok);
    drop(state);
    drop(inst);
}

#[test]
fn a_thousand_instance_lives_do_not_grow_the_heap() {
    let cycles: usize = std::env::var("MEMORY_CYCLES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1000);
    const WARM_UP: usize = 100;
    if std::env::var_os("MEMORY_CHILD").is_none() {
        let out = run_child(
            "a_thousand_instance_lives_do_not_grow_the_heap",
            &[
                ("MEMORY_CHILD", "1".to_owned()),
                ("GLIBC_TUNABLES", "glibc.malloc.tcache_count=0".to_owned()),
            ],
        );
        for line in out.lines().filter(|l| l.contains("cycles")) {
            println!("{line}");
        }
        return;
    }
    for which in Which::ALL {
        let fmu = open(which, "memory");
        for k in 0..WARM_UP {
            cycle(which, &fmu, k);
        }
        let (heap_before, rss_before) = (heap_in_use(), rss());
        let clock = std::time::Instant::now();
        let mut trace = vec![];
        for k in 0..cycles {
            cycle(which, &fmu, k);
            if k % 100 == 99 {
                trace.push(heap_in_use() as i64 - heap_before as i64);
            }
        }
        println!("{which:?}: heap growth after every 100 cycles: {trace:?}");
        let seconds = clock.elapsed().as_secs_f64();
        let (heap_after, rss_after) = (heap_in_use(), rss());
        println!(
            "{which:?}: {cycles} cycles in {seconds:.2} s; heap in use {heap_before} -> {heap_after} bytes ({:+}), RSS {rss_before} -> {rss_after} bytes ({:+})",
            heap_after as i64 - heap_before as i64,
            rss_after as i64 - rss_before as i64
        );
        // A leak of even one smallest block (32 bytes) per cycle would be ≥ 32 kB here.
        assert!(
            heap_after <= heap_before + 4 * 1024,
            "{which:?}: the heap grew by {} bytes over {cycles} cycles",
            heap_after - heap_before
        );
        assert!(
            rss_after <= rss_before + 128 * 1024,
            "{which:?}: the resident set grew by {} bytes over {cycles} cycles",
            rss_after - rss_before
        );
    }
}
