//! Speed of the plant FMU (figures, not a test).
//!
//! `cargo run --release -p hydraulic-servo --example bench_plant [-- --reps 20 --no-scipy | --once | --print-atol]`
//!
//! 1 s of the plant test profile (`python/servo_reference/profiles.py`: hold, ±4 mA, ±20 mA
//! peaks, null, a ±1 mA sweep), zero-order hold on a 1 ms communication grid, open loop:
//! * wall time per simulated second through `Instance<HydraulicServo>` (set i_v, doStep,
//!   get outputs — what an FMI master does, minus the C boundary), min and median of N runs;
//! * integrator work per simulated second (steps, rejected steps, RHS evaluations,
//!   Jacobians, LU factorisations), from the FMU's own `Step` driven without the FMI layer
//!   (same `hydraulic_servo::Solver`, same tolerances), its trajectory checked bit for bit against the FMU;
//! * the baseline of the analytic Jacobian: the same step with forward differences;
//! * the cost of one RHS evaluation and the share of the RHS in the step;
//! * the scipy reference (`python/bench_scipy.py --json`, Radau) on the same profile at the
//!   FMU's own tolerances (rtol and the per-state atol of `hydraulic_servo::tolerances`), in
//!   three rounds, each followed by Rust runs, and the median of the rounds' ratios
//!   scipy/Rust. Aims: ≥ 1000× faster than scipy, < 5 ms per simulated second.

// A measurement program: any failure should stop it loudly.
#![allow(clippy::expect_used, clippy::unwrap_used)]

use fmi_export::ffi::fmi2Status;
use fmi_export::instance::Instance;
use hydraulic_servo::variables::V;
use hydraulic_servo::{tolerances, HydraulicServo, Step};
use ode::{Stats, System};
use servo_physics::plant::{Plant, State, X_P};
use servo_physics::PlantParams;
use std::path::Path;
use std::process::Command;
use std::time::Instant;

const H: f64 = 1e-3;
const N: usize = 1000;
/// scipy runs, each paired with Rust runs timed right after it.
const SCIPY_ROUNDS: usize = 3;
#[path = "../tests/support/mod.rs"]
mod support;

fn initialised(tol: f64) -> Instance<HydraulicServo> {
    support::initialised(Some(tol), None, &[])
}

/// One open-loop second through the FMU instance; returns x_p at every communication point.
fn run_instance(inst: &mut Instance<HydraulicServo>, u: &[f64]) -> Vec<f64> {
    let out = [V::X_P as u32, V::V_P as u32, V::P_1 as u32, V::P_2 as u32];
    let mut y = [0.0; 4];
    let mut x_p = Vec::with_capacity(N + 1);
    assert_eq!(inst.get_real(&out, &mut y), fmi2Status::OK);
    x_p.push(y[0]);
    for (k, &i) in u.iter().enumerate() {
        let t = k as f64 * H;
        assert_eq!(inst.set_real(&[V::I_V as u32], &[i]), fmi2Status::OK);
        assert_eq!(inst.do_step(t, H), fmi2Status::OK, "doStep at {t}");
        assert_eq!(inst.get_real(&out, &mut y), fmi2Status::OK);
        x_p.push(y[0]);
    }
    x_p
}

/// The FMU's step with the Jacobian by forward differences instead (the baseline of the
/// analytic Jacobian).
struct FdJacobian<'a>(Step<'a>);

impl System<8> for FdJacobian<'_> {
    fn rhs(&mut self, t: f64, x: &State) -> State {
        self.0.rhs(t, x)
    }
    fn autonomous(&self) -> bool {
        self.0.autonomous()
    }
}

