//! The master integrating Model Exchange FMUs (`interface = "me"`): the reference-shaped C
//! test FMUs of fmi-import (Dahlquist, VanDerPol, BouncingBall, Stair) against closed forms
//! and an independent integration, and the Fig. 8 loop as one ME system.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use std::path::Path;

use common::{reference_fmu_archive, require_fmus, scenario_path, Scratch};
use cosim::{Progress, RunOptions, RunResult, Scenario};

fn run(text: &str, dir: &Path, tolerance: Option<f64>) -> RunResult {
    common::run_text(text, dir, tolerance)
}

/// One reference FMU as the only instance `m`, recording `record`.
fn single(model: &str, interface: &str, step: f64, stop: f64, record: &[&str]) -> String {
    common::single_fmu(&format!("{model}.fmu"), interface, step, stop, record)
}

fn column<'a>(r: &'a RunResult, name: &str) -> &'a [f64] {
    common::column(r, name)
}

#[test]
fn dahlquist_follows_the_exponential_to_the_tolerance() {
    let dir = Scratch::new("me-dahlquist");
    reference_fmu_archive(dir.path(), "Dahlquist");
    for (rtol, bound) in [(1e-6, 2e-6), (1e-9, 5e-9)] {
        let r = run(
            &single("Dahlquist", "me", 0.1, 10.0, &["x"]),
            dir.path(),
            Some(rtol),
        );
        let (t, x) = (r.recording.time(), column(&r, "m.x"));
        let worst = t
            .iter()
            .zip(x)
            .map(|(t, x)| (x - (-t).exp()).abs())
            .fold(0.0, f64::max);
        assert!(worst < bound, "rtol {rtol}: worst error {worst:e}");
        assert!(worst > 0.0, "an integration, not the exact step");
        let me = r.stats.model_exchange.unwrap();
        assert_eq!(me.state_events + me.time_events + me.step_events, 0);
    }
}

#[test]
fn van_der_pol_agrees_with_an_independent_runge_kutta_integration() {
    let dir = Scratch::new("me-vanderpol");
    reference_fmu_archive(dir.path(), "VanDerPol");
    let record = ["x0", "x1"];
    // Co-simulation: the FMU's own classic Runge-Kutta, substeps of 1e-4 s.
    let cs = run(
        &single("VanDerPol", "cs", 0.01, 20.0, &record),
        dir.path(),
        None,
    );
    let me = run(
        &single("VanDerPol", "me", 0.01, 20.0, &record),
        dir.path(),
        Some(1e-8),
    );
    for name in ["m.x0", "m.x1"] {
        let worst = column(&cs, name)
            .iter()
            .zip(column(&me, name))
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-5, "{name}: {worst:e}");
    }
    // A limit cycle of amplitude about 2 was followed, not a decay.
    let peak = column(&me, "m.x0")[1000..]
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()));
    assert!((peak - 2.0).abs() < 0.05, "{peak}");
}

/// The ball's height at `t` in closed form (g = −9.81, e = 0.7, h0 = 1, resting below
/// v_min = 0.1 m/s), and the bounce times.
fn ball(t: f64) -> (f64, Vec<f64>) {
    let g: f64 = -9.81;
    let (e, v_min) = (0.7, 0.1);
    let fall = (2.0 / -g).sqrt();
    let mut bounces = vec![fall];
    let mut speed = e * -g * fall;
    while speed >= v_min {
        let last = *bounces.last().unwrap();
        bounces.push(last + 2.0 * speed / -g);
        speed *= e;
    }
    if t <= fall {
        return (1.0 + 0.5 * g * t * t, bounces);
    }
    let mut speed = e * -g * fall;
    for w in bounces.windows(2) {
        if t <= w[1] {
            let s = t - w[0];
            return (speed * s + 0.5 * g * s * s, bounces);
        }
        speed *= e;
    }
    (0.0, bounces)
}

#[test]
fn bouncing_ball_bounces_at_located_state_events() {
    let dir = Scratch::new("me-ball");
    reference_fmu_archive(dir.path(), "BouncingBall");
    let r = run(
        &single("BouncingBall", "me", 0.01, 3.0, &["h", "v"]),
        dir.path(),
        Some(1e-8),
    );
    let (_, bounces) = ball(0.0);
    let me = r.stats.model_exchange.unwrap();
    // Every bounce whose time is in the run is one state event (the last leaves too slowly
    // and rests: one more event).
    let expected = bounces.iter().filter(|&&b| b <= 3.0).count() as u64;
    assert_eq!(me.state_events, expected, "bounces at {bounces:?}");
    let (t, h) = (r.recording.time(), column(&r, "m.h"));
    let worst = t
        .iter()
        .zip(h)
        .map(|(t, h)| (h - ball(*t).0).abs())
        .fold(0.0, f64::max);
    // Bounce times located to 1e-12 s; the error is the integration's.
    assert!(worst < 1e-6, "worst height error {worst:e}");
    assert_eq!(*h.last().unwrap(), 0.0, "the ball rests");
}

