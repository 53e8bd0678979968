//! Where the time goes, in one table (figures; asserts nothing): each workload run on the
//! archives of this build (`dist/`) and of a baseline (`--baseline DIR`, e.g. another
//! commit's `dist/` that `scripts/bench.sh --baseline REV` builds), interleaved pass by pass,
//! the best of `-n` passes each, with the ratio this build / baseline:
//!
//! - per simulated second: the plant open loop (1 s, a ±4 mA 5 Hz square wave about the hold
//!   current on a 1 ms zero-order hold), the Fig. 8 loop (scenarios/fig8.toml over 20 s), the
//!   Stewart loop (scenarios/stewart_showcase.toml over 10 s), each the simulation loop alone
//!   (loading and initialisation not counted);
//! - per call: the plant's Model Exchange derivatives (set 8 states, get 8 derivatives), its
//!   full Jacobian (9 directional derivatives: 8 states and i_v), a 1 ms `fmi2DoStep` of the
//!   plant at rest, the controller's cycle (set x_p, v_p; doStep; get i_v) and a 1 ms
//!   `fmi2DoStep` of the platform at rest;
//! - the plants' integrator work per simulated second of the three runs (steps, rejected
//!   steps, Jacobians, factorisations: their `solver_*` variables; "—" for archives without).
//!
//! Every instance logs as `cosim`'s do: logging on, the call trace (`logCalls`) off.
//!
//! `cargo run --release -p cosim --bin bench_suite -- [--baseline DIR] [-n PASSES]`

use std::path::{Path, PathBuf};
use std::time::Instant;

use cosim::{Located, Location, Progress, RunOptions, Scenario, VarRef};
use fmi_import::{Fmu, Instance, Status};

fn main() -> std::process::ExitCode {
    match bench() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("bench_suite: {message}");
            std::process::ExitCode::from(1)
        }
    }
}

/// The integrator counters the plants report, in their order.
const COUNTS: [&str; 4] = [
    "solver_steps",
    "solver_rejected",
    "solver_jacobians",
    "solver_factorisations",
];

/// One measurement of one side: a time (seconds) and, for runs, the plants' counters per
/// simulated second.
#[derive(Clone, Debug, Default)]
struct Figure {
    seconds: f64,
    counts: Option<[f64; 4]>,
}

/// The four archives of one side, opened once.
struct Side {
    dir: PathBuf,
    plant: Fmu,
    controller: Fmu,
    platform: Fmu,
    _unpacked: Vec<cosim::TempDir>,
}

impl Side {
    fn open(dir: &Path) -> Result<Side, String> {
        let mut unpacked = Vec::new();
        let mut open = |name: &str| -> Result<Fmu, String> {
            let tmp = cosim::TempDir::new("bench-suite").map_err(|e| e.to_string())?;
            let path = dir.join(name);
            let fmu =
                Fmu::open(&path, tmp.path()).map_err(|e| format!("{}: {e}", path.display()))?;
            unpacked.push(tmp);
            Ok(fmu)
        };
        Ok(Side {
            dir: dir.to_path_buf(),
            plant: open("HydraulicServo.fmu")?,
            controller: open("JointSpaceController.fmu")?,
            platform: open("StewartPlatform.fmu")?,
            _unpacked: unpacked,
        })
    }
}

fn vr(fmu: &Fmu, name: &str) -> Result<u32, String> {
    fmu.value_reference(name)
        .map(|(vr, _)| vr)
        .map_err(|e| e.to_string())
}

fn ok(status: Result<Status, fmi_import::ImportError>, call: &str) -> Result<(), String> {
    match status {
        Ok(Status::Ok) => Ok(()),
        Ok(s) => Err(format!("{call} returned {s:?}")),
        Err(e) => Err(format!("{call}: {e}")),
    }
}

fn status(s: Status, call: &str) -> Result<(), String> {
    ok(Ok(s), call)
}

/// [`status`] with the instance's last log message.
fn step_status(inst: &Instance, s: Status) -> Result<(), String> {
    status(s, "fmi2DoStep").map_err(|e| {
        let log = inst.log();
        let last = log
            .last()
            .map_or(String::new(), |r| format!(": {}", r.message));
        format!("{e}{last}")
    })
}

