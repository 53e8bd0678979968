//! Memory per instance (figures; asserts nothing): the heap bytes one initialised instance of
//! each FMU in `dist/` holds (`Co-Simulation` after one 1 ms `fmi2DoStep`, `Model Exchange` in
//! continuous-time mode), as glibc's allocator counts them (`mallinfo2`: the FMU's library and
//! the host share it), the mean over `-n` live instances; what `fmi2FreeInstance` gives back;
//! and whether the heap stays flat over many instantiate–step–free cycles (the life of a study
//! worker that makes a fresh instance per case). It runs itself again with glibc's per-thread
//! cache off (`GLIBC_TUNABLES=glibc.malloc.tcache_count=0`), whose freed-but-cached blocks
//! count as in use.
//!
//! `cargo run --release -p cosim --bin bench_memory -- [-n INSTANCES] [--cycles N]`

use std::path::Path;

use fmi_import::ffi::fmi2Component;
use fmi_import::{Callbacks, Fmu};

#[path = "common/raw2.rs"]
mod raw2;

/// The environment setting that turns glibc's per-thread cache off.
const NO_TCACHE: &str = "glibc.malloc.tcache_count=0";

fn main() -> std::process::ExitCode {
    if std::env::var("GLIBC_TUNABLES").map_or(true, |v| !v.contains(NO_TCACHE)) {
        let status = std::env::current_exe().and_then(|exe| {
            std::process::Command::new(exe)
                .args(std::env::args_os().skip(1))
                .env("GLIBC_TUNABLES", NO_TCACHE)
                .status()
        });
        return match status {
            Ok(s) if s.success() => std::process::ExitCode::SUCCESS,
            Ok(_) => std::process::ExitCode::from(1),
            Err(e) => {
                eprintln!("bench_memory: cannot run itself again: {e}");
                std::process::ExitCode::from(1)
            }
        };
    }
    match bench() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("bench_memory: {message}");
            std::process::ExitCode::from(1)
        }
    }
}

/// Bytes of the heap in use (allocated chunks, small and mapped), or `None` where glibc's
/// `mallinfo2` is not available.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
fn heap_in_use() -> Option<usize> {
    /// glibc's `struct mallinfo2` (glibc ≥ 2.33).
    #[repr(C)]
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
    unsafe extern "C" {
        fn mallinfo2() -> Mallinfo2;
    }
    // SAFETY: glibc's function, no arguments, returns a plain struct.
    let m = unsafe { mallinfo2() };
    Some(m.uordblks + m.hblkhd)
}

#[cfg(not(all(target_os = "linux", target_env = "gnu")))]
fn heap_in_use() -> Option<usize> {
    None
}

/// An FMU in `dist/` opened for raw FMI 2.0 calls.
struct Archive {
    fmu: Fmu,
    _dir: cosim::TempDir,
}

impl Archive {
    fn open(path: &Path) -> Result<Archive, String> {
        let dir = cosim::TempDir::new("bench-memory").map_err(|e| e.to_string())?;
        let fmu = Fmu::open(path, dir.path()).map_err(|e| format!("{}: {e}", path.display()))?;
        Ok(Archive { fmu, _dir: dir })
    }
}

/// One initialised instance: CS after a 1 ms step, ME in continuous-time mode.
fn instance(a: &Archive, cb: &Callbacks, me: bool) -> Result<fmi2Component, String> {
    let c = raw2::initialised(&a.fmu, cb, c"memory", me)?;
    if !me {
        // SAFETY: an initialised co-simulation instance of this library.
        raw2::ok(
            unsafe { (a.fmu.raw().fmi2DoStep)(c, 0.0, 1e-3, 1) },
            "fmi2DoStep",
        )?;
    }
    Ok(c)
}

fn free(a: &Archive, c: fmi2Component) {
    // SAFETY: an instance this archive's library made, freed once.
    unsafe { (a.fmu.raw().fmi2FreeInstance)(c) }
}

fn bench() -> Result<(), String> {
    let (mut n, mut cycles) = (200usize, 10_000usize);
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        let mut number = |what: &str| -> Result<usize, String> {
            args.next()
                .and_then(|v| v.parse().ok())
                .filter(|v| *v > 0)
                .ok_or_else(|| format!("{what} takes a positive count"))
        };
        match arg.as_str() {
            "-n" => n = number("-n")?,
            "--cycles" => cycles = number("--cycles")?,
            other => return Err(format!("unknown argument {other:?}")),
        }
    }
    if heap_in_use().is_none() {
        return Err("heap figures need glibc's mallinfo2 (Linux)".into());
    }
    let heap = || heap_in_use().unwrap_or(0) as f64;
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    println!(
        "heap bytes per initialised instance (mean of {n} live ones), given back by \
         fmi2FreeInstance, and the heap's growth over {cycles} instantiate-step-free cycles"
    );
    println!(
        "{:<28} {:>10} {:>12} {:>14} {:>16}",
        "FMU", "interface", "bytes/inst", "left after free", "growth/cycle"
    );
    for name in [
        "HydraulicServo",
        "JointSpaceController",
        "StewartPlatform",
        "StewartController",
    ] {
        let a = Archive::open(&root.join(format!("dist/{name}.fmu")))?;
        let cb = Callbacks::new();
        for me in [false, true] {
            // Warm up (the library's first allocations, the allocator's arenas).
            free(&a, instance(&a, &cb, me)?);
            let before = heap();
            let live: Vec<fmi2Component> = (0..n)
                .map(|_| instance(&a, &cb, me))
                .collect::<Result<_, _>>()?;
            let held = heap() - before;
            for c in live {
                free(&a, c);
            }
            let left = heap() - before;
            // Cycles: the first tenth settles the allocator, the rest is measured.
            let settle = cycles / 10;
            for _ in 0..settle {
                free(&a, instance(&a, &cb, me)?);
            }
            let start = heap();
            for _ in settle..cycles {
                free(&a, instance(&a, &cb, me)?);
            }
            let growth = (heap() - start) / (cycles - settle) as f64;
            println!(
                "{:<28} {:>10} {:>12.0} {:>14.0} {:>16.2}",
                name,
                if me { "ME" } else { "CS" },
                held / n as f64,
                left,
                growth
            );
        }
    }
    Ok(())
}