#[test]
fn stair_counts_at_exact_time_events() {
    let dir = Scratch::new("me-stair");
    reference_fmu_archive(dir.path(), "Stair");
    let me = run(
        &single("Stair", "me", 0.2, 10.0, &["counter"]),
        dir.path(),
        None,
    );
    let cs = run(
        &single("Stair", "cs", 0.2, 10.0, &["counter"]),
        dir.path(),
        None,
    );
    let t = me.recording.time();
    let counter = column(&me, "m.counter");
    for (t, c) in t.iter().zip(counter) {
        // At t = k (a communication point) the event of k has happened.
        assert_eq!(*c, 1.0 + (t + 1e-9).floor(), "t = {t}");
    }
    assert_eq!(counter, column(&cs, "m.counter"));
    assert_eq!(me.stats.model_exchange.unwrap().time_events, 10);
}

#[test]
fn an_fmu_that_ends_the_simulation_ends_the_run_there() {
    let dir = Scratch::new("me-terminate");
    reference_fmu_archive(dir.path(), "Stair");
    let text = single("Stair", "me", 0.3, 6.0, &["counter"]).replace(
        "interface = \"me\"",
        "interface = \"me\"\nparameters = { last = 4 }",
    );
    let r = run(&text, dir.path(), None);
    // The counter reaches 4 at the time event t = 3 s: the run's last row is that event's.
    let t = r.recording.time();
    assert_eq!(*t.last().unwrap(), 3.0, "{t:?}");
    assert_eq!(*column(&r, "m.counter").last().unwrap(), 4.0);
    assert_eq!(r.stats.model_exchange.unwrap().terminated, Some(3.0));
    // With a step that does not land on it: the last row is at the event's time.
    let r = run(&text.replace("step = 0.3", "step = 0.4"), dir.path(), None);
    assert_eq!(*r.recording.time().last().unwrap(), 3.0);
    assert_eq!(r.recording.time().len(), 9, "0, 0.4, ..., 2.8 and 3");
}

#[test]
fn an_fmu_without_model_exchange_is_refused_by_name() {
    let dir = Scratch::new("me-refused");
    let gain = common::block_fmu::gain_fmu(dir.path());
    let path = dir.path().join("scenario.toml");
    let text = single("Gain", "me", 0.1, 1.0, &["y"]).replace(
        "path = \"Gain.fmu\"",
        &format!("path = {:?}", gain.display().to_string()),
    );
    std::fs::write(&path, text).unwrap();
    let e = Scenario::load(&path)
        .unwrap()
        .run(&RunOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("Model Exchange is not available") && e.contains("<ModelExchange>"),
        "{e}"
    );
}

#[test]
fn a_bad_interface_name_is_refused_at_its_line() {
    let dir = Scratch::new("me-bad-name");
    let path = dir.path().join("scenario.toml");
    std::fs::write(&path, single("Dahlquist", "ME2", 0.1, 1.0, &["x"])).unwrap();
    let e = Scenario::load(&path).unwrap_err().to_string();
    assert!(e.contains(":8:13:") && e.contains("\"cs\""), "{e}");
}

/// Fig. 8 with both FMUs as Model Exchange at communication step `step`.
fn fig8_me(step: f64) -> RunResult {
    let text = std::fs::read_to_string(scenario_path("fig8.toml")).unwrap();
    let dist = common::repo().join("dist");
    let text = text
        .replace("../dist/", &format!("{}/", dist.display()))
        .replace("step = 1e-3", &format!("step = {step}"))
        .replace("name = \"plant\"", "name = \"plant\"\ninterface = \"me\"")
        .replace(
            "name = \"controller\"",
            "name = \"controller\"\ninterface = \"me\"",
        );
    let dir = Scratch::new("me-fig8");
    run(&text, dir.path(), Some(1e-8))
}

#[test]
fn fig8_as_one_model_exchange_system_has_no_communication_delay() {
    require_fmus();
    // With no delay between controller and plant the trajectory does not depend on the
    // communication step (a co-simulation's does: its i_v is held over each step).
    let fine = fig8_me(1e-3);
    let coarse = fig8_me(1e-2);
    let (tf, tc) = (fine.recording.time(), coarse.recording.time());
    let xf = column(&fine, "plant.x_p");
    let xc = column(&coarse, "plant.x_p");
    let mut worst = 0.0f64;
    for (k, t) in tc.iter().enumerate() {
        let j = tf.iter().position(|u| (u - t).abs() < 1e-9).unwrap();
        worst = worst.max((xc[k] - xf[j]).abs());
    }
    assert!(
        worst < 2e-7,
        "x_p at 10 ms vs 1 ms communication: {worst:e} m"
    );
    // The co-simulation at 1 ms differs from it by the delay's effect (tens of um).
    let cs = common::run_scenario("fig8.toml");
    let delay_effect = column(&cs, "plant.x_p")
        .iter()
        .zip(xf)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(delay_effect > 50.0 * worst, "{delay_effect:e} vs {worst:e}");
    // The paper's claim holds: peak tracking error below 50 um.
    let peak = column(&fine, "controller.e")
        .iter()
        .fold(0.0f64, |m, e| m.max(e.abs()));
    assert!(peak < 50e-6, "peak error {peak:e} m");
    // The quintic's start and end are time events; saturation at the start is a state
    // event of the controller.
    let me = fine.stats.model_exchange.unwrap();
    assert_eq!(me.time_events, 2, "{me:?}");
}