/// A co-simulation instance after initialisation, logging as `cosim` instantiates: on,
/// with the call trace (`logCalls`, a message per call) off.
fn initialised(fmu: &Fmu) -> Result<Instance, String> {
    let inst = fmu
        .instantiate("bench", false, true)
        .map_err(|e| e.to_string())?;
    ok(
        inst.set_debug_logging(false, &["logCalls"]),
        "fmi2SetDebugLogging",
    )?;
    initialise(&inst)?;
    Ok(inst)
}

/// Setup, initialisation mode and out of it, with the default experiment's start.
fn initialise(inst: &Instance) -> Result<(), String> {
    status(
        inst.setup_experiment(None, 0.0, None),
        "fmi2SetupExperiment",
    )?;
    status(
        inst.enter_initialization_mode(),
        "fmi2EnterInitializationMode",
    )?;
    status(
        inst.exit_initialization_mode(),
        "fmi2ExitInitializationMode",
    )
}

fn real(inst: &Instance, vr: u32) -> Result<f64, String> {
    let mut v = [0.0];
    ok(inst.get_real(&[vr], &mut v), "fmi2GetReal")?;
    Ok(v[0])
}

/// The plants' counters of an instance, or `None` when its FMU has none.
fn counters(inst: &Instance, fmu: &Fmu) -> Option<[f64; 4]> {
    let mut out = [0.0; 4];
    for (o, name) in out.iter_mut().zip(COUNTS) {
        *o = real(inst, vr(fmu, name).ok()?).ok()?;
    }
    Some(out)
}

/// 1 s of the plant alone: i_v = i_hold ± 4 mA, switching every 100 ms.
fn plant_open_loop(side: &Side) -> Result<Figure, String> {
    let fmu = &side.plant;
    let inst = initialised(fmu)?;
    let (i_v, x_p) = (vr(fmu, "i_v")?, vr(fmu, "x_p")?);
    let i_hold = real(&inst, vr(fmu, "i_hold")?)?;
    let h = 1e-3;
    let start = Instant::now();
    let mut x = [0.0];
    for k in 0..1000 {
        let sign = if (k / 100) % 2 == 0 { 1.0 } else { -1.0 };
        ok(
            inst.set_real(&[i_v], &[i_hold + sign * 4e-3]),
            "fmi2SetReal",
        )?;
        step_status(&inst, inst.do_step(f64::from(k) * h, h, true))?;
        ok(inst.get_real(&[x_p], &mut x), "fmi2GetReal")?;
    }
    Ok(Figure {
        seconds: start.elapsed().as_secs_f64(),
        counts: counters(&inst, fmu),
    })
}

/// A shipped scenario on this side's archives over `stop` seconds: the loop's time, and the
/// counters of `plant` (the scenario's instance "plant") per simulated second from a second,
/// untimed run that records them, when that FMU has them (a baseline's may not; the timed run
/// records only the scenario's own columns on both sides).
fn scenario_run(side: &Side, file: &str, stop: f64, plant: &Fmu) -> Result<Figure, String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut scenario =
        Scenario::load(&root.join("scenarios").join(file)).map_err(|e| e.to_string())?;
    scenario.experiment.stop = stop;
    for c in &mut scenario.components {
        let name = c.fmu.file_name().ok_or("an FMU path without a file name")?;
        c.fmu = side.dir.join(name);
    }
    let options = RunOptions {
        progress: Progress::Never,
        ..RunOptions::default()
    };
    let timed = scenario.run(&options).map_err(|e| e.to_string())?;
    let counts = if COUNTS.iter().all(|c| plant.value_reference(c).is_ok()) {
        scenario.outputs.extend(COUNTS.iter().map(|c| Located {
            value: VarRef::new("plant", c),
            at: Location { line: 0, column: 0 },
        }));
        let counted = scenario.run(&options).map_err(|e| e.to_string())?;
        let last = |c: &str| -> Result<f64, String> {
            let column = counted.recording.require(&format!("plant.{c}"));
            let column = column.map_err(|e| e.to_string())?;
            Ok(column.last().copied().unwrap_or(0.0) / stop)
        };
        let mut out = [0.0; 4];
        for (o, c) in out.iter_mut().zip(COUNTS) {
            *o = last(c)?;
        }
        Some(out)
    } else {
        None
    };
    Ok(Figure {
        seconds: timed.stats.simulation.as_secs_f64() / stop,
        counts,
    })
}

