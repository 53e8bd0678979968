//! Failure paths: every error names the FMU, the variable, the time or the scenario line.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use std::io::Write;

use common::{require_fmus, Scratch};
use cosim::{
    default_coupling, CoSimulation, Connection, Error, Experiment, Progress, RunOptions, Scenario,
    Slave, Value, VarRef, CONTROLLER, PLANT,
};
use fmi_import::{ImportError, Status};

fn slaves() -> (Slave, Slave) {
    let (p, c) = require_fmus();
    (
        Slave::open(PLANT, &p).unwrap(),
        Slave::open(CONTROLLER, &c).unwrap(),
    )
}

fn quiet() -> RunOptions {
    RunOptions {
        progress: Progress::Never,
        ..RunOptions::default()
    }
}

fn record() -> Vec<VarRef> {
    vec![VarRef::new(PLANT, "x_p"), VarRef::new(CONTROLLER, "e")]
}

#[test]
fn a_missing_variable_in_a_connection_is_named() {
    let (plant, controller) = slaves();
    let mut links = default_coupling();
    links[1] = Connection::new((PLANT, "v_piston"), (CONTROLLER, "v_p"));
    let e = CoSimulation::new(vec![plant, controller], &links, &record()).unwrap_err();
    assert!(
        matches!(&e, Error::UnknownVariable { fmu, variable, .. } if fmu == "plant (HydraulicServo.fmu)" && variable == "v_piston"),
        "{e:?}"
    );
    assert_eq!(
        e.to_string(),
        "FMU plant (HydraulicServo.fmu) has no variable named \"v_piston\" (in connection plant.v_piston -> controller.v_p)"
    );
}

#[test]
fn a_missing_variable_in_the_record_list_is_named() {
    let (plant, controller) = slaves();
    let rec = vec![VarRef::new(PLANT, "x_p"), VarRef::new(CONTROLLER, "error")];
    let e = CoSimulation::new(vec![plant, controller], &default_coupling(), &rec).unwrap_err();
    assert_eq!(
        e.to_string(),
        "FMU controller (JointSpaceController.fmu) has no variable named \"error\" (in the record list)"
    );
    let (plant, controller) = slaves();
    let rec = vec![VarRef::new("valve", "x")];
    let e = CoSimulation::new(vec![plant, controller], &default_coupling(), &rec).unwrap_err();
    assert_eq!(
        e.to_string(),
        "no FMU named \"valve\" in the co-simulation (known: plant, controller)"
    );
}

#[test]
fn connection_type_and_causality_mismatches_are_refused() {
    // Boolean output -> Real input.
    let (plant, controller) = slaves();
    let links = [Connection::new((CONTROLLER, "saturated"), (PLANT, "i_v"))];
    let e = CoSimulation::new(vec![plant, controller], &links, &record()).unwrap_err();
    let m = e.to_string();
    assert!(matches!(e, Error::Variable { .. }), "{e:?}");
    assert!(m.contains("type mismatch"), "{m}");
    assert!(
        m.contains("saturated") && m.contains("Boolean") && m.contains("Real"),
        "{m}"
    );
    assert!(
        m.contains("plant (HydraulicServo.fmu)")
            && m.contains("controller (JointSpaceController.fmu)"),
        "{m}"
    );
    // Source not an output, destination not an input, an input driven twice.
    for (links, expected) in [
        (
            vec![Connection::new((PLANT, "i_v"), (CONTROLLER, "x_p"))],
            "the source must be an output, its causality is input",
        ),
        (
            vec![Connection::new((PLANT, "x_p"), (CONTROLLER, "e"))],
            "the destination must be an input, its causality is output",
        ),
        (
            vec![
                Connection::new((PLANT, "x_p"), (CONTROLLER, "x_p")),
                Connection::new((PLANT, "y_tip"), (CONTROLLER, "x_p")),
            ],
            "the input is already driven by plant.x_p -> controller.x_p",
        ),
    ] {
        let (plant, controller) = slaves();
        let m = CoSimulation::new(vec![plant, controller], &links, &record())
            .unwrap_err()
            .to_string();
        assert!(m.contains(expected), "{m}");
    }
}