fn linearise(path: &Path, at: f64, by_differences: bool) -> cosim::linearize::StateSpace {
    let options = RunOptions {
        progress: Progress::Never,
        linearize_at: Some(at),
        linearize_by_differences: by_differences,
        ..RunOptions::default()
    };
    Scenario::load(path)
        .unwrap()
        .run(&options)
        .unwrap_or_else(|e| panic!("{e}"))
        .linearization
        .unwrap()
}

#[test]
fn the_closed_loop_linearisation_agrees_with_differences_and_is_stable() {
    require_fmus();
    let path = scenario_path("fig8_me.toml");
    // Before the move (at rest) and during it.
    for at in [0.05, 0.3] {
        let chain = linearise(&path, at, false);
        let differences = linearise(&path, at, true);
        assert_eq!(chain.time, at);
        assert_eq!(chain.states.len(), 9);
        assert_eq!(chain.states[0], "plant.p_1");
        assert_eq!(chain.states[8], "controller.z");
        let scale = chain
            .a
            .iter()
            .zip(&differences.a)
            .flat_map(|(p, q)| p.iter().zip(q))
            .map(|(p, _)| p.abs())
            .fold(0.0, f64::max);
        // Entry by entry, relative to the row's largest entry (rows differ by 1e10 in scale).
        for (i, (p, q)) in chain.a.iter().zip(&differences.a).enumerate() {
            let row = p
                .iter()
                .fold(0.0f64, |m, v| m.max(v.abs()))
                .max(1e-12 * scale);
            for (j, (a, b)) in p.iter().zip(q).enumerate() {
                assert!(
                    (a - b).abs() <= 1e-4 * row,
                    "t = {at}: A[{i}][{j}] = {a:e} by the chain rule, {b:e} by differences"
                );
            }
        }
        // The paper's design closes a stable loop around the compliant oil column.
        assert!(
            chain.eigenvalues.iter().all(|m| m.re < 0.0),
            "t = {at}: {:?}",
            chain.eigenvalues
        );
        let trace: f64 = (0..9).map(|i| chain.a[i][i]).sum();
        let sum: f64 = chain.eigenvalues.iter().map(|m| m.re).sum();
        assert!((trace - sum).abs() < 1e-9 * trace.abs(), "{trace} vs {sum}");
    }
    // A co-simulation FMU has no states the master could perturb: refused.
    let options = RunOptions {
        progress: Progress::Never,
        linearize_at: Some(0.05),
        ..RunOptions::default()
    };
    let e = Scenario::load(&scenario_path("fig8.toml"))
        .unwrap()
        .run(&options)
        .unwrap_err()
        .to_string();
    assert!(e.contains("every FMU as Model Exchange"), "{e}");
}

#[test]
fn discrete_inputs_of_model_exchange_fmus_are_set_in_event_mode() {
    let dir = Scratch::new("me-discrete");
    reference_fmu_archive(dir.path(), "Stair");
    reference_fmu_archive(dir.path(), "Feedthrough");
    reference_fmu_archive(dir.path(), "BouncingBall");
    // A co-simulation counter into an ME FMU's Integer input (event mode only, FMI 2.0
    // §3.2.3: the C FMU refuses fmi2SetInteger in continuous-time mode), and an ME ball's
    // height into its continuous Real input (inside every evaluation).
    let text = r#"format = 2
connections = [
    { from = "stair.counter", to = "through.Int32_input" },
    { from = "ball.h", to = "through.Float64_continuous_input" },
]
[experiment]
step = 0.25
stop = 3
[[fmu]]
name = "stair"
path = "Stair.fmu"
[[fmu]]
name = "through"
path = "Feedthrough.fmu"
interface = "me"
[[fmu]]
name = "ball"
path = "BouncingBall.fmu"
interface = "me"
[record]
outputs = ["stair.counter", "through.Int32_output", "through.counter", "through.Float64_continuous_output", "ball.h"]
"#;
    let r = run(text, dir.path(), Some(1e-9));
    let t = r.recording.time();
    assert_eq!(
        column(&r, "stair.counter"),
        column(&r, "through.Int32_output")
    );
    // The ME Feedthrough's own counter: time events at every full second.
    for (t, c) in t.iter().zip(column(&r, "through.counter")) {
        assert_eq!(*c, 1.0 + (t + 1e-9).floor(), "t = {t}");
    }
    assert_eq!(
        column(&r, "ball.h"),
        column(&r, "through.Float64_continuous_output")
    );
    let me = r.stats.model_exchange.unwrap();
    assert_eq!(
        me.input_events,
        t.len() as u64,
        "one per communication point"
    );
    assert!(me.state_events >= 4, "{me:?}");
}