/// Nanoseconds per call of `f`, over `n` calls after a warm-up of `n / 10`.
fn per_call(n: u32, mut f: impl FnMut(u32) -> Result<(), String>) -> Result<Figure, String> {
    // One running count: a doStep's time keeps increasing through the warm-up.
    let warm = n / 10;
    for k in 0..warm {
        f(k)?;
    }
    let start = Instant::now();
    for k in warm..warm + n {
        f(k)?;
    }
    Ok(Figure {
        seconds: start.elapsed().as_secs_f64() / f64::from(n),
        counts: None,
    })
}

/// The plant as Model Exchange in continuous-time mode, with its state values.
fn plant_exchange(fmu: &Fmu) -> Result<(Instance, Vec<f64>), String> {
    let inst = fmu
        .instantiate_model_exchange("bench-me", false, false)
        .map_err(|e| e.to_string())?;
    initialise(&inst)?;
    ok(
        inst.new_discrete_states().map(|(s, _)| s),
        "fmi2NewDiscreteStates",
    )?;
    ok(
        inst.enter_continuous_time_mode(),
        "fmi2EnterContinuousTimeMode",
    )?;
    let mut x = vec![0.0; inst.number_of_states()];
    ok(
        inst.get_continuous_states(&mut x),
        "fmi2GetContinuousStates",
    )?;
    Ok((inst, x))
}

/// Each state nudged by a relative 1e-9·(k mod 7): a new point per call.
fn nudged(x: &[f64], k: u32) -> Vec<f64> {
    let f = 1.0 + 1e-9 * f64::from(k % 7);
    x.iter().map(|v| v * f).collect()
}

fn derivatives(side: &Side) -> Result<Figure, String> {
    let (inst, x) = plant_exchange(&side.plant)?;
    let mut dx = vec![0.0; x.len()];
    per_call(20_000, |k| {
        ok(
            inst.set_continuous_states(&nudged(&x, k)),
            "fmi2SetContinuousStates",
        )?;
        ok(inst.get_derivatives(&mut dx), "fmi2GetDerivatives")
    })
}

fn jacobian(side: &Side) -> Result<Figure, String> {
    let fmu = &side.plant;
    let (inst, x) = plant_exchange(fmu)?;
    let md = fmu.model_description();
    let index_vr = |i: u32| md.model_variables[i as usize - 1].value_reference;
    let derivs: Vec<u32> = md
        .model_structure
        .derivatives
        .iter()
        .map(|u| index_vr(u.index))
        .collect();
    let states: Vec<u32> = md
        .model_structure
        .derivatives
        .iter()
        .filter_map(|u| match md.model_variables[u.index as usize - 1].kind {
            model_description::VariableKind::Real {
                derivative: Some(s),
                ..
            } => Some(index_vr(s)),
            _ => None,
        })
        .collect();
    let mut knowns = states;
    knowns.push(vr(fmu, "i_v")?);
    let mut column = vec![0.0; derivs.len()];
    per_call(5_000, |k| {
        ok(
            inst.set_continuous_states(&nudged(&x, k)),
            "fmi2SetContinuousStates",
        )?;
        for known in &knowns {
            ok(
                inst.get_directional_derivative(&derivs, &[*known], &[1.0], &mut column),
                "fmi2GetDirectionalDerivative",
            )?;
        }
        Ok(())
    })
}

/// 1 ms steps of a co-simulation instance at rest (its start values held).
fn step_at_rest(fmu: &Fmu) -> Result<Figure, String> {
    let inst = initialised(fmu)?;
    per_call(2_000, |k| {
        step_status(&inst, inst.do_step(f64::from(k) * 1e-3, 1e-3, true))
    })
}

fn controller_cycle(side: &Side) -> Result<Figure, String> {
    let fmu = &side.controller;
    let inst = initialised(fmu)?;
    let inputs = [vr(fmu, "x_p")?, vr(fmu, "v_p")?];
    let i_v = [vr(fmu, "i_v")?];
    let mut out = [0.0];
    per_call(20_000, |k| {
        let x_p = 0.10 + 1e-6 * f64::from(k % 7);
        ok(inst.set_real(&inputs, &[x_p, 0.0]), "fmi2SetReal")?;
        step_status(&inst, inst.do_step(f64::from(k) * 1e-3, 1e-3, true))?;
        ok(inst.get_real(&i_v, &mut out), "fmi2GetReal")
    })
}

