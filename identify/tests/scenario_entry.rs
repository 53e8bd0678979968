//! The scenario entry `identify` writes (`KIND.toml`) is the plant's `[[fmu]]` entry of a
//! format-2 scenario file: put in place of the plant's entry of `scenarios/fig8.toml`, the
//! master reads it and the plant gets exactly the estimates.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use identify::output::ParamSet;
use test_support::{repo, TempDir};

#[test]
fn the_written_entry_replaces_the_plants_entry_of_a_scenario() {
    let mut estimates = ParamSet::default();
    estimates.comments.push("identify hose: a test".into());
    estimates.push("R_11", 6.57e8, "± 1e6");
    estimates.push("C_11", 1.072e-12, "");
    let fig8 = std::fs::read_to_string(repo().join("scenarios/fig8.toml")).unwrap();
    let start = fig8
        .find("[[fmu]]\nname = \"plant\"")
        .expect("fig8.toml's plant entry");
    let end = start + fig8[start..].find("\n[[fmu]]").unwrap() + 1;
    let scenario = format!(
        "{}{}\n{}",
        &fig8[..start],
        estimates.to_toml(),
        &fig8[end..]
    );
    let dir = TempDir::new("identify-scenario-entry");
    let path = dir.path().join("fig8_estimated.toml");
    std::fs::write(&path, &scenario).unwrap();
    let system = cosim::Scenario::load(&path).unwrap_or_else(|e| panic!("{e}\n{scenario}"));
    let plant = system
        .components
        .iter()
        .find(|c| c.name == "plant")
        .unwrap();
    assert!(
        plant.fmu.ends_with("HydraulicServo.fmu"),
        "{}",
        plant.fmu.display()
    );
    let set: Vec<(&str, &cosim::Value)> = plant
        .parameters
        .iter()
        .map(|p| (p.name.as_str(), &p.value))
        .collect();
    assert_eq!(
        set,
        [
            ("R_11", &cosim::Value::Real(6.57e8)),
            ("C_11", &cosim::Value::Real(1.072e-12))
        ]
    );
    assert_eq!(system.components.len(), 2);
}