#[test]
fn parameter_values_are_type_checked_and_enumerations_resolved() {
    let (plant, controller) = slaves();
    // A Real on an Enumeration.
    let m = controller
        .set("reference", &Value::Real(4.0))
        .unwrap_err()
        .to_string();
    assert_eq!(
        m,
        "FMU controller (JointSpaceController.fmu), variable \"reference\": type mismatch: cannot set a Real value 4 on a variable of type Enumeration (Reference)"
    );
    // Unknown item, number outside the items.
    let m = controller
        .set("reference", &Value::Enum("ramp".into()))
        .unwrap_err()
        .to_string();
    assert!(m.contains("\"ramp\" is not an item of enumeration Reference (items: external, hold, step, quintic, sine)"), "{m}");
    let m = controller
        .set("reference_space", &Value::Integer(4))
        .unwrap_err()
        .to_string();
    assert!(
        m.contains("4 is not a value of enumeration ReferenceSpace (1 = joint, 2 = beam, 3 = tip)"),
        "{m}"
    );
    // Items by name and by number (checked below, in initialization mode).
    controller
        .set("reference", &Value::Enum("sine".into()))
        .unwrap();
    controller.set("flow_velocity", &Value::Integer(1)).unwrap();
    assert_eq!(
        controller
            .enumeration_value("reference_space", "tip")
            .unwrap(),
        3
    );
    // Boolean on a Real, Real on a Boolean, an Integer on a Real is converted.
    assert!(plant
        .set("m_load", &Value::Boolean(true))
        .unwrap_err()
        .to_string()
        .contains("cannot set a Boolean value true on a variable of type Real"));
    assert!(controller
        .set("leakage_compensation", &Value::Real(1.0))
        .is_err());
    plant.set("m_load", &Value::Integer(75)).unwrap();
    // Outputs and calculated parameters cannot be set.
    let m = plant.set("K_1", &Value::Real(1.0)).unwrap_err().to_string();
    assert!(m.contains("causality is calculatedParameter"), "{m}");
    assert!(plant
        .set("no_such_parameter", &Value::Real(1.0))
        .unwrap_err()
        .to_string()
        .contains("no variable named \"no_such_parameter\""));
    // FMI 2.0 allows fmi2Get* only from initialization mode on.
    for s in [&plant, &controller] {
        assert!(s
            .instance()
            .setup_experiment(None, 0.0, None)
            .is_ok_or_warning());
        assert!(s.instance().enter_initialization_mode().is_ok_or_warning());
    }
    assert_eq!(controller.get_integer("reference").unwrap(), 5);
    assert_eq!(controller.get_integer("flow_velocity").unwrap(), 1);
    assert_eq!(plant.get_real("m_load").unwrap(), 75.0);
    assert!(controller
        .get_real("reference")
        .unwrap_err()
        .to_string()
        .contains("variable \"reference\": is of type Enumeration (Reference), not Real"));

    // A value the FMU itself refuses (fmi2Error): its own message comes back.
    let (_, fresh) = slaves();
    let e = fresh.set("omega", &Value::Real(0.0)).unwrap_err();
    let m = e.to_string();
    assert!(
        matches!(
            e,
            Error::Fmu {
                status: Status::Error,
                ..
            }
        ),
        "{e:?}"
    );
    assert_eq!(
        m,
        "FMU controller (JointSpaceController.fmu): fmi2SetReal(omega = 0.0) returned Error; FMU message: [Error] logStatusError: fmi2SetReal: omega must be positive (got 0)"
    );
}

