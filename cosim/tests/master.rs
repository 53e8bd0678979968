//! The master loop: ordering at a communication point, the time grid, naming, the log.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use common::require_fmus;
use cosim::{
    default_coupling, CoSimulation, Experiment, NameStyle, Progress, RunOptions, Slave, Value,
    VarRef, CONTROLLER, PLANT,
};
use fmi_import::Status;

fn open() -> (Slave, Slave) {
    let (p, c) = require_fmus();
    (
        Slave::open(PLANT, &p).unwrap(),
        Slave::open(CONTROLLER, &c).unwrap(),
    )
}

#[test]
fn outputs_are_propagated_before_recording_and_time_is_not_accumulated() {
    let (plant, controller) = open();
    controller.set("t_start", &Value::Real(0.26)).unwrap();
    let record = [
        VarRef::new(PLANT, "x_p"),
        VarRef::new(CONTROLLER, "x_p"),
        VarRef::new(PLANT, "i_v"),
        VarRef::new(CONTROLLER, "i_v"),
        VarRef::new(CONTROLLER, "x_ref"),
        VarRef::new(CONTROLLER, "e"),
        VarRef::new(PLANT, "cavitating"),
    ];
    let sim = CoSimulation::new(vec![plant, controller], &default_coupling(), &record).unwrap();
    assert_eq!(
        sim.headers(NameStyle::PlainWhenUnambiguous),
        [
            "time",
            "plant.x_p",
            "controller.x_p",
            "plant.i_v",
            "controller.i_v",
            "x_ref",
            "e",
            "cavitating"
        ]
    );
    let experiment = Experiment {
        start: 0.25,
        step: 2e-3,
        stop: 0.35,
    };
    let options = RunOptions {
        progress: Progress::Never,
        ..RunOptions::default()
    };
    let r = sim.run(&experiment, &options).unwrap();
    assert_eq!(r.stats.steps, 50);
    let t = r.recording.time();
    assert_eq!(t.len(), 51);
    for (n, &t) in t.iter().enumerate() {
        assert_eq!(t.to_bits(), (0.25 + n as f64 * 2e-3).to_bits(), "row {n}");
    }
    let col = |n: &str| r.recording.require(n).unwrap();
    // Same values on both ends of every connection at every point: set, then recorded.
    assert_eq!(col("plant.x_p"), col("controller.x_p"));
    assert_eq!(col("plant.i_v"), col("controller.i_v"));
    // Direct feedthrough: e is computed from the x_p just set at the same point.
    for k in 0..t.len() {
        assert_eq!(
            col("e")[k],
            col("x_ref")[k] - col("plant.x_p")[k],
            "row {k}"
        );
    }
    // The move started and the current responded.
    assert!(col("x_ref")[50] > 0.1 && col("controller.i_v")[50] > 1e-4);
    assert!(col("cavitating").iter().all(|&b| b == 0.0));
}

#[test]
fn fmu_warnings_are_collected_in_the_log() {
    let (plant, controller) = open();
    controller.set("i_max", &Value::Real(1e-4)).unwrap();
    let sim = CoSimulation::new(
        vec![plant, controller],
        &default_coupling(),
        &[VarRef::new(CONTROLLER, "saturated")],
    )
    .unwrap();
    let options = RunOptions {
        progress: Progress::Never,
        ..RunOptions::default()
    };
    let r = sim
        .run(
            &Experiment {
                start: 0.0,
                step: 1e-3,
                stop: 0.3,
            },
            &options,
        )
        .unwrap();
    let warning = r
        .log
        .iter()
        .find(|l| l.slave == CONTROLLER && l.record.status == Status::Warning)
        .unwrap_or_else(|| panic!("no warning in {:?}", r.log));
    assert!(
        warning.record.message.contains("saturation at t = "),
        "{warning}"
    );
    assert!(r.recording.require("saturated").unwrap().contains(&1.0));
    assert_eq!(r.stats.per_slave.len(), 2);
    assert!(r.stats.per_slave.iter().all(|s| s.do_step.as_nanos() > 0));
}
