//! The `cosim` command line: `run` writes the columns the plot script reads, `check`
//! passes on the stored reference and fails on a perturbed copy.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use std::path::Path;

use common::{cosim, repo, require_fmus, s, scenario_path, text, Scratch};
use cosim::Table;
use test_support::reference_sources;

#[test]
fn help_and_usage_errors() {
    let out = cosim(&["--help"]);
    assert!(out.status.success());
    let help = text(&out.stdout);
    assert!(
        help.contains(
            "cosim run SCENARIO [--out FILE.csv] [--step S] [--tolerance R] [--progress]"
        ),
        "{help}"
    );
    assert!(
        help.contains("cosim export-ssp SCENARIO.toml --out FILE.ssp"),
        "{help}"
    );
    assert!(
        help.contains("cosim check SCENARIO --reference REF.csv"),
        "{help}"
    );
    assert!(help.contains("cosim validate FMU..."), "{help}");
    for args in [
        &["frobnicate"][..],
        &["run"],
        &["check", "scenarios/fig8.toml"],
        &["run", "x.toml", "--rtol", "1"],
        &["run", "x.toml", "--tolerance", "2"],
        &["run", "x.toml", "--tolerance", "nan"],
        &["export-ssp", "x.toml", "--tolerance", "1e-6"],
        &["validate"],
        &["validate", "--strict", "dist/HydraulicServo.fmu"],
    ] {
        let out = cosim(args);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{args:?}: {}",
            text(&out.stderr)
        );
        assert!(text(&out.stderr).starts_with("cosim: "), "{args:?}");
    }
    // A scenario error is a failed run (exit 1) with the file and line.
    let dir = Scratch::new("cli-bad");
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "format = 2\n[experiment]\nstep = fast\n").unwrap();
    let out = cosim(&["run", s(&bad)]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("bad.toml:3:8: invalid boolean, expected `false` (at `fast`)"),
        "{}",
        text(&out.stderr)
    );
}

