//! Speed of the platform FMU (figures, not a test).
//!
//! `cargo run --release -p stewart-platform --example bench_platform [-- --reps 10]`
//! (`-- --profile-factor`: two million block factorisations and nothing else, for
//! `perf record`; `-- --once`: one run through the FMU, for `valgrind --tool=callgrind`).
//!
//! 1 s of a current profile that moves every leg both ways (each leg's hold current plus
//! 2 mA·sin(2π·1.5 Hz·t + 2πk/6) after a 50 ms raised-cosine ramp from t = 20 ms, the
//! profile of `python/stewart_reference/profiles.py`), zero-order hold on a 1 ms grid, open
//! loop: wall time per simulated second through `Instance<StewartPlatform>`, the integrator's
//! work, the cost of one RHS, one Jacobian, one factorisation (block and dense) and one solve.

// A measurement program: any failure should stop it loudly.
#![allow(clippy::expect_used, clippy::unwrap_used)]

use fmi_export::ffi::fmi2Status;
use fmi_export::instance::Instance;
use fmi_export::logger::Logger;
use nalgebra::Vector6;
use ode::{DenseLu, LinearSolver, System};
use servo_physics::platform::jacobian::Jacobian;
use servo_physics::platform::{PlatformPlant, N_STATES};
use servo_physics::StewartParams;
use std::time::Instant;
use stewart_platform::block_lu::PlatformLu;
use stewart_platform::variables::{vr, Array};
use stewart_platform::{solver, tolerances, Step, StewartPlatform};

const H: f64 = 1e-3;
const N: usize = 1000;

/// The profile's current of leg k at t.
fn current(i_hold: &Vector6<f64>, k: usize, t: f64) -> f64 {
    let tau = t - 0.02;
    let w = if tau <= 0.0 {
        0.0
    } else if tau >= 0.05 {
        1.0
    } else {
        0.5 - 0.5 * (std::f64::consts::PI * tau / 0.05).cos()
    };
    i_hold[k]
        + 2e-3
            * w
            * (2.0 * std::f64::consts::PI * 1.5 * tau + 2.0 * std::f64::consts::PI * k as f64 / 6.0)
                .sin()
}