/// A tip-space sine the beam cannot reach: the controller's fmi2DoStep discards once the
/// reference leaves |y| < r_3 = 1.64 m. With x_start = 0, amplitude 2 m, 10 Hz from
/// t_start = 0.1 s, y = 2·sin(2π·10·(t − 0.1)) passes 1.64 m at t = 0.1 + asin(0.82)/(20π)
/// ≈ 0.1153 s.
#[test]
fn a_discarding_fmu_stops_the_run_with_its_time_and_message() {
    let (plant, controller) = slaves();
    for (name, value) in [
        ("reference", Value::Enum("sine".into())),
        ("reference_space", Value::Enum("tip".into())),
        ("x_start", Value::Real(0.0)),
        ("x_end", Value::Real(0.0)),
        ("amplitude", Value::Real(2.0)),
        ("frequency", Value::Real(10.0)),
        ("t_start", Value::Real(0.1)),
    ] {
        controller.set(name, &value).unwrap();
    }
    let sim = CoSimulation::new(vec![plant, controller], &default_coupling(), &record()).unwrap();
    let e = sim
        .run(
            &Experiment {
                start: 0.0,
                step: 1e-3,
                stop: 1.0,
            },
            &quiet(),
        )
        .unwrap_err();
    let m = e.to_string();
    println!("{m}");
    let Error::Fmu {
        fmu,
        call,
        status,
        time,
        last_successful_time,
        messages,
    } = &e
    else {
        panic!("expected an FMU error, got {e:?}");
    };
    assert_eq!(fmu, "controller (JointSpaceController.fmu)");
    assert_eq!(*status, Status::Discard);
    assert!(call.starts_with("fmi2DoStep(t = 0.11"), "{call}");
    let t = time.unwrap();
    assert!((0.110..=0.1165).contains(&t), "failed at t = {t}");
    assert_eq!(*last_successful_time, Some(t));
    assert!(
        messages.iter().any(|m| m.contains("out of reach")),
        "{messages:?}"
    );
    assert!(
        m.contains("returned Discard") && m.contains(&format!("last successful time {t} s")),
        "{m}"
    );
}

#[test]
fn an_off_grid_experiment_or_a_failing_initialization_is_an_error() {
    let (plant, controller) = slaves();
    let sim = CoSimulation::new(vec![plant, controller], &default_coupling(), &record()).unwrap();
    let e = sim
        .run(
            &Experiment {
                start: 0.0,
                step: 3e-3,
                stop: 0.01,
            },
            &quiet(),
        )
        .unwrap_err();
    assert_eq!(
        e.to_string(),
        "invalid experiment: stop − start = 0.01 s is not a whole number of steps of 0.003 s (3.3333333333333335 steps)"
    );
    // A 10 t load the actuator cannot hold: the plant finds no static equilibrium.
    let (plant, controller) = slaves();
    plant.set("m_load", &Value::Real(1e4)).unwrap();
    let sim = CoSimulation::new(vec![plant, controller], &default_coupling(), &record()).unwrap();
    let e = sim
        .run(
            &Experiment {
                start: 0.0,
                step: 1e-3,
                stop: 0.01,
            },
            &quiet(),
        )
        .unwrap_err();
    let m = e.to_string();
    println!("{m}");
    assert!(
        matches!(
            &e,
            Error::Fmu {
                status: Status::Error,
                ..
            }
        ),
        "{e:?}"
    );
    assert!(
        m.starts_with("FMU plant (HydraulicServo.fmu): fmi2")
            && m.contains("InitializationMode returned Error"),
        "{m}"
    );
    assert!(m.contains("no static equilibrium"), "{m}");
}

#[test]
fn an_archive_entry_escaping_the_folder_is_refused() {
    let dir = Scratch::new("escape");
    let archive = dir.path().join("Evil.fmu");
    let escapee = format!("cosim-escape-{}.txt", std::process::id());
    {
        use zip::write::SimpleFileOptions;
        let mut zip = zip::ZipWriter::new(std::fs::File::create(&archive).unwrap());
        let options =
            SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
        zip.start_file("modelDescription.xml", options).unwrap();
        zip.write_all(b"<fmiModelDescription fmiVersion=\"2.0\"/>")
            .unwrap();
        zip.start_file(format!("../{escapee}"), options).unwrap();
        zip.write_all(b"escaped").unwrap();
        zip.finish().unwrap();
    }
    let e = Slave::open(PLANT, &archive).unwrap_err();
    let m = e.to_string();
    assert!(
        matches!(&e, Error::Import { source, .. } if matches!(**source, ImportError::UnsafeEntry { .. })),
        "{e:?}"
    );
    assert!(
        m.starts_with("FMU plant (Evil.fmu): cannot unpack and load"),
        "{m}"
    );
    assert!(
        m.contains(&format!("refusing archive entry \"../{escapee}\"")),
        "{m}"
    );
    assert!(!std::env::temp_dir().join(&escapee).exists());
    assert!(!dir.path().parent().unwrap().join(&escapee).exists());
}

