//! The master on FMUs it did not write: the reference-shaped C test FMUs of fmi-import
//! (`fmi-import/tests/c/reference/`) as the scenario's pair. BouncingBall, whose model
//! description lists a parameter as a dependency, loads with one warning on stderr and
//! bounces; Feedthrough passes the ball's height through and counts seconds. `cosim check`
//! stays strict: the same warning fails it.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use common::{cosim_in, reference_fmu_archive, text, Scratch};
use cosim::Table;

const SCENARIO: &str = r#"format = 1
description = "BouncingBall and Feedthrough, reference-shaped test FMUs"
plant = "BouncingBall.fmu"
controller = "Feedthrough.fmu"
step = 0.01
stop = 3
connections = [
    "plant.h -> controller.Float64_continuous_input",
    "plant.v -> controller.Float64_discrete_input",
]

[plant]
e = 0.5

[controller]
Float64_fixed_parameter = 2.5
Int32_parameter = 7
Boolean_parameter = true
Enumeration_parameter = "second"
Int32_input = 5
Boolean_input = true
Enumeration_input = "third"

[record]
outputs = [
    "plant.h", "plant.v",
    "controller.Float64_continuous_output", "controller.Float64_discrete_output",
    "controller.counter", "controller.Int32_output", "controller.Enumeration_output",
    "controller.Boolean_output", "controller.Int32_parameter",
]
"#;

#[test]
fn the_reference_fmus_run_as_the_scenario_pair_with_the_load_warning() {
    let dir = Scratch::new("reference-pair");
    let ball = reference_fmu_archive(dir.path(), "BouncingBall");
    reference_fmu_archive(dir.path(), "Feedthrough");
    let scenario = dir.path().join("pair.toml");
    std::fs::write(&scenario, SCENARIO).unwrap();

    let out = cosim_in(dir.path(), &["run", "pair.toml", "--out", "pair.csv"]);
    let stderr = text(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    // One warning, once, for BouncingBall only, naming the file (as the scenario resolves
    // it) and the rule.
    let warnings: Vec<&str> = stderr
        .lines()
        .filter(|l| l.starts_with("cosim: warning: "))
        .collect();
    assert_eq!(warnings.len(), 1, "{stderr}");
    let expected =
        "cosim: warning: BouncingBall.fmu: ModelStructure/Derivatives: Unknown variable \"der(v)\"";
    assert!(warnings[0].starts_with(expected), "{}", warnings[0]);
    assert!(
        warnings[0].contains("\"g\"") && warnings[0].ends_with("(FMI 2.0 §2.2.8)"),
        "{}",
        warnings[0]
    );

    let table = Table::load_csv(&dir.path().join("pair.csv")).unwrap();
    let col = |name: &str| {
        table
            .column(name)
            .unwrap_or_else(|| panic!("no column {name} in {:?}", table.headers))
    };
    let (time, h, v) = (col("time"), col("h"), col("v"));
    assert_eq!(time.len(), 301);
    let mut rebounds = 0;
    for k in 0..time.len() {
        let t = time[k];
        assert!(h[k] >= -1e-12, "t = {t}: h = {}", h[k]);
        // Connections are applied before recording: the outputs are this row's h and v.
        assert_eq!(col("Float64_continuous_output")[k], h[k], "t = {t}");
        assert_eq!(col("Float64_discrete_output")[k], v[k], "t = {t}");
        assert_eq!(col("counter")[k], 1.0 + (t + 1e-9).floor(), "t = {t}");
        assert_eq!(
            [
                col("Int32_output")[k],
                col("Enumeration_output")[k],
                col("Boolean_output")[k],
                col("Int32_parameter")[k]
            ],
            [5.0, 3.0, 1.0, 7.0],
            "t = {t}"
        );
        if k > 0 && v[k - 1] < 0.0 && v[k] > 0.0 {
            rebounds += 1;
        }
    }
    // e = 0.5 from the scenario: five rebounds, then the ball rests (with the default
    // e = 0.7 it would still bounce at 3 s).
    assert_eq!(rebounds, 5);
    assert_eq!((h[300], v[300]), (0.0, 0.0));

    // cosim check is strict: the same run, compared with itself, fails on the warning.
    let out = cosim_in(
        dir.path(),
        &["check", "pair.toml", "--reference", "pair.csv"],
    );
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}");
    assert!(
        stdout.contains(
            "PROBLEM FMU plant (BouncingBall.fmu): model description: ModelStructure/Derivatives"
        ),
        "{stdout}"
    );
    assert!(
        stdout.contains("FAILED: 10 columns compared, 0 failed, 1 problems"),
        "{stdout}"
    );

    // Two slaves of one FMU file: the warning is printed once.
    let twice = "format = 1\nplant = \"BouncingBall.fmu\"\ncontroller = \"BouncingBall.fmu\"\nstep = 0.5\nstop = 1\n\
                 connections = []\n[record]\noutputs = [\"plant.h\", \"controller.h\"]\n";
    std::fs::write(dir.path().join("twice.toml"), twice).unwrap();
    let out = cosim_in(dir.path(), &["run", "twice.toml"]);
    let stderr = text(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert_eq!(
        stderr.matches("cosim: warning: BouncingBall.fmu: ").count(),
        1,
        "{stderr}"
    );

    // And cosim validate on the archive reports it.
    let out = cosim_in(dir.path(), &["validate", ball.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stdout).contains("warning: ModelStructure/Derivatives"),
        "{}",
        text(&out.stdout)
    );
}
