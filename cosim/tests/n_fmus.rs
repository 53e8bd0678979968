//! The N-FMU master: a third FMU with direct feedthrough inserted into the Fig. 8 loop (the
//! Gain block of tests/c/block_fmu.c between controller and plant), the exchange order along
//! the feedthrough, algebraic loops, every connection type, fan-out, type and wiring errors.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use std::path::{Path, PathBuf};

use common::block_fmu::{gain_fmu, write_fmu, Ty, Var};
use common::{repo, require_fmus, Scratch};
use cosim::{
    CoSimulation, Connection, Error, Experiment, Progress, RunOptions, Scenario, Slave, Value,
    VarRef,
};

fn quiet() -> RunOptions {
    RunOptions {
        progress: Progress::Never,
        ..RunOptions::default()
    }
}

fn csv_bytes(r: &cosim::RunResult) -> Vec<u8> {
    let mut bytes = Vec::new();
    r.recording.table.write_csv(&mut bytes).unwrap();
    bytes
}

/// scenarios/fig8.toml with the Gain block between controller `i_v` and plant `i_v`,
/// written with the FMUs and connections in an order that is NOT the order of evaluation:
/// the gain first, the connection into the plant before the one into the gain.
fn fig8_with_gain(dir: &Path, gain: &str, offset: &str) -> PathBuf {
    let gain_path = gain_fmu(dir);
    let fig8 = std::fs::read_to_string(repo().join("scenarios/fig8.toml")).unwrap();
    let dist = repo().join("dist");
    let fig8 = fig8.replace("../dist", &dist.to_string_lossy());
    let (head, rest) = fig8.split_once("connections = [").unwrap();
    let (_, rest) = rest.split_once("]\n").unwrap();
    let (experiment, fmus) = rest.split_once("[[fmu]]").unwrap();
    let text = format!(
        r#"{head}connections = [
    {{ from = "gain.y", to = "plant.i_v" }},
    {{ from = "controller.i_v", to = "gain.u" }},
    {{ from = "plant.x_p", to = "controller.x_p" }},
    {{ from = "plant.v_p", to = "controller.v_p" }},
]
{experiment}[[fmu]]
name = "gain"
path = "{}"
parameters = {{ gain = {gain}, offset = {offset} }}

[[fmu]]{fmus}"#,
        gain_path.display()
    );
    let path = dir.join(format!("fig8_gain_{gain}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn a_unit_gain_between_controller_and_plant_gives_fig8_to_the_bit() {
    require_fmus();
    let dir = Scratch::new("n-fmus-fig8");
    let scenario = Scenario::load(&fig8_with_gain(dir.path(), "1", "0")).unwrap();
    let names: Vec<&str> = scenario
        .components
        .iter()
        .map(|c| c.name.as_str())
        .collect();
    assert_eq!(names, ["gain", "plant", "controller"]);
    let sim = scenario.instantiate().unwrap();
    // Stage 0: the plant's states to the controller; 1: the controller's feedthrough
    // output into the gain; 2: the gain's feedthrough output into the plant.
    let order: Vec<(usize, String)> = sim
        .exchange_order()
        .into_iter()
        .map(|(s, c)| (s, c.to_string()))
        .collect();
    assert_eq!(
        order,
        [
            (0, "plant.x_p -> controller.x_p".to_owned()),
            (0, "plant.v_p -> controller.v_p".to_owned()),
            (1, "controller.i_v -> gain.u".to_owned()),
            (2, "gain.y -> plant.i_v".to_owned()),
        ]
    );
    assert_eq!(
        sim.exchange_calls(),
        [
            "fmi2GetReal plant [1, 2]",
            "fmi2SetReal controller [0, 1]",
            "fmi2GetReal controller [5]",
            "fmi2SetReal gain [0]",
            "fmi2GetReal gain [1]",
            "fmi2SetReal plant [0]",
        ]
    );
    let r = sim.run(&scenario.experiment, &quiet()).unwrap();
    let want = std::fs::read(repo().join("scenarios/reference/fig8.csv")).unwrap();
    assert!(
        csv_bytes(&r) == want,
        "the 3-FMU loop with gain 1, offset 0 differs from scenarios/reference/fig8.csv"
    );
    assert_eq!(
        r.stats
            .per_slave
            .iter()
            .map(|s| s.slave.as_str())
            .collect::<Vec<_>>(),
        names
    );
}

#[test]
fn a_gain_of_1_1_changes_the_loop_and_is_applied_at_the_same_point() {
    require_fmus();
    let dir = Scratch::new("n-fmus-gain");
    let mut scenario = Scenario::load(&fig8_with_gain(dir.path(), "1.1", "0")).unwrap();
    scenario.outputs.push(cosim::Located {
        value: VarRef::new("plant", "i_v"),
        at: cosim::Location::default(),
    });
    scenario.outputs.push(cosim::Located {
        value: VarRef::new("gain", "u"),
        at: cosim::Location::default(),
    });
    let r = scenario.run(&quiet()).unwrap();
    let want = std::fs::read(repo().join("scenarios/reference/fig8.csv")).unwrap();
    assert!(csv_bytes(&r) != want);
    let col = |n: &str| r.recording.require(n).unwrap();
    // Recorded after the exchange: the plant's current is 1.1 times the controller's, now.
    for (k, (&plant, &controller)) in col("plant.i_v")
        .iter()
        .zip(col("controller.i_v"))
        .enumerate()
    {
        assert_eq!(
            plant.to_bits(),
            (1.1 * controller + 0.0).to_bits(),
            "row {k}"
        );
    }
    assert_eq!(col("u"), col("controller.i_v"));
    // The loop still tracks (the law corrects a 10 % valve gain error), but not identically.
    let e = col("e");
    assert!(cosim::analysis::peak_abs(e) < 1e-3);
    let fig8 = common::run_scenario("fig8.toml");
    assert!(e
        .iter()
        .zip(fig8.recording.require("e").unwrap())
        .any(|(a, b)| a != b));
}

fn block(dir: &Path, name: &str) -> Slave {
    Slave::open(name, &gain_fmu(dir)).unwrap()
}

fn connect(pairs: &[(&str, &str)]) -> Vec<Connection> {
    pairs
        .iter()
        .map(|(a, b)| Connection {
            from: VarRef::parse(a).unwrap(),
            to: VarRef::parse(b).unwrap(),
        })
        .collect()
}

#[test]
fn an_algebraic_loop_is_refused_naming_the_cycle() {
    let dir = Scratch::new("n-fmus-loop");
    // a.y = f(a.u), b.y = f(b.u), c.y = f(c.u): a -> b -> c -> a through feedthrough only
    // (named from the first connection given, whatever the search found first).
    let slaves = || {
        vec![
            block(dir.path(), "a"),
            block(dir.path(), "b"),
            block(dir.path(), "c"),
        ]
    };
    let links = connect(&[("a.y", "b.u"), ("b.y", "c.u"), ("c.y", "a.u")]);
    let e = CoSimulation::new(slaves(), &links, &[VarRef::new("a", "y")]).unwrap_err();
    let m = e.to_string();
    assert!(matches!(e, Error::Coupling { .. }), "{e:?}");
    assert!(
        m.starts_with("algebraic loop through direct feedthrough: a.y -> b.u, b.y -> c.u, c.y -> a.u (b.y depends directly on b.u; c.y depends directly on c.u; a.y depends directly on a.u"),
        "{m}"
    );
    // The integrator's output x has no feedthrough: it breaks the loop.
    let links = connect(&[("a.y", "b.u"), ("b.y", "c.u"), ("c.x", "a.u")]);
    let sim = CoSimulation::new(slaves(), &links, &[VarRef::new("a", "y")]).unwrap();
    let stages: Vec<usize> = sim.exchange_order().iter().map(|(s, _)| *s).collect();
    assert_eq!(stages, [0, 1, 2]);
    assert_eq!(sim.exchange_order()[0].1.to_string(), "c.x -> a.u");
    // A self-loop through feedthrough is a loop too.
    let e = CoSimulation::new(
        vec![block(dir.path(), "a")],
        &connect(&[("a.y", "a.u")]),
        &[],
    )
    .unwrap_err();
    assert!(
        e.to_string().starts_with(
            "algebraic loop through direct feedthrough: a.y -> a.u (a.y depends directly on a.u"
        ),
        "{e}"
    );
}

#[test]
fn an_output_without_dependencies_depends_on_every_input() {
    let dir = Scratch::new("n-fmus-deps");
    // `dependencies` left out: y may depend on every input, so y -> u of itself is a loop,
    // while with `dependencies=""` it is not.
    let vars = |deps: Option<Vec<String>>| {
        vec![
            Var::input("u", Ty::Real, 0),
            Var {
                depends_on: deps,
                ..Var::output("y", Ty::Real, 8, &[])
            },
        ]
    };
    let open =
        |name: &str, deps| Slave::open(name, &write_fmu(dir.path(), name, &vars(deps))).unwrap();
    let links = connect(&[("p.y", "q.u"), ("q.y", "p.u")]);
    let e = CoSimulation::new(vec![open("p", None), open("q", None)], &links, &[]).unwrap_err();
    assert!(e.to_string().contains("algebraic loop"), "{e}");
    let e = CoSimulation::new(
        vec![open("p", None), open("q", Some(vec!["u".into()]))],
        &links,
        &[],
    )
    .unwrap_err();
    assert!(e.to_string().contains("algebraic loop"), "{e}");
    // q.y depends on nothing: exchanged first, then p.y from the p.u just set.
    let sim =
        CoSimulation::new(vec![open("p", None), open("q", Some(vec![]))], &links, &[]).unwrap();
    let order: Vec<String> = sim
        .exchange_order()
        .iter()
        .map(|(s, c)| format!("{s}: {c}"))
        .collect();
    assert_eq!(order, ["0: q.y -> p.u", "1: p.y -> q.u"]);
}

#[test]
fn every_type_is_connected_and_a_fan_out_is_read_once() {
    let dir = Scratch::new("n-fmus-types");
    let (a, b, c) = (
        block(dir.path(), "a"),
        block(dir.path(), "b"),
        block(dir.path(), "c"),
    );
    a.set("u", &Value::Real(2.0)).unwrap();
    a.set("gain", &Value::Real(3.0)).unwrap();
    a.set("offset", &Value::Real(0.5)).unwrap();
    a.set("n_in", &Value::Integer(-7)).unwrap();
    a.set("b_in", &Value::Boolean(true)).unwrap();
    a.set("s_in", &Value::Enum("hello".into())).unwrap();
    let links = connect(&[
        ("a.y", "b.u"),
        ("a.n_out", "b.n_in"),
        ("a.b_out", "b.b_in"),
        ("a.s_out", "b.s_in"),
        ("b.s_out", "c.s_in"),
        ("a.y", "c.u"), // fan-out: a.y read once
        ("a.x", "c.gain"),
    ]);
    let e = CoSimulation::new(vec![a, b, c], &links, &[]).unwrap_err();
    assert!(e.to_string().contains("in connection a.x -> c.gain: the destination must be an input, its causality is parameter"), "{e}");
    let (a, b, c) = (
        block(dir.path(), "a"),
        block(dir.path(), "b"),
        block(dir.path(), "c"),
    );
    a.set("u", &Value::Real(2.0)).unwrap();
    a.set("gain", &Value::Real(3.0)).unwrap();
    a.set("offset", &Value::Real(0.5)).unwrap();
    a.set("n_in", &Value::Integer(-7)).unwrap();
    a.set("b_in", &Value::Boolean(true)).unwrap();
    a.set("s_in", &Value::Enum("hello".into())).unwrap();
    let record: Vec<VarRef> = ["b.y", "c.y", "b.n_out", "b.b_out", "c.x"]
        .iter()
        .map(|r| VarRef::parse(r).unwrap())
        .collect();
    let sim = CoSimulation::new(vec![a, b, c], &links[..6], &record).unwrap();
    let calls = sim.exchange_calls();
    assert_eq!(
        calls
            .iter()
            .filter(|c| c.starts_with("fmi2GetReal a"))
            .count(),
        1,
        "{calls:?}"
    );
    assert!(
        calls.contains(&"fmi2GetString a [1]".to_owned())
            && calls.contains(&"fmi2SetString c [0]".to_owned()),
        "{calls:?}"
    );
    let r = sim
        .run(
            &Experiment {
                start: 0.0,
                step: 0.5,
                stop: 2.0,
            },
            &quiet(),
        )
        .unwrap();
    let col = |n: &str| r.recording.require(n).unwrap().to_vec();
    assert_eq!(col("b.y"), [6.5; 5]);
    assert_eq!(col("c.y"), [6.5; 5]);
    assert_eq!(col("n_out"), [-7.0; 5]);
    assert_eq!(col("b_out"), [1.0; 5]);
    // c integrates its input u = 6.5 from t = 0: x = 6.5 t.
    assert_eq!(col("x"), [0.0, 3.25, 6.5, 9.75, 13.0]);
}

#[test]
fn type_mismatches_and_double_drives_name_both_ends() {
    let dir = Scratch::new("n-fmus-types-bad");
    let three = || {
        vec![
            block(dir.path(), "a"),
            block(dir.path(), "b"),
            block(dir.path(), "c"),
        ]
    };
    for (links, expected) in [
        (
            connect(&[("a.y", "b.n_in")]),
            "in connection a.y -> b.n_in: type mismatch: the output a.y of FMU a (Gain.fmu) is a Real, the input b.n_in of FMU b (Gain.fmu) is a Integer",
        ),
        (
            connect(&[("a.b_out", "c.s_in")]),
            "the output a.b_out of FMU a (Gain.fmu) is a Boolean, the input c.s_in of FMU c (Gain.fmu) is a String",
        ),
        (connect(&[("a.y", "c.u"), ("b.y", "c.u")]), "in connection b.y -> c.u: the input is already driven by a.y -> c.u"),
        (connect(&[("a.y", "d.u")]), "no FMU named \"d\" in the co-simulation (known: a, b, c)"),
    ] {
        let m = CoSimulation::new(three(), &links, &[]).unwrap_err().to_string();
        assert!(m.contains(expected), "{m}\nexpected: {expected}");
    }
    // Instance names: unique, no dots.
    let e = CoSimulation::new(vec![block(dir.path(), "a.b")], &[], &[]).unwrap_err();
    assert!(
        e.to_string()
            .contains("\"a.b\" must be non-empty and without a `.`"),
        "{e}"
    );
    // Strings cannot be recorded.
    let e = CoSimulation::new(three(), &[], &[VarRef::new("a", "s_out")]).unwrap_err();
    assert!(
        e.to_string()
            .contains("String variables cannot be recorded"),
        "{e}"
    );
}

#[test]
fn scenario_errors_of_the_n_fmu_format_name_the_line() {
    let dir = Scratch::new("n-fmus-scenario");
    let gain = gain_fmu(dir.path());
    let write = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let base = format!(
        r#"format = 2
connections = [
    {{ from = "a.y", to = "b.u" }},
    {{ from = "b.y", to = "a.u" }},
]

[experiment]
step = 0.5
stop = 1

[[fmu]]
name = "a"
path = "{0}"

[[fmu]]
name = "b"
path = "{0}"
parameters = {{ gain = 2 }}

[record]
outputs = ["a.y", "b.y"]
"#,
        gain.display()
    );
    // The loop is found when the FMUs are open: at the first connection of the cycle.
    let e = Scenario::load(&write("loop.toml", &base))
        .unwrap()
        .instantiate()
        .unwrap_err();
    assert!(
        e.to_string().contains(
            "loop.toml:3:5: algebraic loop through direct feedthrough: a.y -> b.u, b.y -> a.u"
        ),
        "{e}"
    );
    let text = base.replacen("\"b.y\", to = \"a.u\"", "\"b.n_out\", to = \"a.u\"", 1);
    let e = Scenario::load(&write("type.toml", &text))
        .unwrap()
        .instantiate()
        .unwrap_err();
    assert!(e.to_string().contains("type.toml:4:5: FMU a (Gain.fmu), variable \"u\": in connection b.n_out -> a.u: type mismatch"), "{e}");
    let text = base
        .replacen("\"b.y\", to = \"a.u\"", "\"b.x\", to = \"a.u\"", 1)
        .replacen("gain = 2", "gain = \"two\"", 1);
    let e = Scenario::load(&write("param.toml", &text))
        .unwrap()
        .instantiate()
        .unwrap_err();
    assert!(e.to_string().contains("param.toml:18:16: FMU b (Gain.fmu), variable \"gain\": type mismatch: cannot set a enumeration item \"two\""), "{e}");
    // Without the loop it runs: b.y = 2 a.y, a.u = b.x = 0 (b integrates a's zero output).
    let text = base.replacen("\"b.y\", to = \"a.u\"", "\"b.x\", to = \"a.u\"", 1);
    let r = Scenario::load(&write("good.toml", &text))
        .unwrap()
        .run(&quiet())
        .unwrap();
    assert_eq!(r.recording.table.headers, ["time", "a.y", "b.y"]);
}

#[test]
fn a_discarding_third_fmu_stops_the_run_with_its_name_and_time() {
    require_fmus();
    let dir = Scratch::new("n-fmus-discard");
    let path = fig8_with_gain(dir.path(), "1", "0");
    let text = std::fs::read_to_string(&path).unwrap().replacen(
        "offset = 0 }",
        "offset = 0, fail_time = 0.25 }",
        1,
    );
    std::fs::write(&path, text).unwrap();
    let e = Scenario::load(&path).unwrap().run(&quiet()).unwrap_err();
    let m = e.to_string();
    assert!(m.starts_with("FMU gain (Gain.fmu): fmi2DoStep(t = 0.25, h = 0.001) returned Discard at t = 0.25 s; last successful time 0.25 s"), "{m}");
    assert!(m.contains("discarding the step from t = 0.25"), "{m}");
}

/// A format-1 file (scenarios/fig8.toml as it was before format 2) still runs, to the bit.
#[test]
fn a_format_1_scenario_still_gives_fig8_to_the_bit() {
    require_fmus();
    let dir = Scratch::new("n-fmus-format-1");
    let dist = repo().join("dist");
    let text = format!(
        r#"# Fig. 8, format 1
format = 1
description = "Paper Fig. 8"
plant = "{0}/HydraulicServo.fmu"
controller = "{0}/JointSpaceController.fmu"
start = 0
step = 1e-3
stop = 1.0

[plant]
m_load = 60          # kg
x_0 = 0.10           # m, static equilibrium at the start

[controller]
m_load = 60          # kg, the controller's model of the load
reference = "quintic"
reference_space = "joint"
x_start = 0.10       # m
x_end = 0.20         # m
t_start = 0.1        # s
duration = 0.5       # s
omega = 31.41592653589793   # rad/s (10π)
zeta = 1

[record]
outputs = [
    "plant.x_p", "plant.v_p", "plant.p_1", "plant.p_2",
    "controller.x_ref", "controller.v_ref", "controller.e", "controller.i_v",
    "controller.F_cmd", "controller.saturated",
]
"#,
        dist.display()
    );
    let path = dir.path().join("fig8_v1.toml");
    std::fs::write(&path, text).unwrap();
    let r = Scenario::load(&path).unwrap().run(&quiet()).unwrap();
    let want = std::fs::read(repo().join("scenarios/reference/fig8.csv")).unwrap();
    assert!(
        csv_bytes(&r) == want,
        "the format-1 Fig. 8 differs from scenarios/reference/fig8.csv"
    );
}

/// Issue 14: the same N-FMU system through its TOML scenario and through an SSP 1.0 archive
/// (`cosim export-ssp` of it: three FMUs, the gain's direct feedthrough, parameters of all
/// three) gives identical results.
#[test]
fn the_three_fmu_loop_gives_the_same_bits_from_toml_and_from_ssp() {
    require_fmus();
    let dir = Scratch::new("n-fmus-ssp");
    let mut toml = Scenario::load(&fig8_with_gain(dir.path(), "1.1", "2e-4")).unwrap();
    toml.outputs.push(cosim::Located {
        value: VarRef::new("plant", "i_v"),
        at: cosim::Location::default(),
    });
    let archive = dir.path().join("Fig8Gain.ssp");
    cosim::ssp::export(&toml, "Fig8Gain", &archive, None).unwrap_or_else(|e| panic!("{e}"));
    let ssp = Scenario::load(&archive).unwrap();
    let names: Vec<&str> = ssp.components.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["gain", "plant", "controller"]);
    assert_eq!(ssp.connections.len(), 4);
    let (a, b) = (toml.run(&quiet()).unwrap(), ssp.run(&quiet()).unwrap());
    assert!(
        csv_bytes(&a) == csv_bytes(&b),
        "the .ssp run of the 3-FMU loop differs from its TOML run"
    );
    // And the gain's parameters arrived: the offset moves the current off the controller's.
    let (plant, controller) = (
        b.recording.require("plant.i_v").unwrap(),
        b.recording.require("controller.i_v").unwrap(),
    );
    assert!(plant
        .iter()
        .zip(controller)
        .all(|(p, c)| p.to_bits() == (1.1 * c + 2e-4).to_bits()));
}
