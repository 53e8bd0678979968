//! SSP 1.0 archives: `cosim export-ssp` of the shipped scenarios runs to the TOML scenario's
//! CSV bit for bit, builds the same `System`, is byte-reproducible (and is what
//! `scripts/build-fmus.sh` ships in `dist/`); bad SSPs fail naming the element.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use std::io::Write;
use std::path::{Path, PathBuf};

use common::{cosim, repo, require_fmus, scenario_path, Scratch};
use cosim::ssp::{self, Options};
use cosim::{Progress, RunOptions, System, Value};

fn quiet() -> RunOptions {
    RunOptions {
        progress: Progress::Never,
        ..RunOptions::default()
    }
}

fn csv(system: &System) -> String {
    let result = system
        .run(&quiet())
        .unwrap_or_else(|e| panic!("{}: {e}", system.path.display()));
    let mut out = Vec::new();
    result.recording.table.write_csv(&mut out).unwrap();
    String::from_utf8(out).unwrap()
}

/// `scenarios/<toml>` exported to `<dir>/<name>.ssp`.
fn export(dir: &Path, toml: &str, name: &str) -> PathBuf {
    let system = System::load(&scenario_path(toml)).unwrap();
    let out = dir.join(format!("{name}.ssp"));
    ssp::export(&system, name, &out, None).unwrap_or_else(|e| panic!("{e}"));
    out
}

#[test]
fn exported_scenarios_run_to_the_same_csv_bit_for_bit() {
    require_fmus();
    let dir = Scratch::new("ssp-same");
    for (toml, name) in [
        ("fig8.toml", "Fig8"),
        ("stewart_showcase.toml", "StewartShowcase"),
    ] {
        let archive = export(dir.path(), toml, name);
        let from_toml = csv(&System::load(&scenario_path(toml)).unwrap());
        let from_ssp = csv(&System::load(&archive).unwrap());
        assert!(
            from_toml == from_ssp,
            "{toml}: the .ssp run differs from the TOML run"
        );
    }
    // And so the stored reference of Fig. 8.
    let reference = std::fs::read_to_string(repo().join("scenarios/reference/fig8.csv")).unwrap();
    assert!(csv(&System::load(&dir.path().join("Fig8.ssp")).unwrap()) == reference);
}

/// The same system: components, parameters (as set: the TOML integer 60 on a Real is the
/// SSV's Real 60; an enumeration item by name is its value), connections, record list,
/// experiment.
#[test]
fn the_ssp_system_is_the_toml_system() {
    require_fmus();
    let dir = Scratch::new("ssp-system");
    let archive = export(dir.path(), "fig8.toml", "Fig8");
    let toml = System::load(&scenario_path("fig8.toml")).unwrap();
    let ssp = System::load(&archive).unwrap();
    assert_eq!(ssp.experiment, toml.experiment);
    assert_eq!(ssp.description, toml.description);
    let connections = |s: &System| {
        s.connections
            .iter()
            .map(|c| c.value.clone())
            .collect::<Vec<_>>()
    };
    assert_eq!(connections(&ssp), connections(&toml));
    let outputs = |s: &System| {
        s.outputs
            .iter()
            .map(|o| o.value.clone())
            .collect::<Vec<_>>()
    };
    assert_eq!(outputs(&ssp), outputs(&toml));
    assert_eq!(ssp.components.len(), toml.components.len());
    let as_set = |v: &Value, name: &str| match (v, name) {
        (Value::Integer(n), "m_load" | "zeta") => Value::Real(f64::from(*n)),
        (Value::Enum(item), "reference") if item == "quintic" => Value::Integer(4),
        (Value::Enum(item), "reference_space") if item == "joint" => Value::Integer(1),
        (v, _) => v.clone(),
    };
    for (a, b) in ssp.components.iter().zip(&toml.components) {
        assert_eq!(a.name, b.name);
        assert_eq!(a.fmu.file_name(), b.fmu.file_name());
        let pa: Vec<(String, Value)> = a
            .parameters
            .iter()
            .map(|p| (p.name.clone(), p.value.clone()))
            .collect();
        let pb: Vec<(String, Value)> = b
            .parameters
            .iter()
            .map(|p| (p.name.clone(), as_set(&p.value, &p.name)))
            .collect();
        assert_eq!(pa, pb, "{}", a.name);
        assert_eq!(
            a.connectors.len(),
            3,
            "{}: the three connected variables",
            a.name
        );
    }
}

