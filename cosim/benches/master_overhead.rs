//! The master's bookkeeping per communication step, with its baseline measured in the same
//! run (figures; asserts nothing about time):
//!
//! * **master**: `CoSimulation::run` of the Fig. 8 topology (plant `x_p`, `v_p` →
//!   controller; controller `i_v` → plant; the ten recorded variables of
//!   `scenarios/fig8.toml`, one of them Boolean) on two *null* FMUs (tests/c/block_fmu.c:
//!   every call stores or returns a value, `fmi2DoStep` does next to nothing);
//! * **baseline**: the same FMI calls on two other instances of the same null FMUs, written
//!   out by hand (value references in arrays, statuses checked, values pushed into columns):
//!   what any master must pay for the calls themselves;
//! * their difference is the master's bookkeeping per communication step, the ratio
//!   master / baseline its relative cost; then, when `dist/` holds the FMUs, the Fig. 8 loop
//!   itself, for scale.
//!
//! `cargo bench -p cosim --bench master_overhead -- [--steps N] [--runs R]`
//! (default 200,000 steps, 7 runs each, interleaved; medians).

#[path = "../tests/common/block_fmu.rs"]
mod block_fmu;

use std::path::Path;
use std::time::Instant;

use block_fmu::{write_fmu, Ty, Var};
use cosim::{
    default_coupling, CoSimulation, Experiment, Progress, RunOptions, Scenario, Slave, VarRef,
    CONTROLLER, PLANT,
};

fn plant_vars() -> Vec<Var> {
    vec![
        Var::output("x_p", Ty::Real, 8, &[]),
        Var::output("v_p", Ty::Real, 9, &[]),
        Var::output("p_1", Ty::Real, 10, &[]),
        Var::output("p_2", Ty::Real, 11, &[]),
        Var::input("i_v", Ty::Real, 12),
    ]
}

fn controller_vars() -> Vec<Var> {
    let both: &[&str] = &["x_p", "v_p"];
    vec![
        Var::input("x_p", Ty::Real, 8),
        Var::input("v_p", Ty::Real, 9),
        Var::output("x_ref", Ty::Real, 10, &[]),
        Var::output("v_ref", Ty::Real, 11, &[]),
        Var::output("e", Ty::Real, 12, &["x_p"]),
        Var::output("i_v", Ty::Real, 13, both),
        Var::output("F_cmd", Ty::Real, 14, both),
        Var::output("saturated", Ty::Boolean, 2, both),
    ]
}

/// The record list of scenarios/fig8.toml.
fn record() -> Vec<VarRef> {
    let p = |v| VarRef::new(PLANT, v);
    let c = |v| VarRef::new(CONTROLLER, v);
    vec![
        p("x_p"),
        p("v_p"),
        p("p_1"),
        p("p_2"),
        c("x_ref"),
        c("v_ref"),
        c("e"),
        c("i_v"),
        c("F_cmd"),
        c("saturated"),
    ]
}

fn open(dir: &Path) -> Result<(Slave, Slave), String> {
    let plant = write_fmu(dir, "NullPlant", &plant_vars());
    let controller = write_fmu(dir, "NullController", &controller_vars());
    Ok((
        Slave::open(PLANT, &plant).map_err(|e| e.to_string())?,
        Slave::open(CONTROLLER, &controller).map_err(|e| e.to_string())?,
    ))
}

fn quiet() -> RunOptions {
    RunOptions {
        progress: Progress::Never,
        ..RunOptions::default()
    }
}

/// [`quiet`] without the per-FMU clock readings (`Timing::Off`), where the master has it.
fn untimed() -> RunOptions {
    RunOptions {
        timing: cosim::Timing::Off,
        ..quiet()
    }
}

/// Seconds per communication step of the master on the null FMUs.
fn master(dir: &Path, steps: u64, options: &RunOptions) -> Result<f64, String> {
    let (plant, controller) = open(dir)?;
    let sim = CoSimulation::new(vec![plant, controller], &default_coupling(), &record())
        .map_err(|e| e.to_string())?;
    let experiment = Experiment {
        start: 0.0,
        step: 1e-3,
        stop: steps as f64 * 1e-3,
    };
    let r = sim.run(&experiment, options).map_err(|e| e.to_string())?;
    Ok(r.stats.simulation.as_secs_f64() / steps as f64)
}