/// The FMU's step (`hydraulic_servo::Step`) without the FMI layer, over the profile `u`;
/// with `fd`, the Jacobian by differences. Returns x_p at the communication points, the
/// integrator's work and the wall time.
fn run_mirror(tol: f64, u: &[f64], fd: bool) -> (Vec<f64>, Stats, f64) {
    let plant = Plant::new(PlantParams::default());
    let eq = plant.equilibrium(0.10).expect("equilibrium");
    let start = Instant::now();
    let mut solver = hydraulic_servo::solver(tolerances(tol, &plant.params.actuator));
    let (mut x, mut ports) = (eq.state, eq.ports);
    let mut x_p = vec![x[X_P]];
    for (k, &i) in u.iter().enumerate() {
        let mut t = k as f64 * H;
        let step = Step {
            plant: &plant,
            ports,
            i_0: i,
            slope: 0.0,
            t_0: t,
        };
        ports = if fd {
            let mut sys = FdJacobian(step);
            solver
                .advance(&mut sys, &mut t, &mut x, k as f64 * H + H)
                .expect("advance");
            sys.0.ports
        } else {
            let mut sys = step;
            solver
                .advance(&mut sys, &mut t, &mut x, k as f64 * H + H)
                .expect("advance");
            sys.ports
        };
        x_p.push(x[X_P]);
    }
    (x_p, solver.stats(), start.elapsed().as_secs_f64())
}