#[test]
fn export_is_byte_reproducible_and_is_what_dist_ships() {
    require_fmus();
    let (a, b) = (Scratch::new("ssp-repro-a"), Scratch::new("ssp-repro-b"));
    for (toml, name) in [
        ("fig8.toml", "Fig8"),
        ("stewart_showcase.toml", "StewartShowcase"),
    ] {
        let bytes = std::fs::read(export(a.path(), toml, name)).unwrap();
        assert!(
            bytes == std::fs::read(export(b.path(), toml, name)).unwrap(),
            "{name}"
        );
        // scripts/build-fmus.sh writes dist/<name>.ssp after the FMUs.
        let shipped = repo().join("dist").join(format!("{name}.ssp"));
        match std::fs::read(&shipped) {
            Ok(s) => assert!(
                s == bytes,
                "{} is not what `cosim export-ssp scenarios/{toml}` writes now",
                shipped.display()
            ),
            Err(_) => eprintln!(
                "SKIPPED: {} not built (scripts/build-fmus.sh writes it)",
                shipped.display()
            ),
        }
    }
}

/// The exported Fig. 8 SSD and its FMUs, to be altered.
struct Fixture {
    dir: Scratch,
    ssd: String,
}

impl Fixture {
    fn new(tag: &str) -> Fixture {
        require_fmus();
        let dir = Scratch::new(tag);
        let archive = export(dir.path(), "fig8.toml", "Fig8");
        let mut zip = zip::ZipArchive::new(std::fs::File::open(&archive).unwrap()).unwrap();
        let mut ssd = String::new();
        std::io::Read::read_to_string(&mut zip.by_name("SystemStructure.ssd").unwrap(), &mut ssd)
            .unwrap();
        Fixture { dir, ssd }
    }

    /// An archive of `ssd` and the FMUs (plus `extra` files).
    fn archive(&self, ssd: &str, extra: &[(&str, &str)]) -> PathBuf {
        let path = self.dir.path().join("bad.ssp");
        let mut zip = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
        let options = zip::write::SimpleFileOptions::default();
        zip.start_file("SystemStructure.ssd", options).unwrap();
        zip.write_all(ssd.as_bytes()).unwrap();
        for fmu in ["HydraulicServo.fmu", "JointSpaceController.fmu"] {
            zip.start_file(format!("resources/{fmu}"), options).unwrap();
            zip.write_all(&std::fs::read(repo().join("dist").join(fmu)).unwrap())
                .unwrap();
        }
        for (name, text) in extra {
            zip.start_file(*name, options).unwrap();
            zip.write_all(text.as_bytes()).unwrap();
        }
        zip.finish().unwrap();
        path
    }

    /// The SSD with `from` replaced by `to` (once; `from` must occur).
    fn with(&self, from: &str, to: &str) -> String {
        assert!(self.ssd.contains(from), "{from}");
        self.ssd.replacen(from, to, 1)
    }

    /// The error of loading and opening the altered archive.
    fn error(&self, ssd: &str) -> String {
        let path = self.archive(ssd, &[]);
        match System::load(&path).and_then(|s| s.instantiate().map(|_| ())) {
            Ok(()) => panic!("accepted:\n{ssd}"),
            Err(e) => e.to_string(),
        }
    }

    /// The line of the first occurrence of `text` in the SSD.
    fn line_of(ssd: &str, text: &str) -> usize {
        ssd[..ssd.find(text).unwrap()].matches('\n').count() + 1
    }
}

