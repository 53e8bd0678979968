//! The FMI 3.0 faces of the reference-shaped C test FMUs (`fmi-import/tests/c/reference/`,
//! `modelDescription3.xml` and `fmu_base3.c`: FMUs not written by this project's exporter)
//! through `cosim`: the same trajectories as their FMI 2.0 faces, to the bit, in
//! Co-Simulation and Model Exchange; every FMI 3.0 type passed through a connection (Binary
//! included); arrays connected whole, element by element and across an FMI 2.0 and an FMI 3.0
//! FMU; `cosim validate` clean on them.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use std::path::Path;

use common::{cosim_in, reference_fmu3_archive, reference_fmu_archive, text, Scratch};
use cosim::{Progress, RunOptions, RunResult, Scenario};

fn run(text: &str, dir: &Path, tolerance: Option<f64>) -> RunResult {
    common::run_text(text, dir, tolerance)
}

/// The error of a scenario that fails to load or run.
fn failure(text: &str, dir: &Path) -> String {
    let path = dir.join("failing.toml");
    std::fs::write(&path, text).unwrap();
    let options = RunOptions {
        progress: Progress::Never,
        ..RunOptions::default()
    };
    match Scenario::load(&path).and_then(|s| s.run(&options)) {
        Ok(_) => panic!("the scenario ran:\n{text}"),
        Err(e) => e.to_string(),
    }
}

use common::{column, single_fmu as single};

/// The FMI 2.0 and FMI 3.0 faces of `model` give the same columns, to the bit, in both
/// interfaces.
fn same_as_fmi2(model: &str, step: f64, stop: f64, record: &[&str]) {
    let dir = Scratch::new(&format!("faces-{model}"));
    reference_fmu_archive(dir.path(), model);
    reference_fmu3_archive(dir.path(), model);
    for interface in ["cs", "me"] {
        let two = run(
            &single(&format!("{model}.fmu"), interface, step, stop, record),
            dir.path(),
            Some(1e-8),
        );
        let three = run(
            &single(&format!("{model}3.fmu"), interface, step, stop, record),
            dir.path(),
            Some(1e-8),
        );
        assert_eq!(two.recording.time(), three.recording.time(), "{interface}");
        for r in record {
            let name = format!("m.{r}");
            let (a, b) = (column(&two, &name), column(&three, &name));
            assert!(a.iter().any(|x| *x != a[0]), "{model} {name} moves");
            assert_eq!(
                a.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                b.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                "{model} {interface} {name}"
            );
        }
    }
}

#[test]
fn dahlquist_in_fmi3_is_its_fmi2_face_to_the_bit_and_the_exponential() {
    same_as_fmi2("Dahlquist", 0.1, 5.0, &["x"]);
    let dir = Scratch::new("dahlquist3");
    reference_fmu3_archive(dir.path(), "Dahlquist");
    let r = run(
        &single("Dahlquist3.fmu", "me", 0.1, 5.0, &["x", "der(x)"]),
        dir.path(),
        Some(1e-9),
    );
    for ((t, x), dx) in r
        .recording
        .time()
        .iter()
        .zip(column(&r, "m.x"))
        .zip(column(&r, "m.der(x)"))
    {
        assert!((x - (-t).exp()).abs() < 5e-9, "t = {t}: {x}");
        assert_eq!(*dx, -x, "der(x) = -k x at t = {t}");
    }
}

#[test]
fn bouncing_ball_in_fmi3_bounces_as_its_fmi2_face_to_the_bit() {
    same_as_fmi2("BouncingBall", 0.01, 3.0, &["h", "v"]);
    // Its state events through the FMI 3.0 event indicator array.
    let dir = Scratch::new("ball3");
    reference_fmu3_archive(dir.path(), "BouncingBall");
    let r = run(
        &single("BouncingBall3.fmu", "me", 0.01, 3.0, &["h"]),
        dir.path(),
        Some(1e-8),
    );
    let me = r.stats.model_exchange.unwrap();
    assert!(me.state_events >= 8, "{me:?}");
    assert!(column(&r, "m.h").iter().all(|h| *h >= -1e-9));
}