/// The main job's command writes exactly the columns python/plot_fig8.py reads.
#[test]
fn run_fig8_writes_the_plot_columns() {
    require_fmus();
    let dir = Scratch::new("cli-run");
    let csv = dir.path().join("results").join("fig8.csv");
    let out = cosim(&["run", "scenarios/fig8.toml", "--out", s(&csv), "--progress"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("cosim:  50% (t = 0.500000 s of 1 s"),
        "{stderr}"
    );
    let table = Table::load_csv(&csv).unwrap();
    for column in [
        "time", "x_p", "v_p", "x_ref", "v_ref", "e", "i_v", "p_1", "p_2",
    ] {
        assert!(
            table.column(column).is_some(),
            "missing column {column} in {:?}",
            table.headers
        );
    }
    assert_eq!(
        table.headers,
        [
            "time",
            "x_p",
            "v_p",
            "p_1",
            "p_2",
            "x_ref",
            "v_ref",
            "e",
            "i_v",
            "F_cmd",
            "saturated"
        ]
    );
    let time = table.column("time").unwrap();
    assert_eq!(time.len(), 1001);
    assert_eq!((time[0], time[1000]), (0.0, 1.0));
    assert!((time[437] - 0.437).abs() < 1e-15);
    // Without --out the CSV goes to stdout, here qualified.
    let out = cosim(&["run", "scenarios/fig8.toml", "--qualified-names"]);
    assert!(out.status.success());
    let stdout = text(&out.stdout);
    assert!(
        stdout.starts_with("time,plant.x_p,plant.v_p,plant.p_1,plant.p_2,controller.x_ref,"),
        "{}",
        &stdout[..200.min(stdout.len())]
    );
    assert_eq!(stdout.lines().count(), 1002);
}

#[test]
fn check_passes_on_the_reference_and_fails_on_a_perturbed_copy() {
    require_fmus();
    let reference = repo().join("scenarios/reference/fig8.csv");
    let scenario = scenario_path("fig8.toml");
    let out = cosim(&["check", s(&scenario), "--reference", s(&reference)]);
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{stdout}\n{}", text(&out.stderr));
    assert!(
        stdout.contains("PASSED: 11 columns compared, 0 failed, 0 problems"),
        "{stdout}"
    );
    assert!(stdout.contains("PASS x_p"), "{stdout}");

    // Perturb x_p at t = 0.5 s by 1 µm (about 3 times its tolerance there).
    let dir = Scratch::new("cli-check");
    let mut table = Table::load_csv(&reference).unwrap();
    let k = table.headers.iter().position(|h| h == "x_p").unwrap();
    table.columns[k][500] += 1e-6;
    let perturbed = dir.path().join("perturbed.csv");
    table.save_csv(&perturbed).unwrap();
    let out = cosim(&["check", s(&scenario), "--reference", s(&perturbed)]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}");
    let line = stdout
        .lines()
        .find(|l| l.starts_with("FAIL x_p"))
        .unwrap_or_else(|| panic!("{stdout}"));
    assert!(
        line.contains("at t = 0.5 s") && line.contains("1 rows out of tolerance"),
        "{line}"
    );
    assert!(
        stdout.contains("PASS v_p") && stdout.contains("FAILED: 11 columns compared, 1 failed"),
        "{stdout}"
    );
    // A per-column tolerance admits it; a tolerance for an unknown column is a problem.
    let out = cosim(&[
        "check",
        s(&scenario),
        "--reference",
        s(&perturbed),
        "--atol-x_p",
        "2e-6",
    ]);
    assert!(out.status.success(), "{}", text(&out.stdout));
    let out = cosim(&[
        "check",
        s(&scenario),
        "--reference",
        s(&reference),
        "--atol-xp",
        "1",
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stdout).contains("PROBLEM a tolerance is given for column \"xp\""));

    // A reference without a column, or with fewer rows, fails.
    let mut short = Table::load_csv(&reference).unwrap();
    short.headers.pop();
    short.columns.pop();
    for c in &mut short.columns {
        c.truncate(900);
    }
    let short_path = dir.path().join("short.csv");
    short.save_csv(&short_path).unwrap();
    let out = cosim(&["check", s(&scenario), "--reference", s(&short_path)]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stdout.contains("PROBLEM column \"saturated\" of the result is not in the reference"),
        "{stdout}"
    );
    assert!(
        stdout.contains("PROBLEM the result has 1001 rows, the reference 900"),
        "{stdout}"
    );
}

/// Without entrained air (`air_fraction = 0` in plant and controller) Fig. 8 is the result
/// from before the air law existed, to the bit: the stored CSV came from that code.
#[test]
fn fig8_without_air_is_the_constant_beta_result_to_the_bit() {
    require_fmus();
    let dir = Scratch::new("cli-air-free");
    let csv = dir.path().join("fig8_air_free.csv");
    let out = cosim(&["run", "scenarios/fig8_air_free.toml", "--out", s(&csv)]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let got = std::fs::read(&csv).unwrap();
    let want = std::fs::read(repo().join("scenarios/reference/fig8_air_free.csv")).unwrap();
    assert!(
        got == want,
        "the air-free Fig. 8 run differs from scenarios/reference/fig8_air_free.csv"
    );
    // And the default air fraction does change it (the comparison can fail).
    let with_air = dir.path().join("fig8.csv");
    assert!(
        cosim(&["run", "scenarios/fig8.toml", "--out", s(&with_air)])
            .status
            .success()
    );
    assert!(std::fs::read(&with_air).unwrap() != want);
}

/// The CI check covers the Stewart loop with its own stored reference, through structured
/// names (`e[3]`, `p_1[6]`).
#[test]
fn check_passes_on_the_stewart_reference() {
    require_fmus();
    let reference = repo().join("scenarios/reference/stewart_combined.csv");
    let out = cosim(&[
        "check",
        s(&scenario_path("stewart_combined.toml")),
        "--reference",
        s(&reference),
    ]);
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{stdout}\n{}", text(&out.stderr));
    assert!(
        stdout.contains("PASS e[3]") && stdout.contains("PASS p_1[6]"),
        "{stdout}"
    );
    assert!(stdout.contains(", 0 failed, 0 problems"), "{stdout}");
}

/// An unpacked FMU folder `<dir>/<name>` holding only the model description of a
/// reference-shaped test FMU (`cosim validate` reads nothing else), edited by `edit`.
fn description_folder(
    dir: &Path,
    model: &str,
    name: &str,
    edit: impl Fn(String) -> String,
) -> std::path::PathBuf {
    let folder = dir.join(name);
    std::fs::create_dir_all(&folder).unwrap();
    let xml = std::fs::read_to_string(reference_sources().join(model).join("modelDescription.xml"))
        .unwrap();
    std::fs::write(folder.join("modelDescription.xml"), edit(xml)).unwrap();
    folder
}

/// `cosim validate` is the strict check: exit 0 only when no FMU has a problem, 1 on any
/// problem of either severity, each printed with its rule and severity.
#[test]
fn validate_is_strict_and_names_rule_and_severity() {
    let (plant, controller) = require_fmus();
    let dir = Scratch::new("cli-validate");
    let feedthrough = description_folder(dir.path(), "Feedthrough", "Feedthrough", |x| x);
    let out = cosim(&["validate", s(&plant), s(&controller), s(&feedthrough)]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}{}", text(&out.stderr));
    for fmu in [&plant, &controller, &feedthrough] {
        assert!(
            stdout.contains(&format!("{}: no problems", fmu.display())),
            "{stdout}"
        );
    }

    // BouncingBall loads in cosim run (a warning), but the strict check fails.
    let ball = description_folder(dir.path(), "BouncingBall", "BouncingBall", |x| x);
    let out = cosim(&["validate", s(&plant), s(&ball)]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}");
    assert!(
        stdout.contains(&format!("{}: no problems", plant.display())),
        "{stdout}"
    );
    let expected = format!(
        "{}: warning: ModelStructure/Derivatives: Unknown variable \"der(v)\" (index 5): dependency variable \"g\" (index 6) is not a Known",
        ball.display()
    );
    let line = stdout
        .lines()
        .find(|l| l.starts_with(&expected))
        .unwrap_or_else(|| panic!("{stdout}"));
    assert!(line.ends_with("(FMI 2.0 §2.2.8)"), "{line}");
    assert!(
        stdout.contains("errors: 0, warnings: 1 (cosim loads it with these warnings)"),
        "{stdout}"
    );

    // A description the importer refuses: an error, with the tolerated breach beside it.
    let twice = description_folder(dir.path(), "BouncingBall", "Twice", |x| {
        x.replacen("name=\"v\"", "name=\"h\"", 1)
    });
    let out = cosim(&["validate", s(&twice)]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}");
    assert!(
        stdout
            .contains("error: variable name \"h\" is used at index 2 and index 4 (FMI 2.0 §2.2.7)"),
        "{stdout}"
    );
    assert!(
        stdout.contains("warning: ModelStructure/Derivatives"),
        "{stdout}"
    );
    assert!(
        stdout.contains("errors: 1, warnings: 1 (cosim refuses to load it)"),
        "{stdout}"
    );

    // An archive that cannot be read is a failed validation, not a usage error.
    let missing = dir.path().join("missing.fmu");
    let out = cosim(&["validate", s(&missing)]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stdout).contains(&format!(
            "{}: error: FMU {}: cannot unpack",
            missing.display(),
            missing.display()
        )),
        "{}",
        text(&out.stdout)
    );
}

/// `cosim linearize`: the plant's and the controllers' state-space models and the report; an
/// FMU without directional derivatives and malformed options refused with the reason.
#[test]
fn linearize_reports_the_modes_and_refuses_what_it_cannot() {
    require_fmus();
    let scratch = Scratch::new("linearize");
    let json = scratch.path().join("plant.json");
    let bode = scratch.path().join("plant_bode.png");
    let out = cosim(&[
        "linearize",
        "dist/HydraulicServo.fmu",
        "--set",
        "F_c=0",
        "--set",
        "F_s=0",
        "--at",
        "0.01",
        "--json",
        s(&json),
        "--bode",
        s(&bode),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let png = std::fs::read(&bode).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "the Bode plot is a PNG");
    let report = text(&out.stdout);
    assert!(
        report.contains("linearised at t = 0.01 s: 8 states, 1 inputs"),
        "{report}"
    );
    assert!(
        report.contains("ω_h = ") && report.contains("2·ζ_h·ω_h = "),
        "{report}"
    );
    let body = std::fs::read_to_string(&json).unwrap();
    for key in [
        "\"states\"",
        "\"inputs\"",
        "\"outputs\"",
        "\"time\"",
        "\"x\"",
        "\"u\"",
        "\"A\"",
        "\"B\"",
        "\"C\"",
        "\"D\"",
        "\"eigenvalues\"",
        "\"frequency_hz\"",
        "\"damping\"",
    ] {
        assert!(body.contains(key), "{key} missing: {body}");
    }
    // The controller: ż = e = x_ref − x_p, so A = 0 and B = ∂e/∂(x_p, v_p, x_des, ...) of the
    // quintic reference (the generator, not the inputs x_des, drives x_ref).
    let controller_json = scratch.path().join("controller.json");
    let out = cosim(&[
        "linearize",
        "dist/JointSpaceController.fmu",
        "--json",
        s(&controller_json),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(text(&out.stdout).contains("1 states, 5 inputs, 6 outputs"));
    let body = std::fs::read_to_string(&controller_json).unwrap();
    assert!(body.contains("\"A\": [[0e0]]"), "{body}");
    assert!(
        body.contains("\"B\": [[-1e0, 0e0, 0e0, 0e0, 0e0]]"),
        "{body}"
    );
    // The platform's controller likewise: six integrals, ż_k = e_k.
    let out = cosim(&["linearize", "dist/StewartController.fmu"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(text(&out.stdout).contains("6 states, 30 inputs, 36 outputs"));
    // An FMU without directional derivatives (the standard's Dahlquist).
    let dahlquist = common::reference_fmu_archive(scratch.path(), "Dahlquist");
    let out = cosim(&["linearize", s(&dahlquist)]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("provides no directional derivatives"),
        "{}",
        text(&out.stderr)
    );
    for args in [
        &["linearize"][..],
        &["linearize", "dist/HydraulicServo.fmu", "--set", "=1"],
        &["linearize", "dist/HydraulicServo.fmu", "--at", "-1"],
        &["linearize", "dist/HydraulicServo.fmu", "--out", "x.csv"],
        &["linearize", "scenarios/fig8_me.toml", "--bode", "x.png"],
    ] {
        let out = cosim(args);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{args:?}: {}",
            text(&out.stderr)
        );
    }
    let out = cosim(&["linearize", "dist/HydraulicServo.fmu", "--set", "nope=1"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).contains("nope"), "{}", text(&out.stderr));
}

#[test]
fn eigenvalues_of_a_known_matrix() {
    // A damped oscillator ẍ + 2ζωẋ + ω²x = 0 (ω = 10, ζ = 0.1) and a real pole at −3.
    let a = vec![
        vec![0.0, 1.0, 0.0],
        vec![-100.0, -2.0, 0.0],
        vec![0.0, 0.0, -3.0],
    ];
    let modes = cosim::linearize::eigenvalues(&a);
    assert_eq!(modes.len(), 3);
    assert!((modes[0].re + 3.0).abs() < 1e-12 && modes[0].im == 0.0);
    for m in &modes[1..] {
        assert!((m.re + 1.0).abs() < 1e-10, "{m:?}");
        assert!((m.im.abs() - 99f64.sqrt()).abs() < 1e-10, "{m:?}");
        assert!((m.damping - 0.1).abs() < 1e-12, "{m:?}");
        assert!((m.frequency_hz - 10.0 / (2.0 * std::f64::consts::PI)).abs() < 1e-12);
    }
    assert!(modes[1].im < 0.0 && modes[2].im > 0.0);
}