#[test]
fn bad_ssps_fail_naming_the_element() {
    let f = Fixture::new("ssp-bad");
    let at = |ssd: &str, text: &str| {
        format!(
            "bad.ssp/SystemStructure.ssd:{}:",
            Fixture::line_of(ssd, text)
        )
    };
    let first = "<ssd:Connection startElement=\"plant\" startConnector=\"x_p\"";
    let cases: Vec<(String, &str, Vec<&str>)> = vec![
        // A connection to an element that does not exist.
        (
            f.with("endElement=\"controller\" endConnector=\"x_p\"", "endElement=\"controllr\" endConnector=\"x_p\""),
            first,
            vec!["missing component: <ssd:Connection startElement=\"plant\" startConnector=\"x_p\" endElement=\"controllr\" endConnector=\"x_p\">: no component named \"controllr\" (components: plant, controller)"],
        ),
        // A connector the component does not declare.
        (
            f.with("startConnector=\"x_p\"", "startConnector=\"x_q\""),
            "<ssd:Connection startElement=\"plant\" startConnector=\"x_q\"",
            vec!["unknown connector: <ssd:Connection startElement=\"plant\" startConnector=\"x_q\"", "component \"plant\" declares no connector \"x_q\" (its connectors: x_p, v_p, i_v)"],
        ),
        // An endpoint without an element: a system connector, which cosim does not read.
        (
            f.with(first, "<ssd:Connection startConnector=\"x_p\""),
            "<ssd:Connection startConnector=\"x_p\"",
            vec!["dangling connection: <ssd:Connection startConnector=\"x_p\" endElement=\"controller\" endConnector=\"x_p\"> has no startElement"],
        ),
        // Two connectors of different types.
        (
            f.with("<ssd:Connector name=\"x_p\" kind=\"input\"><ssc:Real/>", "<ssd:Connector name=\"x_p\" kind=\"input\"><ssc:Integer/>"),
            first,
            vec!["type mismatch: <ssd:Connection startElement=\"plant\" startConnector=\"x_p\" endElement=\"controller\" endConnector=\"x_p\">: plant.x_p is an ssc:Real, controller.x_p an ssc:Integer"],
        ),
        // A connection against the direction of its connectors.
        (
            f.with(first, "<ssd:Connection startElement=\"plant\" startConnector=\"i_v\""),
            "<ssd:Connection startElement=\"plant\" startConnector=\"i_v\"",
            vec!["the start connector plant.i_v is of kind input; a connection runs from an output"],
        ),
        // Schema violations: an unknown element, a missing attribute, an unknown attribute,
        // elements out of order, a second System.
        (
            f.with("    <ssd:Connections>", "    <ssd:Wires/>\n    <ssd:Connections>"),
            "<ssd:Wires/>",
            vec!["schema violation (SSP 1.0): <ssd:Wires> is not allowed in <ssd:System name=\"Fig8\">"],
        ),
        (
            f.with("<ssd:Connector name=\"x_p\" kind=\"output\">", "<ssd:Connector name=\"x_p\">"),
            "<ssd:Connector name=\"x_p\">",
            vec!["schema violation (SSP 1.0): <ssd:Connector name=\"x_p\"> lacks the required attribute \"kind\""],
        ),
        (
            f.with("<ssd:Component name=\"plant\"", "<ssd:Component name=\"plant\" fmu=\"yes\""),
            "<ssd:Component name=\"plant\"",
            vec!["schema violation (SSP 1.0): <ssd:Component name=\"plant\" type=\"application/x-fmu-sharedlibrary\" source=\"resources/HydraulicServo.fmu\"> has no attribute \"fmu\""],
        ),
        (
            f.with("    </ssd:Connections>\n", "    </ssd:Connections>\n    <ssd:Elements/>\n"),
            "<ssd:Elements/>",
            vec!["schema violation (SSP 1.0): <ssd:Elements> is out of order in <ssd:System name=\"Fig8\">"],
        ),
        (
            f.with("<ssv:Real value=\"60\"/></ssv:Parameter>", "<ssv:Real value=\"60\"/><ssv:Real value=\"61\"/></ssv:Parameter>"),
            "<ssv:Real value=\"60\"/><ssv:Real",
            vec!["schema violation (SSP 1.0): <ssv:Parameter name=\"m_load\"> may hold only one <ssv:Real>"],
        ),
        // A parameter value that its connector cannot take.
        (
            f.with("<ssd:Connector name=\"x_p\" kind=\"output\"><ssc:Real/></ssd:Connector>", "<ssd:Connector name=\"x_p\" kind=\"output\"><ssc:Real/></ssd:Connector>\n          <ssd:Connector name=\"m_load\" kind=\"parameter\"><ssc:Boolean/></ssd:Connector>"),
            "<ssv:Real value=\"60\"/>",
            vec!["type mismatch: <ssv:Parameter name=\"m_load\"> is an ssv:Real, the connector plant.m_load an ssc:Boolean"],
        ),
        // What cosim does not implement.
        (
            f.with(&format!("{first} endElement=\"controller\" endConnector=\"x_p\"/>"), &format!("{first} endElement=\"controller\" endConnector=\"x_p\"><ssc:LinearTransformation factor=\"2\"/></ssd:Connection>")),
            "<ssc:LinearTransformation",
            vec!["<ssc:LinearTransformation>: not supported by cosim: transformations in connections"],
        ),
        (
            f.with("source=\"resources/HydraulicServo.fmu\"", "source=\"../HydraulicServo.fmu\""),
            "source=\"../HydraulicServo.fmu\"",
            vec!["source \"../HydraulicServo.fmu\": `..` leaves the archive"],
        ),
    ];
    for (ssd, place, expected) in &cases {
        let message = f.error(ssd);
        let prefix = at(ssd, place);
        assert!(
            message.contains(&prefix),
            "expected at {prefix}, got: {message}"
        );
        for e in expected {
            assert!(message.contains(e), "expected {e:?} in: {message}");
        }
    }
}