#[test]
fn state_space_arrays_run_whole_by_element_and_beside_an_fmi2_fmu() {
    let dir = Scratch::new("statespace3");
    reference_fmu3_archive(dir.path(), "StateSpace");
    reference_fmu_archive(dir.path(), "Dahlquist");
    // a: the free oscillator x'' + 0.4 x' + 4 x = 0 from x = 1, with A[2,1] set by element
    // to -9 (natural frequency 3 rad/s); b: driven by a's outputs (whole arrays) and, on its
    // second input, by the FMI 2.0 Dahlquist FMU's x (an element connection).
    let scenario = |interface: &str| {
        format!(
            r#"format = 2
connections = [
    {{ from = "a.y", to = "b.u" }},
]
[experiment]
step = 0.01
stop = 5
[[fmu]]
name = "a"
path = "StateSpace3.fmu"
interface = "{interface}"
[fmu.parameters]
"A[2,1]" = -9.0
[[fmu]]
name = "b"
path = "StateSpace3.fmu"
interface = "{interface}"
[[fmu]]
name = "d"
path = "Dahlquist.fmu"
interface = "{interface}"
[record]
outputs = ["a.y", "b.y", "b.x[2]", "d.x"]
"#
        )
    };
    let cs = run(&scenario("cs"), dir.path(), None);
    let me = run(&scenario("me"), dir.path(), Some(1e-10));
    // a against the closed form: zeta omega = 0.2, omega_d = sqrt(9 - 0.04).
    let wd = (9.0f64 - 0.04).sqrt();
    for (k, t) in cs.recording.time().iter().enumerate() {
        let decay = (-0.2 * t).exp();
        let x1 = decay * ((wd * t).cos() + 0.2 / wd * (wd * t).sin());
        let x2 = -decay * 9.0 / wd * (wd * t).sin();
        for (r, tol) in [(&cs, 1e-10), (&me, 1e-7)] {
            let (y1, y2) = (column(r, "a.y[1]")[k], column(r, "a.y[2]")[k]);
            assert!(
                (y1 - x1).abs() < tol && (y2 - x2).abs() < tol,
                "t = {t}: {y1} {y2}"
            );
        }
    }
    // b integrates a's outputs: its two faces agree (the connection delays by a step in
    // co-simulation, so only to the step's order).
    for name in ["b.y[1]", "b.y[2]"] {
        let worst = column(&cs, name)
            .iter()
            .zip(column(&me, name))
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        let size = column(&me, name).iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(
            size > 0.1 && worst < 0.05 * size,
            "{name}: {worst} of {size}"
        );
    }
    assert_eq!(column(&me, "b.x[2]"), column(&me, "b.y[2]"), "C = I, D = 0");
}

#[test]
fn state_space_element_connection_from_an_fmi2_fmu_drives_an_fmi3_array() {
    let dir = Scratch::new("mixed3");
    reference_fmu3_archive(dir.path(), "StateSpace");
    reference_fmu_archive(dir.path(), "Dahlquist");
    // s.x from x = (1, 0) driven on its second input by e^-t: x2' = -4 x1 - 0.4 x2 + e^-t.
    let text = r#"format = 2
connections = [ { from = "d.x", to = "s.u[2]" } ]
[experiment]
step = 0.01
stop = 2
[[fmu]]
name = "d"
path = "Dahlquist.fmu"
interface = "me"
[[fmu]]
name = "s"
path = "StateSpace3.fmu"
interface = "me"
[record]
outputs = ["s.x[1]", "s.x[2]", "s.u[2]", "s.u[1]"]
"#;
    let r = run(text, dir.path(), Some(1e-10));
    let t = r.recording.time();
    // x1(t) of x1'' + 0.4 x1' + 4 x1 = e^-t: the particular solution e^-t / (1 - 0.4 + 4)
    // plus the homogeneous part fitted to x1(0) = 1, x1'(0) = 0.
    let p = 1.0 / 4.6;
    let wd = (4.0f64 - 0.04).sqrt();
    let c1 = 1.0 - p;
    let c2 = (p + 0.2 * c1) / wd;
    for (k, t) in t.iter().enumerate() {
        let x1 = p * (-t).exp() + (-0.2 * t).exp() * (c1 * (wd * t).cos() + c2 * (wd * t).sin());
        let got = column(&r, "s.x[1]")[k];
        assert!((got - x1).abs() < 1e-7, "t = {t}: {got} against {x1}");
        assert_eq!(
            column(&r, "s.u[1]")[k],
            0.0,
            "the other element keeps its start"
        );
        assert!((column(&r, "s.u[2]")[k] - (-t).exp()).abs() < 1e-7);
    }
}