fn initialised() -> Instance<StewartPlatform> {
    let mut inst =
        Instance::<StewartPlatform>::new(Logger::new(None, std::ptr::null_mut(), "bench", false));
    assert_eq!(inst.setup_experiment(None, 0.0, None), fmi2Status::OK);
    assert_eq!(inst.enter_initialization_mode(), fmi2Status::OK);
    assert_eq!(inst.exit_initialization_mode(), fmi2Status::OK);
    inst
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.iter().any(|a| a == "--profile-factor") {
        let plant = PlatformPlant::new(StewartParams::default());
        let eq = plant.equilibrium(&[0.0; 6]).unwrap();
        let i = Vector6::from_fn(|k, _| current(&eq.i_hold, k, 0.3));
        let mut step = Step {
            plant: &plant,
            ports: eq.ports,
            i_0: i,
            slope: Vector6::zeros(),
            t_0: 0.3,
        };
        let mut jj = Jacobian::zeros();
        step.jacobian(0.3, &eq.state, &mut jj);
        let m = Jacobian::identity() * (1.0 / (1e-4 * 0.25)) - jj;
        for _ in 0..2_000_000 {
            std::hint::black_box(PlatformLu::factor(std::hint::black_box(m)));
        }
        return;
    }
    // One pass through the FMU and nothing else, for instruction counts:
    // `valgrind --tool=callgrind target/release/examples/bench_platform --once`.
    let once = args.iter().any(|a| a == "--once");
    let reps: usize = args
        .iter()
        .position(|a| a == "--reps")
        .and_then(|i| args.get(i + 1))
        .and_then(|s| s.parse().ok())
        .unwrap_or(10);
    let plant = PlatformPlant::new(StewartParams::default());
    let eq = plant.equilibrium(&[0.0; 6]).unwrap();
    let inputs: Vec<u32> = (0..6).map(|k| vr(Array::IV, k) as u32).collect();
    let outputs: Vec<u32> = (0..6).map(|k| vr(Array::XP, k) as u32).collect();
    let mut walls = Vec::new();
    let mut x_end = [0.0; 6];
    for _ in 0..if once { 1 } else { reps } {
        let mut inst = initialised();
        let t0 = Instant::now();
        for n in 0..N {
            let t = n as f64 * H;
            let i: Vec<f64> = (0..6).map(|k| current(&eq.i_hold, k, t)).collect();
            assert_eq!(inst.set_real(&inputs, &i), fmi2Status::OK);
            assert_eq!(inst.do_step(t, H), fmi2Status::OK);
            assert_eq!(inst.get_real(&outputs, &mut x_end), fmi2Status::OK);
        }
        walls.push(t0.elapsed().as_secs_f64());
    }
    if once {
        println!("x_p(1 s) = {x_end:?}");
        return;
    }
    let best = walls.iter().copied().fold(f64::INFINITY, f64::min);
    println!("platform FMU, 1 s of the leg profile, ZOH on a 1 ms grid: best {:.2} ms, median {:.2} ms per simulated second ({reps} runs)", best * 1e3, median(&mut walls) * 1e3);

    // The integrator's work, from the FMU's own Step without the FMI layer.
    let mut s = solver(tolerances(1e-6, &plant));
    let (mut x, mut ports) = (eq.state, eq.ports);
    for n in 0..N {
        let mut t = n as f64 * H;
        let i = Vector6::from_fn(|k, _| current(&eq.i_hold, k, t));
        let mut step = Step {
            plant: &plant,
            ports,
            i_0: i,
            slope: Vector6::zeros(),
            t_0: t,
        };
        s.advance(&mut step, &mut t, &mut x, n as f64 * H + H)
            .unwrap();
        ports = step.ports;
        PlatformPlant::normalise(&mut x);
    }
    let st = s.stats();
    println!("  integrator work per simulated second: {} steps, {} rejected, {} RHS, {} Jacobians, {} LU", st.steps, st.rejected, st.rhs_evals, st.jacobians, st.lu);

    // Unit costs at a state of the run.
    let i = Vector6::from_fn(|k, _| current(&eq.i_hold, k, 0.3));
    let time = |label: &str, reps: usize, f: &mut dyn FnMut()| {
        let t0 = Instant::now();
        for _ in 0..reps {
            f();
        }
        let per = t0.elapsed().as_secs_f64() / reps as f64;
        println!("  {label}: {:.2} µs", per * 1e6);
        per
    };
    let mut p = ports;
    let rhs = time("one RHS", 20_000, &mut || {
        std::hint::black_box(plant.derivatives(std::hint::black_box(&x), &i, &mut p));
    });
    // The same state through the Model Exchange face, as an importer's solver calls it.
    let logger = Logger::new(None, std::ptr::null_mut(), "bench-me", false);
    let mut me = Instance::<StewartPlatform>::continuous_time(logger).unwrap();
    let i_vrs: Vec<u32> = (0..6).map(|k| vr(Array::IV, k) as u32).collect();
    assert_eq!(me.set_real(&i_vrs, i.as_slice()), fmi2Status::OK);
    let mut dx = [0.0; N_STATES];
    let me_rhs = time(
        "Model Exchange: fmi2SetContinuousStates + fmi2GetDerivatives",
        20_000,
        &mut || {
            me.set_continuous_states(x.as_slice());
            me.get_derivatives(&mut dx);
            std::hint::black_box(&dx);
        },
    );
    println!("    ({:.2}x one RHS)", me_rhs / rhs);
    let mut j = Jacobian::zeros();
    let jac = time("one Jacobian", 5_000, &mut || {
        plant.jacobian(std::hint::black_box(&x), &i, &mut p, &mut j);
    });
    let mut step = Step {
        plant: &plant,
        ports,
        i_0: i,
        slope: Vector6::zeros(),
        t_0: 0.3,
    };
    let mut jj = Jacobian::zeros();
    step.jacobian(0.3, &x, &mut jj);
    let m = Jacobian::identity() * (1.0 / (1e-4 * 0.25)) - jj;
    let mut lu_block = None;
    let block = time("one block factorisation", 5_000, &mut || {
        lu_block = std::hint::black_box(PlatformLu::factor(m));
    });
    let dense = time(
        "one dense 49×49 factorisation (baseline)",
        1_000,
        &mut || {
            std::hint::black_box(DenseLu::<N_STATES>::factor(m));
        },
    );
    {
        let d6: nalgebra::SMatrix<f64, 6, 6> = m.fixed_view::<6, 6>(0, 0).into_owned();
        let s13: nalgebra::SMatrix<f64, 13, 13> = m.fixed_view::<13, 13>(36, 36).into_owned();
        time("    DenseLu<6> factor", 50_000, &mut || {
            std::hint::black_box(DenseLu::<6>::factor(std::hint::black_box(d6)));
        });
        time("    DenseLu<13> factor", 50_000, &mut || {
            std::hint::black_box(DenseLu::<13>::factor(std::hint::black_box(s13)));
        });
    }
    let lu = lu_block.unwrap();
    let mut b = x;
    let solve = time("one block solve", 20_000, &mut || {
        lu.solve_in_place(std::hint::black_box(&mut b));
    });
    println!(
        "  block/dense factorisation: {:.2}× faster; {}",
        dense / block,
        if matches!(lu, PlatformLu::Block(_)) {
            "block path taken"
        } else {
            "DENSE FALLBACK"
        }
    );
    let est = rhs * st.rhs_evals as f64
        + jac * st.jacobians as f64
        + block * st.lu as f64
        + solve * (st.steps + st.rejected) as f64 * 6.0;
    println!(
        "  estimate per simulated second: RHS {:.1} ms, Jacobians {:.1} ms, factorisations {:.1} ms, solves {:.1} ms (sum {:.1} ms)",
        rhs * st.rhs_evals as f64 * 1e3,
        jac * st.jacobians as f64 * 1e3,
        block * st.lu as f64 * 1e3,
        solve * (st.steps + st.rejected) as f64 * 6e3,
        est * 1e3
    );
}