/// Checks that need the FMUs: the connector names a variable of the FMU, of its type and
/// causality.
#[test]
fn connectors_are_checked_against_the_fmus() {
    let f = Fixture::new("ssp-fmu");
    let rename = f
        .with(
            "<ssd:Connector name=\"x_p\" kind=\"output\">",
            "<ssd:Connector name=\"x_q\" kind=\"output\">",
        )
        .replacen(
            "startElement=\"plant\" startConnector=\"x_p\"",
            "startElement=\"plant\" startConnector=\"x_q\"",
            1,
        );
    let m = f.error(&rename);
    assert!(
        m.contains(&format!(
            "bad.ssp/SystemStructure.ssd:{}:",
            Fixture::line_of(&rename, "name=\"x_q\"")
        )),
        "{m}"
    );
    assert!(m.contains("FMU plant (HydraulicServo.fmu) has no variable named \"x_q\" (connector plant.x_q (kind output))"), "{m}");

    let both = f
        .with(
            "<ssd:Connector name=\"x_p\" kind=\"output\"><ssc:Real/>",
            "<ssd:Connector name=\"x_p\" kind=\"output\"><ssc:Integer/>",
        )
        .replacen(
            "<ssd:Connector name=\"x_p\" kind=\"input\"><ssc:Real/>",
            "<ssd:Connector name=\"x_p\" kind=\"input\"><ssc:Integer/>",
            1,
        );
    let m = f.error(&both);
    assert!(
        m.contains("connector plant.x_p (kind output) of FMU plant (HydraulicServo.fmu): type mismatch: the connector is a Integer, the FMU's variable a Real"),
        "{m}"
    );

    let kind = f.with(
        "<ssd:Connector name=\"i_v\" kind=\"input\"><ssc:Real/></ssd:Connector>",
        "<ssd:Connector name=\"i_v\" kind=\"input\"><ssc:Real/></ssd:Connector>\n          <ssd:Connector name=\"m_load\" kind=\"input\"><ssc:Real/></ssd:Connector>",
    );
    let m = f.error(&kind);
    assert!(m.contains("connector plant.m_load (kind input) of FMU plant (HydraulicServo.fmu): the variable's causality is parameter"), "{m}");
}