type Workload = (
    &'static str,
    &'static str,
    fn(&Side) -> Result<Figure, String>,
);

fn workloads() -> Vec<Workload> {
    vec![
        ("plant open loop (±4 mA, 1 s)", "ms/s", plant_open_loop),
        ("Fig. 8 loop (20 s)", "ms/s", |s| {
            scenario_run(s, "fig8.toml", 20.0, &s.plant)
        }),
        ("Stewart showcase loop (10 s)", "ms/s", |s| {
            scenario_run(s, "stewart_showcase.toml", 10.0, &s.platform)
        }),
        ("plant ME derivatives", "ns", derivatives),
        ("plant ME Jacobian (8×9)", "ns", jacobian),
        ("plant doStep 1 ms at rest", "ns", |s| {
            step_at_rest(&s.plant)
        }),
        ("controller cycle", "ns", controller_cycle),
        ("platform doStep 1 ms at rest", "ns", |s| {
            step_at_rest(&s.platform)
        }),
    ]
}

fn bench() -> Result<(), String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let (mut baseline, mut passes) = (None, 3u32);
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--baseline" => baseline = Some(PathBuf::from(args.next().ok_or("--baseline DIR")?)),
            "-n" => {
                passes = args
                    .next()
                    .and_then(|v| v.parse().ok())
                    .filter(|n| *n > 0)
                    .ok_or("-n takes a positive count")?
            }
            other => return Err(format!("unknown argument {other:?} (--baseline DIR, -n N)")),
        }
    }
    let mut sides = vec![Side::open(&root.join("dist"))?];
    if let Some(dir) = &baseline {
        sides.push(Side::open(dir)?);
    }
    let list = workloads();
    let mut best: Vec<Vec<Option<Figure>>> = vec![vec![None; sides.len()]; list.len()];
    for pass in 0..passes {
        for (w, (_, _, run)) in list.iter().enumerate() {
            // Alternate which side goes first (caches, frequency).
            for k in 0..sides.len() {
                let s = (k + pass as usize + w) % sides.len();
                let figure = run(&sides[s])
                    .map_err(|e| format!("{} on {}: {e}", list[w].0, sides[s].dir.display()))?;
                let slot = &mut best[w][s];
                if slot.as_ref().is_none_or(|b| figure.seconds < b.seconds) {
                    *slot = Some(figure);
                }
            }
        }
    }
    print_table(&list, &best, baseline.as_deref(), passes);
    Ok(())
}

fn print_table(
    list: &[Workload],
    best: &[Vec<Option<Figure>>],
    baseline: Option<&Path>,
    passes: u32,
) {
    let shown = |f: &Figure, unit: &str| match unit {
        "ms/s" => format!("{:.3}", f.seconds * 1e3),
        _ => format!("{:.0}", f.seconds * 1e9),
    };
    println!(
        "best of {passes} passes; this build: dist/; baseline: {}",
        baseline.map_or("none (--baseline DIR)".into(), |p| p.display().to_string())
    );
    println!(
        "{:<32} {:>6} {:>12} {:>12} {:>8}",
        "workload", "unit", "this build", "baseline", "ratio"
    );
    for ((name, unit, _), figures) in list.iter().zip(best) {
        let this = figures[0].as_ref();
        let base = figures.get(1).and_then(Option::as_ref);
        let (a, b) = (
            this.map_or("—".into(), |f| shown(f, unit)),
            base.map_or("—".into(), |f| shown(f, unit)),
        );
        let ratio = match (this, base) {
            (Some(t), Some(b)) if b.seconds > 0.0 => format!("{:.3}", t.seconds / b.seconds),
            _ => "—".into(),
        };
        println!("{name:<32} {unit:>6} {a:>12} {b:>12} {ratio:>8}");
    }
    println!("plants' integrator work per simulated second (this build | baseline):");
    for ((name, unit, _), figures) in list.iter().zip(best) {
        if *unit != "ms/s" {
            continue;
        }
        let show = |f: Option<&Figure>| match f.and_then(|f| f.counts) {
            Some([s, r, j, l]) => {
                format!("{s:.0} steps, {r:.0} rejected, {j:.0} Jacobians, {l:.0} LU")
            }
            None => "—".into(),
        };
        println!(
            "  {name:<30} {} | {}",
            show(figures[0].as_ref()),
            show(figures.get(1).and_then(Option::as_ref))
        );
    }
}
