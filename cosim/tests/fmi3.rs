//! FMI 3.0 FMUs in the master: the project's FMI 3.0 archives (`dist/fmi3/`) loaded through
//! fmi-import's FMI 3.0 bridge (arrays flattened into their elements `i_v[1]` …), in the same
//! scenarios as the FMI 2.0 archives: Fig. 8 with the FMI 2.0 plant and the FMI 3.0 controller,
//! and the Stewart loop with both FMI 3.0, give the stored references to the bit; the Stewart
//! showcase as Model Exchange agrees with its FMI 2.0 run to 1.1e-8 of a column's size
//! (FMI 3.0 orders the platform's states array by array, FMI 2.0 leg by leg: the master's
//! sums run in another order, and its adaptive steps follow the rounding).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use common::{cosim, fmu, repo, s, scenario_path, text, Scratch};
use cosim::Table;
use std::path::{Path, PathBuf};

/// `scenarios/<name>` with the archives named in `swap` taken from `dist/fmi3/`, written
/// into `dir` (the FMU paths made absolute).
fn with_fmi3(dir: &Path, name: &str, swap: &[&str]) -> PathBuf {
    with_fmi3_edited(dir, name, swap, |t| t)
}

/// [`with_fmi3`] with the scenario's text edited by `edit` first.
fn with_fmi3_edited(
    dir: &Path,
    name: &str,
    swap: &[&str],
    edit: impl Fn(String) -> String,
) -> PathBuf {
    let mut text = edit(std::fs::read_to_string(scenario_path(name)).unwrap());
    for archive in [
        "HydraulicServo",
        "JointSpaceController",
        "StewartPlatform",
        "StewartController",
    ] {
        let from = format!("\"../dist/{archive}.fmu\"");
        let to = if swap.contains(&archive) {
            fmu(&format!("fmi3/{archive}.fmu"))
        } else {
            repo().join("dist").join(format!("{archive}.fmu"))
        };
        text = text.replace(&from, &format!("{:?}", to.display().to_string()));
    }
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn check(scenario: &Path, reference: &str) -> String {
    let reference = repo().join("scenarios/reference").join(reference);
    let out = cosim(&["check", s(scenario), "--reference", s(&reference)]);
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{stdout}\n{}", text(&out.stderr));
    assert!(stdout.contains(", 0 failed, 0 problems"), "{stdout}");
    stdout
}

#[test]
fn fig8_with_the_fmi3_controller_is_the_reference_to_the_bit() {
    let dir = Scratch::new("fmi3-fig8");
    let scenario = with_fmi3(dir.path(), "fig8.toml", &["JointSpaceController"]);
    let stdout = check(&scenario, "fig8.csv");
    assert!(stdout.contains("PASS i_v          identical"), "{stdout}");
}

#[test]
fn the_stewart_loop_in_fmi3_is_the_reference_to_the_bit() {
    let dir = Scratch::new("fmi3-stewart");
    let scenario = with_fmi3(
        dir.path(),
        "stewart_combined.toml",
        &["StewartPlatform", "StewartController"],
    );
    let stdout = check(&scenario, "stewart_combined.csv");
    assert!(
        stdout.contains("PASS p_1[6]") && stdout.contains("identical"),
        "{stdout}"
    );
}

#[test]
fn the_stewart_showcase_as_fmi3_model_exchange_agrees_with_fmi2() {
    let dir = Scratch::new("fmi3-stewart-me");
    let runs: Vec<Table> = [&[][..], &["StewartPlatform", "StewartController"][..]]
        .iter()
        .enumerate()
        .map(|(i, swap)| {
            // 0.3 s of the showcase (the sines start at 0.1 s).
            let scenario = with_fmi3_edited(dir.path(), "stewart_showcase_me.toml", swap, |t| {
                t.replacen("\nstop = 4.1", "\nstop = 0.3", 1)
            });
            let csv = dir.path().join(format!("run{i}.csv"));
            let out = cosim(&["run", s(&scenario), "--out", s(&csv)]);
            assert!(out.status.success(), "{}", text(&out.stderr));
            Table::load_csv(&csv).unwrap()
        })
        .collect();
    assert_eq!(runs[0].headers, runs[1].headers);
    let mut worst: f64 = 0.0;
    for name in &runs[0].headers {
        let (a, b) = (runs[0].column(name).unwrap(), runs[1].column(name).unwrap());
        assert_eq!(a.len(), b.len());
        let scale = a.iter().fold(1e-30f64, |m, x| m.max(x.abs()));
        for (x, y) in a.iter().zip(b) {
            worst = worst.max((x - y).abs() / scale);
        }
    }
    // Rounding-level differences in the error estimates move the adaptive steps: the two
    // runs agree to well within the integrator's relative tolerance (1e-6).
    assert!(worst < 1e-7, "worst relative difference {worst:e}");
    println!("Stewart showcase ME, FMI 3.0 against FMI 2.0: worst {worst:.1e} of a column's size");
}

/// The shipped FMI 3.0 scenario connects and records the legs as whole arrays.
#[test]
fn whole_array_connections_give_the_element_wise_reference() {
    let stdout = check(&scenario_path("stewart_fmi3.toml"), "stewart_combined.csv");
    assert!(
        stdout.contains("PASS i_v[6]") && stdout.contains("38 columns"),
        "{stdout}"
    );
    // Arrays of different sizes cannot be connected whole.
    let dir = Scratch::new("fmi3-arrays");
    let scenario = std::fs::read_to_string(scenario_path("stewart_fmi3.toml"))
        .unwrap()
        .replace("\"plant.v_p\", to", "\"plant.r\", to")
        .replace(
            "\"../dist/",
            &format!("\"{}/", repo().join("dist").display()),
        );
    let path = dir.path().join("bad.toml");
    std::fs::write(&path, scenario).unwrap();
    let out = cosim(&["run", s(&path), "--out", s(&dir.path().join("x.csv"))]);
    let stderr = text(&out.stderr);
    assert!(!out.status.success());
    assert!(stderr.contains("bad.toml:9:"), "{stderr}");
}

#[test]
fn the_importer_flattens_arrays_and_sets_elements() {
    use fmi_import::{Fmu, Status};
    let dir = Scratch::new("fmi3-import");
    let platform = Fmu::open(&fmu("fmi3/StewartPlatform.fmu"), dir.path()).unwrap();
    assert_eq!(platform.fmi_version(), "3.0");
    assert!(platform.version().starts_with("3."));
    let md = platform.model_description();
    let names: Vec<&str> = md.model_variables.iter().map(|v| v.name.as_str()).collect();
    for n in [
        "i_v[1]",
        "i_v[6]",
        "x_p[3]",
        "der(p_1[2])",
        "time",
        "event_indicators[24]",
    ] {
        assert!(names.contains(&n), "{n} not in {names:?}");
    }
    let fmi2 = Fmu::open(&fmu("StewartPlatform.fmu"), &dir.path().join("2")).unwrap();
    assert_eq!(
        md.model_structure.derivatives.len(),
        fmi2.model_description().model_structure.derivatives.len()
    );
    // One element of the current array set, the others kept at their start (0): leg 4 moves.
    let slave = platform.instantiate("p", false, true).unwrap();
    assert_eq!(slave.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(slave.enter_initialization_mode(), Status::Ok);
    assert_eq!(slave.exit_initialization_mode(), Status::Ok);
    let (iv4, _) = platform.value_reference("i_v[4]").unwrap();
    assert_eq!(slave.set_real(&[iv4], &[5e-3]).unwrap(), Status::Ok);
    for n in 0..20 {
        assert_eq!(slave.do_step(f64::from(n) * 1e-3, 1e-3, true), Status::Ok);
    }
    let vrs: Vec<u32> = (1..=6)
        .map(|k| platform.value_reference(&format!("v_p[{k}]")).unwrap().0)
        .collect();
    let mut v = [0.0; 6];
    assert_eq!(slave.get_real(&vrs, &mut v).unwrap(), Status::Ok);
    let fastest = v.iter().map(|x| x.abs()).fold(0.0, f64::max);
    assert!(v[3].abs() == fastest && fastest > 1e-4, "{v:?}");
    let mut i = [0.0; 1];
    assert_eq!(slave.get_real(&[iv4], &mut i).unwrap(), Status::Ok);
    assert_eq!(i[0], 5e-3);
    // An FMU state taken and restored through the bridge.
    let state = slave.get_fmu_state().unwrap();
    let bytes = slave.serialize_fmu_state(&state).unwrap();
    assert!(!bytes.is_empty());
    assert_eq!(slave.do_step(0.02, 1e-3, true), Status::Ok);
    assert_eq!(slave.set_fmu_state(&state).unwrap(), Status::Ok);
    // A wrong type is refused with the FMU's (or the bridge's) reason in the log.
    let mut k = [0];
    assert!(slave.get_integer(&[iv4], &mut k).unwrap() != Status::Ok);
    assert!(!slave.take_log().is_empty());
}

#[test]
fn validate_checks_fmi3_archives_by_the_fmi3_rules() {
    let archives: Vec<PathBuf> = [
        "HydraulicServo",
        "JointSpaceController",
        "StewartPlatform",
        "StewartController",
    ]
    .iter()
    .map(|n| fmu(&format!("fmi3/{n}.fmu")))
    .collect();
    let args: Vec<&str> = std::iter::once("validate")
        .chain(archives.iter().map(|p| s(p)))
        .collect();
    let out = cosim(&args);
    assert!(out.status.success(), "{}", text(&out.stdout));
    assert_eq!(text(&out.stdout).matches(": no problems").count(), 4);
    // A description whose output lost its <Output> entry and whose derivative names nothing.
    let dir = Scratch::new("fmi3-validate");
    let unpacked = dir.path().join("plant");
    fmi_import::unpack(&archives[0], &unpacked).unwrap();
    let md = unpacked.join("modelDescription.xml");
    let xml = std::fs::read_to_string(&md).unwrap();
    let first_output = xml.find("<Output ").unwrap();
    let end = first_output + xml[first_output..].find("/>").unwrap() + 2;
    let broken = format!("{}{}", &xml[..first_output], &xml[end..]).replacen(
        "derivative=\"",
        "derivative=\"9999",
        1,
    );
    std::fs::write(&md, broken).unwrap();
    let out = cosim(&["validate", s(&unpacked)]);
    let stdout = text(&out.stdout);
    assert!(!out.status.success(), "{stdout}");
    assert!(
        stdout.contains("an output without an <Output> entry (FMI 3.0 §2.4.8)"),
        "{stdout}"
    );
    assert!(
        stdout.contains("is not a value reference of a variable (FMI 3.0 §2.4.7.4)"),
        "{stdout}"
    );
}

/// An SSP archive of FMI 3.0 FMUs connected as whole arrays: the export writes the elements'
/// connectors, and the archive runs to the scenario's CSV, to the bit.
#[test]
fn an_ssp_of_fmi3_fmus_runs_as_its_scenario() {
    let dir = Scratch::new("fmi3-ssp");
    let (ssp, from_ssp, from_toml) = (
        dir.path().join("s.ssp"),
        dir.path().join("ssp.csv"),
        dir.path().join("toml.csv"),
    );
    let scenario = scenario_path("stewart_fmi3.toml");
    for args in [
        vec!["export-ssp", s(&scenario), "--out", s(&ssp)],
        vec!["run", s(&ssp), "--out", s(&from_ssp)],
        vec!["run", s(&scenario), "--out", s(&from_toml)],
    ] {
        let out = cosim(&args);
        assert!(out.status.success(), "{args:?}: {}", text(&out.stderr));
    }
    assert!(std::fs::read(&from_ssp).unwrap() == std::fs::read(&from_toml).unwrap());
}