#[test]
fn the_step_comes_from_an_annotation_or_the_option() {
    let f = Fixture::new("ssp-step");
    let experiment = f.ssd.find("<ssd:DefaultExperiment").unwrap();
    let start = experiment + f.ssd[experiment..].find("    <ssd:Annotations>").unwrap();
    let end = f.ssd.find("  </ssd:DefaultExperiment>").unwrap();
    let bare = format!("{}{}", &f.ssd[..start], &f.ssd[end..]).replace(
        "startTime=\"0\" stopTime=\"1\">\n",
        "startTime=\"0\" stopTime=\"1\">",
    );
    let path = f.archive(&bare, &[]);
    let m = System::load(&path)
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(m.contains(&format!("bad.ssp/SystemStructure.ssd:{}:3: no communication step: SSP 1.0 defines none; give `--step S`", Fixture::line_of(&bare, "<ssd:DefaultExperiment"))), "{m}");
    // With --step; every output connector is recorded (no cosim annotation).
    let system = ssp::load(&path, &Options { step: Some(1e-3) }).unwrap();
    assert_eq!(system.experiment.step, 1e-3);
    let recorded: Vec<String> = system.outputs.iter().map(|o| o.value.to_string()).collect();
    assert_eq!(recorded, ["plant.x_p", "plant.v_p", "controller.i_v"]);

    // libcosim's annotation alone gives the step too.
    let a = f
        .ssd
        .find("      <ssc:Annotation type=\"servo-fmus.cosim\">")
        .unwrap();
    let b = f
        .ssd
        .find("      <ssc:Annotation type=\"com.opensimulationplatform\">")
        .unwrap();
    let osp_only = format!("{}{}", &f.ssd[..a], &f.ssd[b..])
        .replace("baseStepSize=\"0.001\"", "baseStepSize=\"0.002\"");
    assert_eq!(
        System::load(&f.archive(&osp_only, &[]))
            .unwrap()
            .experiment
            .step,
        0.002
    );
}

/// Parameters from an `.ssv` file of the archive give the same run as inline ones.
#[test]
fn parameters_from_an_ssv_file() {
    let f = Fixture::new("ssp-ssv");
    let inline = &f.ssd;
    let open = "          <ssd:ParameterBinding>\n            <ssd:ParameterValues>\n";
    let close = "            </ssd:ParameterValues>\n          </ssd:ParameterBinding>\n";
    let (a, b) = (inline.find(open).unwrap(), inline.find(close).unwrap());
    let set = &inline[a + open.len()..b];
    let ssv = format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n{}",
        set.replacen("<ssv:ParameterSet ", "<ssv:ParameterSet xmlns:ssv=\"http://ssp-standard.org/SSP1/SystemStructureParameterValues\" ", 1)
    );
    let ssd = format!(
        "{}          <ssd:ParameterBinding source=\"resources/plant%20parameters.ssv\"/>\n{}",
        &inline[..a],
        &inline[b + close.len()..]
    );
    let path = f.archive(&ssd, &[("resources/plant parameters.ssv", &ssv)]);
    let from_ssv = System::load(&path).unwrap();
    assert_eq!(from_ssv.components[0].parameters.len(), 2);
    let reference = std::fs::read_to_string(repo().join("scenarios/reference/fig8.csv")).unwrap();
    assert!(csv(&from_ssv) == reference);
    // An error inside the .ssv names that file.
    let broken = ssv.replacen("<ssv:Real value=\"60\"/>", "<ssv:Real value=\"sixty\"/>", 1);
    let path = f.archive(&ssd, &[("resources/plant parameters.ssv", &broken)]);
    let m = System::load(&path)
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(m.contains("bad.ssp/resources/plant parameters.ssv:"), "{m}");
    assert!(
        m.contains("<ssv:Parameter name=\"m_load\">: value \"sixty\" is not an xs:double"),
        "{m}"
    );
}

