//! Benchmark: the Fig. 8 closed loop N times (wall time per simulated second, split per
//! FMU), the same loop with both FMUs as Model Exchange (integrated by cosim: its ratio to
//! the co-simulation loop), then the controller alone (`fmi2SetReal(x_p, v_p)` + `fmi2GetReal(i_v)` +
//! `fmi2DoStep`, ns per call). Prints figures; asserts nothing about time.
//!
//! `cargo run --release -p cosim --bin bench_closed_loop -- [SCENARIO] [-n N] [--calls M]`
//! (default `scenarios/fig8.toml`, N = 5, M = 200000).

use std::path::PathBuf;
use std::time::{Duration, Instant};

use cosim::{Progress, RunOptions, Scenario, Slave, CONTROLLER};

fn usage(message: &str) -> Result<(), String> {
    Err(format!(
        "{message}\nusage: bench_closed_loop [SCENARIO] [-n RUNS] [--calls CONTROLLER_CALLS]"
    ))
}

fn main() -> std::process::ExitCode {
    match bench() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("bench_closed_loop: {message}");
            std::process::ExitCode::from(1)
        }
    }
}

fn bench() -> Result<(), String> {
    let mut scenario_path = PathBuf::from("scenarios/fig8.toml");
    let mut runs: u32 = 5;
    let mut calls: u64 = 200_000;
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "-n" => match args.next().and_then(|v| v.parse().ok()) {
                Some(n) if n > 0 => runs = n,
                _ => return usage("-n needs a positive integer"),
            },
            "--calls" => match args.next().and_then(|v| v.parse().ok()) {
                Some(n) if n > 0 => calls = n,
                _ => return usage("--calls needs a positive integer"),
            },
            "-h" | "--help" => return usage("benchmark of the closed loop"),
            a if a.starts_with('-') => return usage(&format!("unknown option {a:?}")),
            a => scenario_path = PathBuf::from(a),
        }
    }
    let scenario = Scenario::load(&scenario_path).map_err(|e| e.to_string())?;
    let span = scenario.experiment.stop - scenario.experiment.start;
    let steps = (span / scenario.experiment.step).round();
    println!(
        "closed loop: {} ({span} s simulated, step {} s, {steps} steps), {runs} runs",
        scenario_path.display(),
        scenario.experiment.step
    );
    let options = RunOptions {
        progress: Progress::Never,
        // The split per FMU includes its get/set calls.
        timing: cosim::Timing::PerCall,
        ..RunOptions::default()
    };
    let mut best = Duration::MAX;
    let mut total = Duration::ZERO;
    for run in 1..=runs {
        let setup = Instant::now();
        let sim = scenario.instantiate().map_err(|e| e.to_string())?;
        let setup = setup.elapsed();
        let result = sim
            .run(&scenario.experiment, &options)
            .map_err(|e| e.to_string())?;
        let s = &result.stats;
        let wall = s.simulation;
        best = best.min(wall);
        total += wall;
        let split: Vec<String> = s
            .per_slave
            .iter()
            .map(|t| {
                format!(
                    "{} doStep {:.1} ms + get/set {:.1} ms",
                    t.slave,
                    t.do_step.as_secs_f64() * 1e3,
                    t.get_set.as_secs_f64() * 1e3
                )
            })
            .collect();
        let fmus: Duration = s.per_slave.iter().map(|t| t.do_step + t.get_set).sum();
        println!(
            "run {run}: loop {:.1} ms = {:.4} s wall per simulated s (real-time factor {:.1}x faster than real time); \
             unpack+load+instantiate {:.1} ms, init {:.2} ms; {}; master overhead {:.1} ms",
            wall.as_secs_f64() * 1e3,
            wall.as_secs_f64() / span,
            span / wall.as_secs_f64(),
            setup.as_secs_f64() * 1e3,
            s.initialization.as_secs_f64() * 1e3,
            split.join(", "),
            wall.saturating_sub(fmus).as_secs_f64() * 1e3,
        );
    }
    let mean = total / runs;
    println!(
        "closed loop: best {:.4} s, mean {:.4} s wall per simulated s; {:.2} µs per communication step (best)",
        best.as_secs_f64() / span,
        mean.as_secs_f64() / span,
        best.as_secs_f64() * 1e6 / steps.max(1.0)
    );

    // The same loop with every FMU as Model Exchange: one ODE integrated by cosim, no
    // communication delay. Same scenario, same run: the ratio is the figure.
    let mut me = scenario.clone();
    for c in &mut me.components {
        c.interface = cosim::Interface::ModelExchange;
    }
    let mut me_best = Duration::MAX;
    let mut counters = None;
    for _ in 0..runs {
        let result = me
            .instantiate()
            .and_then(|sim| sim.run(&me.experiment, &options))
            .map_err(|e| e.to_string())?;
        me_best = me_best.min(result.stats.simulation);
        counters = result.stats.model_exchange;
    }
    if let Some(c) = counters {
        let i = c.integrator;
        println!(
            "as Model Exchange: best {:.4} s wall per simulated s ({:.2}x the co-simulation loop's best); \
             per simulated s {:.0} steps ({:.0} rejected), {:.0} derivative evaluations, {:.0} Jacobians",
            me_best.as_secs_f64() / span,
            me_best.as_secs_f64() / best.as_secs_f64(),
            i.steps as f64 / span,
            i.rejected as f64 / span,
            i.rhs_evals as f64 / span,
            i.jacobians as f64 / span,
        );
    }

    // The controller alone: the per-step work of the controller in the closed loop.
    let component = scenario
        .component(CONTROLLER)
        .ok_or_else(|| format!("{} has no FMU named {CONTROLLER}", scenario_path.display()))?;
    let controller = Slave::open(CONTROLLER, &component.fmu).map_err(|e| e.to_string())?;
    for p in &component.parameters {
        controller
            .set(&p.name, &p.value)
            .map_err(|e| e.to_string())?;
    }
    let inst = controller.instance();
    let vr = |name: &str| {
        controller
            .variable(name)
            .map(|v| v.value_reference)
            .map_err(|e| e.to_string())
    };
    let inputs = [vr("x_p")?, vr("v_p")?];
    let output = [vr("i_v")?];
    let h = 1e-6;
    let stop = calls as f64 * h * 2.0;
    let ok = |s: fmi_import::Status, what: &str| {
        if s.is_ok_or_warning() {
            Ok(())
        } else {
            Err(format!("controller {what} returned {s:?}"))
        }
    };
    ok(
        inst.setup_experiment(None, 0.0, Some(stop)),
        "fmi2SetupExperiment",
    )?;
    ok(
        inst.enter_initialization_mode(),
        "fmi2EnterInitializationMode",
    )?;
    ok(
        inst.exit_initialization_mode(),
        "fmi2ExitInitializationMode",
    )?;
    let mut i_v = [0.0];
    let mut checksum = 0.0;
    let began = Instant::now();
    for n in 0..calls {
        let t = n as f64 * h;
        let x = [0.1 + 1e-4 * (n % 100) as f64 * 1e-2, 0.0];
        let set = inst.set_real(&inputs, &x).map_err(|e| e.to_string())?;
        let get = inst
            .get_real(&output, &mut i_v)
            .map_err(|e| e.to_string())?;
        let step = inst.do_step(t, h, true);
        if !(set.is_ok_or_warning() && get.is_ok_or_warning() && step.is_ok_or_warning()) {
            return Err(format!(
                "controller call failed at t = {t}: set {set:?}, get {get:?}, doStep {step:?}"
            ));
        }
        checksum += i_v[0];
    }
    let per_call = began.elapsed().as_secs_f64() * 1e9 / calls as f64;
    println!(
        "controller alone: {calls} × (fmi2SetReal x_p,v_p + fmi2GetReal i_v + fmi2DoStep): {per_call:.0} ns per call (checksum {checksum:e})"
    );
    Ok(())
}
