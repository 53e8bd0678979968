//! The real-time figure (figures; asserts nothing about time): the distribution of each FMU's
//! `fmi2DoStep` wall time at the scenario's 1 ms communication step over 60 simulated seconds
//! of the Fig. 8 loop (scenarios/fig8.toml: the move, then the hold) and of the Stewart
//! showcase (scenarios/stewart_showcase.toml: the sines), run by the Rust master on the
//! archives in dist/: median, p99, p99.99 and the worst, with the times of the five worst
//! steps (what a hardware-in-the-loop deadline has to hold) and, for the plant, its
//! integrator's steps and rejected steps within each (from its `solver_steps` and
//! `solver_rejected`, recorded at every communication point outside the timed calls).
//!
//! With `--fixed-steps N` the plants take N equal steps per communication step instead of
//! error control (their `fixed_steps` parameter: bounded work for hardware-in-the-loop). With
//! `--dist DIR` the archives are DIR's (a baseline's, e.g. one `scripts/bench.sh` built); an
//! archive whose plant has no `solver_*` counters is timed without them.
//!
//! `cargo run --release -p cosim --bin bench_realtime -- [--stop SECONDS] [--fixed-steps N] [--dist DIR]`

use std::path::Path;
use std::time::Duration;

use cosim::{Progress, RunOptions, Scenario, Timing};

fn main() -> std::process::ExitCode {
    match bench() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("bench_realtime: {message}");
            std::process::ExitCode::from(1)
        }
    }
}

/// The value below which a fraction `q` of the sorted `v` lies (nearest rank).
fn quantile(sorted: &[Duration], q: f64) -> Duration {
    let rank = ((q * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
    sorted[rank - 1]
}

/// The plant's integrator counters recorded beside the timing.
const COUNTERS: [&str; 2] = ["solver_steps", "solver_rejected"];

/// Does the scenario's plant declare the counters?
fn has_counters(scenario: &Scenario) -> Result<bool, String> {
    let plant = scenario
        .component("plant")
        .ok_or("the scenario has no instance \"plant\"")?;
    let tmp = cosim::TempDir::new("bench-realtime").map_err(|e| e.to_string())?;
    let fmu = fmi_import::Fmu::open(&plant.fmu, tmp.path()).map_err(|e| e.to_string())?;
    Ok(COUNTERS.iter().all(|c| fmu.value_reference(c).is_ok()))
}

fn micros(d: Duration) -> f64 {
    d.as_secs_f64() * 1e6
}

fn bench() -> Result<(), String> {
    let mut stop = 60.0;
    let mut fixed_steps = 0;
    let mut dist = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--stop" => {
                stop = args
                    .next()
                    .and_then(|v| v.parse().ok())
                    .filter(|v: &f64| *v > 0.0)
                    .ok_or("--stop needs a positive number of seconds")?
            }
            "--fixed-steps" => {
                fixed_steps = args
                    .next()
                    .and_then(|v| v.parse().ok())
                    .ok_or("--fixed-steps needs a count (0: error control)")?
            }
            "--dist" => dist = Some(args.next().ok_or("--dist needs a folder")?),
            other => {
                return Err(format!(
                    "unknown argument {other:?} (--stop SECONDS, --fixed-steps N, --dist DIR)"
                ))
            }
        }
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    for file in ["fig8.toml", "stewart_showcase.toml"] {
        let path = root.join("scenarios").join(file);
        let mut scenario = Scenario::load(&path).map_err(|e| e.to_string())?;
        scenario.experiment.stop = stop;
        if let Some(dir) = &dist {
            for c in &mut scenario.components {
                let name = c.fmu.file_name().ok_or("an FMU path without a file name")?;
                c.fmu = Path::new(dir).join(name);
            }
        }
        if fixed_steps > 0 {
            let plant = scenario
                .components
                .iter_mut()
                .find(|c| c.name == "plant")
                .ok_or("the scenario has no instance \"plant\"")?;
            plant.parameters.push(cosim::Parameter {
                name: "fixed_steps".into(),
                value: cosim::Value::Integer(fixed_steps),
                at: cosim::Location { line: 0, column: 0 },
            });
        }
        // The plant's counters at every communication point (read after the timed doStep).
        let counted = has_counters(&scenario)?;
        for counter in COUNTERS.iter().filter(|_| counted) {
            scenario.outputs.push(cosim::Located {
                value: cosim::VarRef::new("plant", counter),
                at: cosim::Location { line: 0, column: 0 },
            });
        }
        let options = RunOptions {
            progress: Progress::Never,
            timing: Timing::PerStep,
            ..RunOptions::default()
        };
        let sim = scenario.instantiate().map_err(|e| e.to_string())?;
        let result = sim
            .run(&scenario.experiment, &options)
            .map_err(|e| e.to_string())?;
        let h = scenario.experiment.step;
        println!(
            "{file}: {stop} s simulated at a {} ms step ({}), {} communication steps, loop {:.3} s",
            h * 1e3,
            if fixed_steps > 0 {
                format!("the plant's fixed_steps = {fixed_steps}")
            } else {
                "error control".to_owned()
            },
            result.stats.steps,
            result.stats.simulation.as_secs_f64()
        );
        let counters = COUNTERS.map(|c| result.recording.column(c));
        for timing in &result.stats.per_slave {
            if timing.steps.is_empty() {
                continue;
            }
            let mut sorted = timing.steps.clone();
            sorted.sort();
            let mut worst: Vec<(usize, Duration)> =
                timing.steps.iter().copied().enumerate().collect();
            worst.sort_by_key(|w| std::cmp::Reverse(w.1));
            let work = |k: usize| -> Option<String> {
                let [Some(steps), Some(rejected)] = counters else {
                    return None;
                };
                if timing.slave != "plant" {
                    return None;
                }
                let [steps, rejected] = [steps, rejected].map(|c| c[k + 1] - c[k]);
                Some(format!(" ({steps} steps, {rejected} rejected)"))
            };
            let at: Vec<String> = worst
                .iter()
                .take(5)
                .map(|&(k, d)| {
                    let t = k as f64 * h;
                    let work = work(k).unwrap_or_default();
                    format!("{:.1} µs at t = {t:.3} s{work}", micros(d))
                })
                .collect();
            println!(
                "  {:<10} fmi2DoStep median {:7.2} µs, p99 {:7.2} µs, p99.99 {:7.2} µs, max {:7.2} µs ({:.1}% of the step); worst: {}",
                timing.slave,
                micros(quantile(&sorted, 0.5)),
                micros(quantile(&sorted, 0.99)),
                micros(quantile(&sorted, 0.9999)),
                micros(sorted[sorted.len() - 1]),
                100.0 * sorted[sorted.len() - 1].as_secs_f64() / h,
                at.join(", ")
            );
        }
    }
    Ok(())
}