/// The command line: export-ssp, run and check of an .ssp, --step.
#[test]
fn command_line() {
    require_fmus();
    let dir = Scratch::new("ssp-cli");
    let ssp = dir.path().join("Fig8.ssp");
    let out = cosim(&[
        "export-ssp",
        "scenarios/fig8.toml",
        "--out",
        ssp.to_str().unwrap(),
        "--fmu-dir",
        "dist",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = cosim(&[
        "check",
        ssp.to_str().unwrap(),
        "--reference",
        "scenarios/reference/fig8.csv",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    let out = cosim(&[
        "run",
        ssp.to_str().unwrap(),
        "--step",
        "2e-3",
        "--out",
        dir.path().join("coarse.csv").to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows = std::fs::read_to_string(dir.path().join("coarse.csv"))
        .unwrap()
        .lines()
        .count();
    assert_eq!(rows, 1 + 501, "--step overrides the annotation");
    for (args, message) in [
        (
            &["run", "scenarios/fig8.toml", "--step", "1e-3"][..],
            "--step is for .ssp files",
        ),
        (
            &["export-ssp", "scenarios/fig8.toml"][..],
            "export-ssp needs --out FILE.ssp",
        ),
    ] {
        let out = cosim(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(
            String::from_utf8_lossy(&out.stderr).contains(message),
            "{args:?}"
        );
    }
}

#[test]
fn the_system_carries_omsimulators_annotation_and_model_exchange_round_trips() {
    let f = Fixture::new("ssp-oms");
    // OMSimulator reads a system's kind from the first annotation on ssd:System only.
    let system = f.ssd.find("<ssd:System ").unwrap();
    let end = f.ssd.find("</ssd:System>").unwrap();
    let annotations = &f.ssd[system..end];
    let first = annotations.find("<ssc:Annotation ").unwrap();
    assert!(
        annotations[first..].starts_with("<ssc:Annotation type=\"org.openmodelica\">"),
        "{annotations}"
    );
    assert!(
        annotations.contains("<oms:FixedStepMaster description=\"oms-ma\" stepSize=\"0.001\"/>")
    );
    assert!(annotations.rfind("</ssd:Connections>") < annotations.find("<ssd:Annotations>"));

    // Both FMUs as Model Exchange: written as implementation="ModelExchange", a strongly
    // coupled system for OMSimulator, and read back as Model Exchange.
    let dir = Scratch::new("ssp-me");
    let text = std::fs::read_to_string(scenario_path("fig8.toml"))
        .unwrap()
        .replace("../dist/", &format!("{}/", repo().join("dist").display()))
        .replace("name = \"plant\"", "name = \"plant\"\ninterface = \"me\"")
        .replace(
            "name = \"controller\"",
            "name = \"controller\"\ninterface = \"me\"",
        );
    let toml = dir.path().join("fig8_me.toml");
    std::fs::write(&toml, text).unwrap();
    let out = dir.path().join("fig8_me.ssp");
    ssp::export(&System::load(&toml).unwrap(), "Fig8ME", &out, None).unwrap();
    let read = System::load(&out).unwrap();
    assert!(read
        .components
        .iter()
        .all(|c| c.interface == cosim::Interface::ModelExchange));
    let mut zip = zip::ZipArchive::new(std::fs::File::open(&out).unwrap()).unwrap();
    let mut ssd = String::new();
    std::io::Read::read_to_string(&mut zip.by_name("SystemStructure.ssd").unwrap(), &mut ssd)
        .unwrap();
    assert_eq!(ssd.matches("implementation=\"ModelExchange\"").count(), 2);
    assert!(
        ssd.contains("<oms:VariableStepSolver description=\"cvode\""),
        "{ssd}"
    );
}