#[test]
fn a_malformed_or_missing_archive_is_a_clear_error() {
    let dir = Scratch::new("malformed");
    let archive = dir.path().join("Broken.fmu");
    std::fs::write(&archive, b"this is not a zip file").unwrap();
    let m = Slave::open(CONTROLLER, &archive).unwrap_err().to_string();
    assert!(
        m.starts_with("FMU controller (Broken.fmu): cannot unpack and load"),
        "{m}"
    );
    assert!(m.contains("cannot read FMU archive"), "{m}");
    let m = Slave::open(CONTROLLER, &dir.path().join("Missing.fmu"))
        .unwrap_err()
        .to_string();
    assert!(
        m.contains("Missing.fmu") && m.contains("scripts/build-fmus.sh"),
        "{m}"
    );
}

#[test]
fn the_unpacked_folder_is_removed_on_drop() {
    let (plant, controller) = slaves();
    let dirs = [
        plant.unpacked_dir().to_path_buf(),
        controller.unpacked_dir().to_path_buf(),
    ];
    assert_ne!(dirs[0], dirs[1]);
    assert!(dirs
        .iter()
        .all(|d| d.join("modelDescription.xml").is_file()));
    drop((plant, controller));
    assert!(dirs.iter().all(|d| !d.exists()), "{dirs:?}");
}

#[test]
fn scenario_errors_carry_the_line_number() {
    require_fmus();
    let dir = Scratch::new("scenario");
    let base = std::fs::read_to_string(common::scenario_path("fig8.toml")).unwrap();
    // Paths in the copy must still find dist/: point them at the repository's.
    let dist = common::repo().join("dist");
    let base = base
        .replace(
            "../dist/HydraulicServo.fmu",
            &dist.join("HydraulicServo.fmu").to_string_lossy(),
        )
        .replace(
            "../dist/JointSpaceController.fmu",
            &dist.join("JointSpaceController.fmu").to_string_lossy(),
        );
    let line_of =
        |text: &str, needle: &str| text.lines().position(|l| l.contains(needle)).unwrap() + 1;
    let write = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p
    };

    // Syntax and format errors (no FMU needed).
    let text = base.replacen("stop = 1.0", "stop = 1.0 s", 1);
    let e = Scenario::load(&write("syntax.toml", &text)).unwrap_err();
    let line = line_of(&text, "stop = 1.0 s");
    assert!(e.to_string().contains(&format!("syntax.toml:{line}:8: string values must be quoted, expected literal string (at `1.0 s`)")), "{e}");
    let text = base.replacen("format = 2", "format = 3", 1);
    let e = Scenario::load(&write("format.toml", &text)).unwrap_err();
    assert!(
        e.to_string().contains(&format!(
            "format.toml:{}:10: unsupported format version 3",
            line_of(&text, "format = 3")
        )),
        "{e}"
    );
    let text = base.replacen("\nzeta = 1\n", "\nzeta = 1\ngain = 3\n", 1);
    let e = Scenario::load(&write("unknown.toml", &text));
    // An unknown parameter is only known to be unknown by the FMU: reported at instantiation.
    let e = e.unwrap().instantiate().unwrap_err();
    let m = e.to_string();
    assert!(m.contains(&format!("unknown.toml:{}:1: FMU controller (JointSpaceController.fmu) has no variable named \"gain\"", line_of(&text, "gain = 3"))), "{m}");
    // A bad enumeration item, a bad output name.
    let text = base.replacen("reference = \"quintic\"", "reference = \"quintik\"", 1);
    let m = Scenario::load(&write("item.toml", &text))
        .unwrap()
        .instantiate()
        .unwrap_err()
        .to_string();
    assert!(
        m.contains(&format!(
            "item.toml:{}:1: FMU controller",
            line_of(&text, "quintik")
        )) && m.contains("not an item of enumeration Reference"),
        "{m}"
    );
    let text = base.replacen("\"plant.p_2\"", "\"plant.p_3\"", 1);
    let m = Scenario::load(&write("output.toml", &text))
        .unwrap()
        .instantiate()
        .unwrap_err()
        .to_string();
    assert!(
        m.contains(&format!(
            "output.toml:{}:44: FMU plant (HydraulicServo.fmu) has no variable named \"p_3\"",
            line_of(&text, "plant.p_3")
        )),
        "{m}"
    );
    // The unmodified copy works.
    let r = Scenario::load(&write("good.toml", &base)).unwrap();
    assert_eq!(r.fmu_of(PLANT), Some(&dist.join("HydraulicServo.fmu")));
}