/// Seconds per communication step of the same calls written out by hand.
fn baseline(dir: &Path, steps: u64) -> Result<f64, String> {
    let (plant, controller) = open(dir)?;
    let (p, c) = (plant.instance(), controller.instance());
    let vr = |s: &Slave, names: &[&str]| -> Result<Vec<u32>, String> {
        names
            .iter()
            .map(|n| {
                s.variable(n)
                    .map(|v| v.value_reference)
                    .map_err(|e| e.to_string())
            })
            .collect()
    };
    let (p_out, c_in, c_out, p_in) = (
        vr(&plant, &["x_p", "v_p"])?,
        vr(&controller, &["x_p", "v_p"])?,
        vr(&controller, &["i_v"])?,
        vr(&plant, &["i_v"])?,
    );
    let p_rec = vr(&plant, &["x_p", "v_p", "p_1", "p_2"])?;
    let c_rec = vr(&controller, &["x_ref", "v_ref", "e", "i_v", "F_cmd"])?;
    let c_bool = vr(&controller, &["saturated"])?;
    let h = 1e-3;
    let stop = steps as f64 * h;
    for s in [p, c] {
        let ok = s.setup_experiment(None, 0.0, Some(stop)).is_ok_or_warning()
            && s.enter_initialization_mode().is_ok_or_warning()
            && s.exit_initialization_mode().is_ok_or_warning();
        if !ok {
            return Err("initialization failed".into());
        }
    }
    let rows = steps as usize + 1;
    let mut columns: Vec<Vec<f64>> = (0..11).map(|_| Vec::with_capacity(rows)).collect();
    let (mut two, mut one, mut four, mut five, mut flag) =
        ([0.0; 2], [0.0; 1], [0.0; 4], [0.0; 5], [false; 1]);
    let failed = |what: &str| Err(format!("{what} failed"));
    let began = Instant::now();
    for n in 0..=steps {
        let t = n as f64 * h;
        let ok = p
            .get_real(&p_out, &mut two)
            .is_ok_and(|s| s.is_ok_or_warning())
            && c.set_real(&c_in, &two).is_ok_and(|s| s.is_ok_or_warning())
            && c.get_real(&c_out, &mut one)
                .is_ok_and(|s| s.is_ok_or_warning())
            && p.set_real(&p_in, &one).is_ok_and(|s| s.is_ok_or_warning())
            && p.get_real(&p_rec, &mut four)
                .is_ok_and(|s| s.is_ok_or_warning())
            && c.get_real(&c_rec, &mut five)
                .is_ok_and(|s| s.is_ok_or_warning())
            && c.get_boolean(&c_bool, &mut flag)
                .is_ok_and(|s| s.is_ok_or_warning());
        if !ok {
            return failed("a get or set");
        }
        columns[0].push(t);
        for (k, x) in four
            .iter()
            .chain(&five)
            .copied()
            .chain([f64::from(u8::from(flag[0]))])
            .enumerate()
        {
            columns[k + 1].push(x);
        }
        if n == steps {
            break;
        }
        if !(p.do_step(t, h, true).is_ok_or_warning() && c.do_step(t, h, true).is_ok_or_warning()) {
            return failed("fmi2DoStep");
        }
    }
    let wall = began.elapsed().as_secs_f64();
    std::hint::black_box(&columns);
    Ok(wall / steps as f64)
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() -> std::process::ExitCode {
    match bench() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("master_overhead: {message}");
            std::process::ExitCode::from(1)
        }
    }
}

fn bench() -> Result<(), String> {
    let (mut steps, mut runs) = (200_000u64, 7usize);
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut number = |flag: &str| {
            args.next()
                .and_then(|v| v.parse::<u64>().ok())
                .filter(|&n| n > 0)
                .ok_or(format!("{flag} needs a positive integer"))
        };
        match a.as_str() {
            "--steps" => steps = number("--steps")?,
            "--runs" => runs = number("--runs")? as usize,
            "--bench" => {}
            other => {
                return Err(format!(
                    "unknown argument {other:?}; usage: master_overhead [--steps N] [--runs R]"
                ))
            }
        }
    }
    let dir = std::env::temp_dir().join(format!("cosim-master-overhead-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    let (mut m, mut b, mut d, mut o, mut od) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for _ in 0..runs {
        let base = baseline(&dir, steps)?;
        let mast = master(&dir, steps, &quiet())?;
        let off = master(&dir, steps, &untimed())?;
        b.push(base);
        m.push(mast);
        d.push(mast - base);
        o.push(off);
        od.push(off - base);
    }
    let _ = std::fs::remove_dir_all(&dir);
    let (m, b, d) = (median(&mut m), median(&mut b), median(&mut d));
    let (o, od) = (median(&mut o), median(&mut od));
    println!("master bookkeeping, Fig. 8 topology on null FMUs ({steps} steps, {runs} interleaved runs, medians):");
    println!(
        "  baseline (the same FMI calls by hand): {:.3} µs per communication step",
        b * 1e6
    );
    println!("  master (CoSimulation::run, default):   {:.3} µs per communication step = {:.2}× the baseline", m * 1e6, m / b);
    println!(
        "  bookkeeping (master − baseline):       {:.3} µs per communication step",
        d * 1e6
    );
    println!("  master with Timing::Off:               {:.3} µs per communication step = {:.2}× the baseline (bookkeeping {:.3} µs)", o * 1e6, o / b, od * 1e6);
    let fig8 = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/fig8.toml");
    let dist = Path::new(env!("CARGO_MANIFEST_DIR")).join("../dist/JointSpaceController.fmu");
    if dist.is_file() {
        let scenario = Scenario::load(&fig8).map_err(|e| e.to_string())?;
        let mut walls = Vec::new();
        for _ in 0..3 {
            let r = scenario.run(&quiet()).map_err(|e| e.to_string())?;
            walls.push(r.stats.simulation.as_secs_f64() / r.stats.steps.max(1) as f64);
        }
        let w = median(&mut walls);
        println!(
            "  Fig. 8 with the real FMUs: {:.2} µs per communication step; the bookkeeping is {:.2} % of it",
            w * 1e6,
            100.0 * d / w
        );
    } else {
        println!("  Fig. 8 with the real FMUs: skipped (dist/ has no FMUs; scripts/build-fmus.sh --native)");
    }
    Ok(())
}