/// Wall time of `reps` runs through fresh instances (initialisation excluded and timed
/// apart): the walls, the initialisations and the last run's x_p.
fn timed_runs(tol: f64, u: &[f64], reps: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let (mut walls, mut inits, mut x_fmu) = (
        Vec::with_capacity(reps),
        Vec::with_capacity(reps),
        Vec::new(),
    );
    for _ in 0..reps {
        let t0 = Instant::now();
        let mut inst = initialised(tol);
        inits.push(t0.elapsed().as_secs_f64());
        let t0 = Instant::now();
        x_fmu = run_instance(&mut inst, u);
        walls.push(t0.elapsed().as_secs_f64());
    }
    (walls, inits, x_fmu)
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// `"key": number` from a JSON line (no JSON crate in the workspace).
fn json_number(s: &str, key: &str) -> Option<f64> {
    let pat = format!("\"{key}\":");
    let rest = s[s.find(&pat)? + pat.len()..].trim_start();
    let end = rest
        .find(|c: char| !(c.is_ascii_digit() || "+-.eE".contains(c)))
        .unwrap_or(rest.len());
    rest[..end].parse().ok()
}

/// The scipy reference at the FMU's own tolerances (`rtol` and the per-state `atol`).
fn scipy(root: &Path, rtol: f64, atol: &State) -> Result<(f64, f64, f64), String> {
    let python = root.join(".venv/bin/python");
    let script = root.join("python/bench_scipy.py");
    if !python.exists() {
        return Err(format!(
            "{} is missing (run scripts/venv.sh)",
            python.display()
        ));
    }
    let out = Command::new(&python)
        .arg(&script)
        .args([
            "--rtol",
            &format!("{rtol:e}"),
            "--atol",
            &atol
                .iter()
                .map(|a| format!("{a:e}"))
                .collect::<Vec<_>>()
                .join(","),
            "--json",
        ])
        .current_dir(root)
        .output()
        .map_err(|e| format!("cannot run {}: {e}", python.display()))?;
    if !out.status.success() {
        return Err(format!(
            "bench_scipy.py failed: {}",
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    let line = String::from_utf8_lossy(&out.stdout);
    let wall = json_number(&line, "wall_per_simulated_s")
        .ok_or("no wall_per_simulated_s in the output")?;
    let nfev = json_number(&line, "nfev").unwrap_or(f64::NAN);
    let x_end = json_number(&line, "x_p_end").unwrap_or(f64::NAN);
    Ok((wall, nfev, x_end))
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let reps: usize = args
        .iter()
        .position(|a| a == "--reps")
        .and_then(|i| args.get(i + 1))
        .and_then(|s| s.parse().ok())
        .unwrap_or(20);
    let with_scipy = !args.iter().any(|a| a == "--no-scipy");
    // One pass through the FMU and nothing else, for instruction counts:
    // `valgrind --tool=callgrind target/release/examples/bench_plant --once`.
    let once = args.iter().any(|a| a == "--once");
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    // The FMU's absolute tolerances at the default tolerance and parameters, for the Python
    // benches that time scipy at the same tolerances (python/tests/test_bench_scipy.py).
    if args.iter().any(|a| a == "--print-atol") {
        let atol = tolerances(1e-6, &PlantParams::default().actuator).atol;
        println!(
            "{}",
            atol.iter()
                .map(|a| format!("{a:e}"))
                .collect::<Vec<_>>()
                .join(",")
        );
        return;
    }

    let tol = 1e-6;
    let mut probe = initialised(tol);
    let mut ih = [0.0];
    assert_eq!(probe.get_real(&[V::I_HOLD as u32], &mut ih), fmi2Status::OK);
    let u: Vec<f64> = (0..N)
        .map(|k| support::profile_current(ih[0], k as f64 * H))
        .collect();

    if once {
        let mut inst = initialised(tol);
        let x = run_instance(&mut inst, &u);
        println!("x_p(1 s) = {:.9} m", x[N]);
        return;
    }
    println!(
        "plant FMU, 1 s of the test profile, ZOH on a 1 ms grid (1000 doSteps), tolerance {tol:e}"
    );

    let (mut walls, mut inits, x_fmu) = timed_runs(tol, &u, reps);
    let wall_min = walls.iter().copied().fold(f64::INFINITY, f64::min);
    let wall_med = median(&mut walls);
    println!(
        "  wall per simulated second: min {:.3} ms, median {:.3} ms ({reps} runs); instantiate+initialise {:.3} ms (median)",
        wall_min * 1e3,
        wall_med * 1e3,
        median(&mut inits) * 1e3
    );

    // Work counters from the mirror; it must reproduce the FMU bit for bit.
    let (x_mirror, stats, _) = run_mirror(tol, &u, false);
    let same = x_mirror.len() == x_fmu.len()
        && x_mirror
            .iter()
            .zip(&x_fmu)
            .all(|(a, b)| a.to_bits() == b.to_bits());
    println!(
        "  integrator work per simulated second: {} steps, {} rejected, {} RHS evaluations, {} Jacobians, {} LU \
         ({:.1} RHS per step){}",
        stats.steps,
        stats.rejected,
        stats.rhs_evals,
        stats.jacobians,
        stats.lu,
        stats.rhs_evals as f64 / (stats.steps + stats.rejected).max(1) as f64,
        if same { "" } else { "  [WARNING: the mirror's trajectory differs from the FMU's; counts are approximate]" }
    );
    println!("  x_p(1 s) = {:.9} m", x_fmu[N]);

    // The edges (plant.md "Entrained air and cavitation"): a saturated retract into the end
    // stop and a 50 Hz bang-bang current, which drain a chamber to the air's few mbar.
    let retract = vec![-20e-3; N];
    let bang: Vec<f64> = (0..N)
        .map(|k| if (k / 10) % 2 == 0 { 15e-3 } else { -15e-3 })
        .collect();
    for (name, profile) in [
        ("saturated retract (−20 mA from 0.10 m)", &retract),
        ("50 Hz bang-bang ±15 mA", &bang),
    ] {
        let (_, s, _) = run_mirror(tol, profile, false);
        let mut walls: Vec<f64> = (0..reps.min(5))
            .map(|_| run_mirror(tol, profile, false).2)
            .collect();
        println!(
            "  {name}: {} steps, {} rejected, {} RHS evaluations per simulated second; median {:.3} ms",
            s.steps,
            s.rejected,
            s.rhs_evals,
            median(&mut walls) * 1e3
        );
    }

    // Cost of one RHS evaluation (at states of the run, with a warm-started port solve).
    let plant = Plant::new(PlantParams::default());
    let eq = plant.equilibrium(0.10).expect("equilibrium");
    let mut ports = eq.ports;
    let mut x = eq.state;
    let n_rhs = 2_000_000;
    let t0 = Instant::now();
    let mut acc = 0.0;
    for k in 0..n_rhs {
        x[X_P] = 0.10 + 1e-9 * (k % 7) as f64;
        let f = plant.derivatives(
            std::hint::black_box(&x),
            std::hint::black_box(2e-3),
            &mut ports,
        );
        acc += f[0];
    }
    let rhs_ns = t0.elapsed().as_secs_f64() / n_rhs as f64 * 1e9;
    std::hint::black_box(acc);
    let rhs_share = rhs_ns * 1e-9 * stats.rhs_evals as f64 / wall_min;
    println!(
        "  one RHS evaluation: {rhs_ns:.1} ns; RHS share of the run ≈ {:.0} % ({:.3} ms of {:.3} ms)",
        rhs_share * 100.0,
        rhs_ns * 1e-6 * stats.rhs_evals as f64,
        wall_min * 1e3
    );

    // Tighter tolerance, for scale.
    // Baseline in the same run: the same step with a forward-difference Jacobian.
    let mut fd_walls = Vec::with_capacity(reps);
    let mut an_walls = Vec::with_capacity(reps);
    let mut fd_stats = Stats::default();
    let mut fd_x = Vec::new();
    for _ in 0..reps {
        let (x, s, w) = run_mirror(tol, &u, true);
        fd_walls.push(w);
        (fd_x, fd_stats) = (x, s);
        an_walls.push(run_mirror(tol, &u, false).2);
    }
    let (fd_med, an_med) = (median(&mut fd_walls), median(&mut an_walls));
    let dev = fd_x
        .iter()
        .zip(&x_fmu)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    println!(
        "  Jacobian by forward differences instead (baseline): median {:.3} ms, {} steps, {} rejected, {} RHS; \
         analytic/differences wall ratio {:.2} (median of {reps} runs each, interleaved); max |Δx_p| {dev:.1e} m",
        fd_med * 1e3,
        fd_stats.steps,
        fd_stats.rejected,
        fd_stats.rhs_evals,
        an_med / fd_med
    );

    // Tighter tolerance, for scale.
    let (_, s10, _) = run_mirror(1e-10, &u, false);
    let t0 = Instant::now();
    let mut inst = initialised(1e-10);
    run_instance(&mut inst, &u);
    let wall10 = t0.elapsed().as_secs_f64();
    println!(
        "  at tolerance 1e-10: {:.3} ms per simulated second, {} steps, {} rejected, {} RHS, {} Jacobians, {} LU",
        wall10 * 1e3,
        s10.steps,
        s10.rejected,
        s10.rhs_evals,
        s10.jacobians,
        s10.lu
    );

    let fast_enough = wall_med < 5e-3;
    println!(
        "aim < 5 ms per simulated second: {} (median {:.3} ms)",
        if fast_enough { "MET" } else { "NOT MET" },
        wall_med * 1e3
    );

    if !with_scipy {
        println!("scipy reference: skipped (--no-scipy)");
        return;
    }
    // Paired rounds: each scipy run next to Rust runs timed right after it, so that both
    // sides of a ratio see the same state of the machine (its speed drifts by tens of
    // per cent over minutes).
    let atol = tolerances(tol, &PlantParams::default().actuator).atol;
    let mut ratios = Vec::with_capacity(SCIPY_ROUNDS);
    for round in 1..=SCIPY_ROUNDS {
        match scipy(&root, tol, &atol) {
            Ok((wall, nfev, x_end)) => {
                let (mut rust, _, _) = timed_runs(tol, &u, reps);
                let rust_med = median(&mut rust);
                ratios.push(wall / rust_med);
                println!(
                    "scipy round {round} (Radau, rtol {tol:e} and the FMU's atol): {wall:.3} s per simulated second, nfev {nfev}, \
                     x_p(1 s) = {x_end:.9} m (Rust − scipy: {:.2e} m); Rust right after: median {:.3} ms; ratio {:.0}×",
                    x_fmu[N] - x_end,
                    rust_med * 1e3,
                    wall / rust_med
                );
            }
            Err(e) => {
                println!("scipy reference: skipped ({e})");
                return;
            }
        }
    }
    let ratio = median(&mut ratios);
    println!(
        "ratio scipy/Rust: {ratio:.0}× (median of {SCIPY_ROUNDS} paired rounds); aim ≥ 1000×: {}",
        if ratio >= 1000.0 { "MET" } else { "NOT MET" }
    );
}
