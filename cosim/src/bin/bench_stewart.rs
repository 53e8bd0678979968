//! Benchmark of the Stewart loop (figures; asserts nothing about time): the combined motion of
//! `stewart.md` (scenarios/stewart_combined.toml, 1 s at 1 ms) with the Rust master, its cost
//! relative to the 1-dof Fig. 8 loop (scenarios/fig8.toml) in the same process (runs
//! interleaved), the split per FMU, the controller's doStep alone, and the harness's scipy
//! platform coupled to the same law (`python/bench_stewart.py`), timed in the same run.
//!
//! `cargo run --release -p cosim --bin bench_stewart -- [-n RUNS] [--no-scipy]`
//!
//! Aims (stewart.md's issue): ≤ 25 ms per simulated second, ≤ 6× the 1-dof run, controller
//! doStep < 5 µs.

use std::path::Path;
use std::process::Command;
use std::time::Duration;

use cosim::{Progress, RunOptions, RunResult, Scenario};

fn main() -> std::process::ExitCode {
    match bench() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("bench_stewart: {message}");
            std::process::ExitCode::from(1)
        }
    }
}

fn run(scenario: &Scenario) -> Result<RunResult, String> {
    let options = RunOptions {
        progress: Progress::Never,
        timing: cosim::Timing::PerCall,
        ..RunOptions::default()
    };
    let sim = scenario.instantiate().map_err(|e| e.to_string())?;
    sim.run(&scenario.experiment, &options)
        .map_err(|e| e.to_string())
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// `"key": number` of a JSON line.
fn json_number(s: &str, key: &str) -> Option<f64> {
    let pat = format!("\"{key}\":");
    let rest = s[s.find(&pat)? + pat.len()..].trim_start();
    let end = rest
        .find(|c: char| !(c.is_ascii_digit() || "+-.eE".contains(c)))
        .unwrap_or(rest.len());
    rest[..end].parse().ok()
}

fn bench() -> Result<(), String> {
    let mut runs = 9usize;
    let mut scipy = true;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "-n" => {
                runs = args
                    .next()
                    .and_then(|v| v.parse().ok())
                    .filter(|&n| n > 0)
                    .ok_or("-n needs a positive integer")?
            }
            "--no-scipy" => scipy = false,
            other => {
                return Err(format!(
                    "unknown argument {other:?}; usage: bench_stewart [-n RUNS] [--no-scipy]"
                ))
            }
        }
    }
    let stewart =
        Scenario::load(Path::new("scenarios/stewart_combined.toml")).map_err(|e| e.to_string())?;
    let fig8 = Scenario::load(Path::new("scenarios/fig8.toml")).map_err(|e| e.to_string())?;
    let (mut s_walls, mut f_walls, mut ratios) = (Vec::new(), Vec::new(), Vec::new());
    let mut last = None;
    for _ in 0..runs {
        let f = run(&fig8)?.stats.simulation.as_secs_f64();
        let r = run(&stewart)?;
        let s = r.stats.simulation.as_secs_f64();
        f_walls.push(f);
        s_walls.push(s);
        ratios.push(s / f);
        last = Some(r);
    }
    let r = last.ok_or("no run")?;
    let (s_med, f_med) = (median(&mut s_walls), median(&mut f_walls));
    println!(
        "Stewart combined motion, 1 s at 1 ms, Rust master ({runs} runs interleaved with Fig. 8):"
    );
    println!(
        "  loop: median {:.2} ms per simulated second (best {:.2} ms; real-time factor {:.0}); aim ≤ 25 ms: {}",
        s_med * 1e3,
        s_walls[0] * 1e3,
        1.0 / s_med,
        if s_med <= 25e-3 { "MET" } else { "NOT MET" }
    );
    let split: Vec<String> = r
        .stats
        .per_slave
        .iter()
        .map(|t| {
            let per = |d: Duration| d.as_secs_f64() * 1e6 / r.stats.steps.max(1) as f64;
            format!(
                "{} doStep {:.2} µs + get/set {:.2} µs per step",
                t.slave,
                per(t.do_step),
                per(t.get_set)
            )
        })
        .collect();
    println!("  split (last run): {}", split.join(", "));
    let ctrl = r
        .stats
        .per_slave
        .iter()
        .find(|t| t.slave == cosim::CONTROLLER)
        .map(|t| t.do_step.as_secs_f64() * 1e6 / r.stats.steps.max(1) as f64);
    if let Some(c) = ctrl {
        println!(
            "  controller doStep: {c:.2} µs; aim < 5 µs: {}",
            if c < 5.0 { "MET" } else { "NOT MET" }
        );
    }
    let ratio = median(&mut ratios);
    println!(
        "  Fig. 8 (1-dof) in the same runs: median {:.2} ms per simulated second; Stewart / Fig. 8 = {ratio:.2}× (median of the paired runs); aim ≤ 6×: {}",
        f_med * 1e3,
        if ratio <= 6.0 { "MET" } else { "NOT MET" }
    );
    if !scipy {
        println!("  scipy: skipped (--no-scipy)");
        return Ok(());
    }
    let python = Path::new(".venv/bin/python");
    if !python.exists() {
        println!("  scipy: skipped (.venv/bin/python is missing; run scripts/venv.sh)");
        return Ok(());
    }
    let out = Command::new(python)
        .args(["python/bench_stewart.py", "--json"])
        .output()
        .map_err(|e| e.to_string())?;
    if !out.status.success() {
        return Err(format!(
            "python/bench_stewart.py failed: {}",
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    let line = String::from_utf8_lossy(&out.stdout);
    let wall = json_number(&line, "wall_per_simulated_s")
        .ok_or("no wall_per_simulated_s from bench_stewart.py")?;
    let rust_after = run(&stewart)?.stats.simulation.as_secs_f64();
    println!(
        "  scipy platform (Radau, the FMU's tolerances) + StewartController.fmu through fmpy: {:.0} ms per simulated second; \
         Rust right after: {:.2} ms; ratio {:.0}×",
        wall * 1e3,
        rust_after * 1e3,
        wall / rust_after
    );
    Ok(())
}