/// Feedthrough instances a → b with every output of a connected to b's input of its type.
const FEEDTHROUGH: &str = r#"format = 2
connections = [
    { from = "a.Float64_continuous_output", to = "b.Float64_continuous_input" },
    { from = "a.Float32_continuous_output", to = "b.Float32_continuous_input" },
    { from = "a.Int8_output", to = "b.Int8_input" },
    { from = "a.UInt8_output", to = "b.UInt8_input" },
    { from = "a.Int16_output", to = "b.Int16_input" },
    { from = "a.UInt16_output", to = "b.UInt16_input" },
    { from = "a.Int32_output", to = "b.Int32_input" },
    { from = "a.UInt32_output", to = "b.UInt32_input" },
    { from = "a.Int64_output", to = "b.Int64_input" },
    { from = "a.UInt64_output", to = "b.UInt64_input" },
    { from = "a.Enumeration_output", to = "b.Enumeration_input" },
    { from = "a.Boolean_output", to = "b.Boolean_input" },
    { from = "a.String_output", to = "b.String_input" },
    { from = "a.Binary_output", to = "b.Binary_input" },
]
[experiment]
step = 0.25
stop = 2
[[fmu]]
name = "a"
path = "Feedthrough3.fmu"
[fmu.parameters]
Float64_continuous_input = 2.5
Float32_continuous_input = 0.1
Int8_input = -5
UInt8_input = 200
Int16_input = -30000
UInt16_input = 60000
Int32_input = -123456
UInt32_input = 70000
Int64_input = -7
UInt64_input = 9
Enumeration_input = "third"
Boolean_input = true
String_input = "through"
Binary_input = "0badf00d"
[[fmu]]
name = "b"
path = "Feedthrough3.fmu"
[record]
outputs = [
    "b.Float64_continuous_output", "b.Float32_continuous_output", "b.Int8_output",
    "b.UInt8_output", "b.Int16_output", "b.UInt16_output", "b.Int32_output", "b.UInt32_output",
    "b.Int64_output", "b.UInt64_output", "b.Enumeration_output", "b.Boolean_output",
    "b.Binary_input_size", "a.Binary_input_size", "b.counter",
]
"#;

#[test]
fn every_fmi3_type_passes_through_a_connection_binary_included() {
    let dir = Scratch::new("feedthrough3");
    reference_fmu3_archive(dir.path(), "Feedthrough");
    let r = run(FEEDTHROUGH, dir.path(), None);
    let last = |name: &str| *column(&r, name).last().unwrap();
    let expected = [
        ("b.Float64_continuous_output", 2.5),
        // Float32 on the way: 0.1 rounded to single precision (1.4901161e-9 off 0.1).
        ("b.Float32_continuous_output", f64::from(0.1f32)),
        ("b.Int8_output", -5.0),
        ("b.UInt8_output", 200.0),
        ("b.Int16_output", -30000.0),
        ("b.UInt16_output", 60000.0),
        ("b.Int32_output", -123456.0),
        ("b.UInt32_output", 70000.0),
        ("b.Int64_output", -7.0),
        ("b.UInt64_output", 9.0),
        ("b.Enumeration_output", 3.0),
        ("b.Boolean_output", 1.0),
        // The four bytes of 0badf00d went through a's Binary output into b's input (its
        // start has three).
        ("a.Binary_input_size", 4.0),
        ("b.Binary_input_size", 4.0),
        ("b.counter", 3.0),
    ];
    for (name, value) in expected {
        assert_eq!(last(name), value, "{name}");
    }
}

