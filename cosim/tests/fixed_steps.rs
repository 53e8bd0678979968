//! The plants' bounded-work option (`fixed_steps` = n: n equal linearly implicit steps per
//! `fmi2DoStep`, no error control) on the shipped loops against their error-controlled runs
//! (the stored references): Fig. 8 within `plant.md`'s accuracy bounds (1 µm, 0.01 bar) with 4
//! steps per millisecond, the Stewart combined motion within 10 µm of pose with 4; the steps'
//! coarseness (`fixed_step_error`) is reported, and 0 under error control; the integrator's
//! counters (`solver_steps` …) show the bounded work.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use common::{repo, require_fmus, scenario_path};
use cosim::{
    Located, Location, Parameter, Progress, RunOptions, RunResult, Scenario, Table, Value, VarRef,
};

/// The plants' integrator counters, in their order.
const COUNTS: [&str; 4] = [
    "solver_steps",
    "solver_rejected",
    "solver_jacobians",
    "solver_factorisations",
];

/// The counters at the end of a run.
fn counts(r: &RunResult) -> [f64; 4] {
    COUNTS.map(|c| {
        *r.recording
            .require(&format!("plant.{c}"))
            .unwrap()
            .last()
            .unwrap()
    })
}

/// `scenarios/<name>` with the plant's `fixed_steps` set.
fn scenario_with(name: &str, fixed_steps: i32) -> Scenario {
    require_fmus();
    let mut scenario = Scenario::load(&scenario_path(name)).unwrap_or_else(|e| panic!("{e}"));
    let plant = scenario
        .components
        .iter_mut()
        .find(|c| c.name == "plant")
        .unwrap();
    plant.parameters.push(Parameter {
        name: "fixed_steps".into(),
        value: Value::Integer(fixed_steps),
        at: Location { line: 0, column: 0 },
    });
    scenario
}

fn quiet() -> RunOptions {
    RunOptions {
        progress: Progress::Never,
        ..RunOptions::default()
    }
}

/// [`scenario_with`] run, the plant's `fixed_step_error` and integrator counters recorded.
fn run_with(name: &str, fixed_steps: i32) -> RunResult {
    let mut scenario = scenario_with(name, fixed_steps);
    for variable in std::iter::once("fixed_step_error").chain(COUNTS) {
        scenario.outputs.push(Located {
            value: VarRef::new("plant", variable),
            at: Location { line: 0, column: 0 },
        });
    }
    scenario.run(&quiet()).unwrap_or_else(|e| panic!("{e}"))
}

/// The largest difference of column `name` from the reference table's.
fn worst(r: &RunResult, reference: &Table, name: &str) -> f64 {
    let got = r.recording.require(name).unwrap();
    let want = reference.column(name).unwrap();
    assert_eq!(got.len(), want.len(), "{name}");
    got.iter()
        .zip(want)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
}

#[test]
fn fig8_with_four_fixed_steps_stays_within_the_plants_accuracy_bounds() {
    let reference = Table::load_csv(&repo().join("scenarios/reference/fig8.csv")).unwrap();
    let adaptive = run_with("fig8.toml", 0);
    assert!(
        adaptive
            .recording
            .require("plant.fixed_step_error")
            .unwrap()
            .iter()
            .all(|e| *e == 0.0),
        "error control reports no fixed-step coarseness"
    );
    assert_eq!(
        worst(&adaptive, &reference, "x_p"),
        0.0,
        "fixed_steps = 0 is today's run"
    );
    let fixed = run_with("fig8.toml", 4);
    let (x_p, p_1, p_2) = (
        worst(&fixed, &reference, "x_p"),
        worst(&fixed, &reference, "p_1"),
        worst(&fixed, &reference, "p_2"),
    );
    assert!(x_p > 0.0, "a different integration");
    assert!(
        x_p < 1e-6 && p_1 < 1e3 && p_2 < 1e3,
        "x_p {x_p:e} m, p {p_1:e} / {p_2:e} Pa"
    );
    let coarseness = fixed.recording.require("plant.fixed_step_error").unwrap();
    assert!(coarseness[1..].iter().all(|e| *e > 0.0 && e.is_finite()));

    // The work: exactly 4 steps, Jacobians and factorisations per doStep, nothing rejected;
    // under error control one Jacobian per accepted step and a factorisation per attempt.
    let do_steps = (fixed.recording.time().len() - 1) as f64;
    assert_eq!(
        counts(&fixed),
        [4.0 * do_steps, 0.0, 4.0 * do_steps, 4.0 * do_steps]
    );
    let [steps, rejected, jacobians, lu] = counts(&adaptive);
    assert!(steps >= do_steps, "{steps} steps for {do_steps} doSteps");
    assert_eq!((jacobians, lu), (steps, steps + rejected));
}

#[test]
fn the_stewart_loop_with_four_fixed_steps_follows_its_error_controlled_run() {
    let reference =
        Table::load_csv(&repo().join("scenarios/reference/stewart_combined.csv")).unwrap();
    let fixed = run_with("stewart_combined.toml", 4);
    for pose in ["x", "y", "z"] {
        let w = worst(&fixed, &reference, pose);
        assert!(w > 0.0 && w < 1e-5, "{pose}: {w:e} m");
    }
    for angle in ["roll", "pitch", "yaw"] {
        let w = worst(&fixed, &reference, angle);
        assert!(w < 1e-5, "{angle}: {w:e} rad");
    }
}

#[test]
fn fixed_steps_outside_its_range_is_refused_by_the_plant() {
    let e = scenario_with("fig8.toml", -1)
        .run(&quiet())
        .expect_err("refused")
        .to_string();
    assert!(e.contains("fixed_steps") && e.contains("range"), "{e}");
}
