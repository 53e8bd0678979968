//! The master's communication loop allocates nothing per step: runs of 200 and 2,000 steps
//! on null FMUs (tests/c/block_fmu.c) of the Fig. 8 topology plus an Integer and a Boolean
//! connection and a fan-out (a gathered set) make the same number of allocations (setup,
//! columns preallocated for up to 2^20 rows, the result).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use common::block_fmu::{write_fmu, Ty, Var};
use common::Scratch;
use cosim::{CoSimulation, Connection, Experiment, Progress, RunOptions, Slave, Timing, VarRef};

#[global_allocator]
static GLOBAL: test_support::CountingAllocator = test_support::CountingAllocator;

fn system(dir: &std::path::Path) -> CoSimulation {
    let plant = vec![
        Var::output("x_p", Ty::Real, 8, &[]),
        Var::output("v_p", Ty::Real, 9, &[]),
        Var::input("i_v", Ty::Real, 12),
        Var::output("mode", Ty::Integer, 3, &[]),
        Var::input("enable", Ty::Boolean, 3),
    ];
    let controller = vec![
        Var::input("x_p", Ty::Real, 8),
        Var::input("v_p", Ty::Real, 9),
        Var::input("x_m", Ty::Real, 10),
        Var::output("i_v", Ty::Real, 13, &["x_p", "v_p"]),
        Var::output("e", Ty::Real, 12, &["x_p"]),
        Var::input("mode", Ty::Integer, 3),
        Var::output("saturated", Ty::Boolean, 2, &["x_p"]),
    ];
    let p = Slave::open("plant", &write_fmu(dir, "P", &plant)).unwrap();
    let c = Slave::open("controller", &write_fmu(dir, "C", &controller)).unwrap();
    let links: Vec<Connection> = [
        ("plant.x_p", "controller.x_p"),
        ("plant.v_p", "controller.v_p"),
        ("plant.x_p", "controller.x_m"),
        ("plant.mode", "controller.mode"),
        ("controller.i_v", "plant.i_v"),
        ("controller.saturated", "plant.enable"),
    ]
    .iter()
    .map(|(a, b)| Connection {
        from: VarRef::parse(a).unwrap(),
        to: VarRef::parse(b).unwrap(),
    })
    .collect();
    let record: Vec<VarRef> = [
        "plant.x_p",
        "controller.e",
        "plant.mode",
        "controller.saturated",
    ]
    .iter()
    .map(|r| VarRef::parse(r).unwrap())
    .collect();
    CoSimulation::new(vec![p, c], &links, &record).unwrap()
}

#[test]
fn the_loop_allocates_nothing_per_communication_step() {
    let dir = Scratch::new("no-alloc");
    for timing in [Timing::PerFmu, Timing::PerCall, Timing::Off] {
        let options = RunOptions {
            progress: Progress::Never,
            timing,
            ..RunOptions::default()
        };
        let count = |steps: u32| {
            let sim = system(dir.path());
            let experiment = Experiment {
                start: 0.0,
                step: 1e-3,
                stop: f64::from(steps) * 1e-3,
            };
            test_support::allocations_in(|| {
                let r = sim.run(&experiment, &options).unwrap();
                assert_eq!(r.recording.time().len(), steps as usize + 1);
            })
        };
        let (short, long) = (count(200), count(2000));
        assert_eq!(
            short, long,
            "{timing:?}: {short} allocations in 200 steps, {long} in 2000"
        );
    }
}