#[test]
fn binary_values_and_connections_are_checked() {
    let dir = Scratch::new("binary3");
    reference_fmu3_archive(dir.path(), "Feedthrough");
    // Not hexadecimal: refused by the importer, naming the variable and the form.
    let bad = FEEDTHROUGH.replace("\"0badf00d\"", "\"0xbad\"");
    let e = failure(&bad, dir.path());
    assert!(
        e.contains("Binary_input") && e.contains("hexadecimal digits, two per byte"),
        "{e}"
    );
    // A Binary output into a String input: a type mismatch naming both types.
    let crossed = FEEDTHROUGH.replace(
        "{ from = \"a.Binary_output\", to = \"b.Binary_input\" }",
        "{ from = \"a.Binary_output\", to = \"b.String_input\" }",
    );
    let crossed = crossed.replace(
        "{ from = \"a.String_output\", to = \"b.String_input\" },",
        "",
    );
    let e = failure(&crossed, dir.path());
    assert!(e.contains("Binary") && e.contains("String"), "{e}");
    // Binary values cannot be recorded (the recording holds numbers).
    let recorded = FEEDTHROUGH.replace("\"b.counter\",", "\"b.counter\", \"b.Binary_output\",");
    let e = failure(&recorded, dir.path());
    assert!(
        e.contains("Binary_output") && e.contains("cannot be recorded"),
        "{e}"
    );
}

#[test]
fn cosim_validate_finds_the_fmi3_faces_clean() {
    let dir = Scratch::new("validate3");
    for model in test_support::REFERENCE_MODELS3 {
        let archive = reference_fmu3_archive(dir.path(), model);
        let out = cosim_in(dir.path(), &["validate", archive.to_str().unwrap()]);
        assert!(
            out.status.success(),
            "{model}: {}{}",
            text(&out.stdout),
            text(&out.stderr)
        );
    }
}

#[test]
fn binary_connectors_and_parameters_survive_an_ssp_round_trip() {
    let dir = Scratch::new("binary3-ssp");
    reference_fmu3_archive(dir.path(), "Feedthrough");
    std::fs::write(dir.path().join("pair.toml"), FEEDTHROUGH).unwrap();
    let exported = cosim_in(
        dir.path(),
        &["export-ssp", "pair.toml", "--out", "pair.ssp"],
    );
    assert!(exported.status.success(), "{}", text(&exported.stderr));
    let ssd = {
        let file = std::fs::File::open(dir.path().join("pair.ssp")).unwrap();
        let mut zip = zip::ZipArchive::new(file).unwrap();
        let mut entry = zip.by_name("SystemStructure.ssd").unwrap();
        let mut s = String::new();
        std::io::Read::read_to_string(&mut entry, &mut s).unwrap();
        s
    };
    assert!(ssd.contains("<ssc:Binary/>"), "{ssd}");
    assert!(ssd.contains("<ssv:Binary value=\"0badf00d\"/>"), "{ssd}");
    for (args, csv) in [
        (&["pair.toml"][..], "toml.csv"),
        (&["pair.ssp", "--step", "0.25"][..], "ssp.csv"),
    ] {
        let mut all = vec!["run"];
        all.extend_from_slice(args);
        all.extend_from_slice(&["--out", csv]);
        let out = cosim_in(dir.path(), &all);
        let source = args[0];
        assert!(out.status.success(), "{source}: {}", text(&out.stderr));
    }
    let read = |f: &str| std::fs::read_to_string(dir.path().join(f)).unwrap();
    assert_eq!(read("toml.csv"), read("ssp.csv"));
    assert!(read("ssp.csv").contains("b.Binary_input_size"));
}
