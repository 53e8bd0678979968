//! Round trip: data from the plant FMU with non-default parameters → the `identify` binary →
//! its JSON / TOML loaded into the FMU → the FMU reproduces the data.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use common::*;

/// The supply hose made stiffer/longer than the default: R ×1.5, I ×1.4, C ×0.6.
const TRUE_HOSE: [(&str, f64); 3] = [("R_11", 9.855e8), ("I_11", 5.25e7), ("C_11", 6.432e-13)];

const HOSE_OUT: [&str; 5] = ["p_C11", "p_P", "Q_s", "Q_11", "x_p"];

#[test]
fn hose_parameters_written_by_the_command_reproduce_the_fmu_data() {
    let truth = simulate(&TRUE_HOSE, &HOSE_OUT);
    let scratch = Scratch::new("rt-hose");
    let csv = scratch.path().join("supply.csv");
    // Display units, as a rig would log them; p_in = p_s, the constant pump pressure.
    let bar = |x: &[f64]| x.iter().map(|v| v / 1e5).collect::<Vec<_>>();
    let lpm = |x: &[f64]| x.iter().map(|v| v * 6e4).collect::<Vec<_>>();
    let ms: Vec<f64> = truth.t.iter().map(|t| t * 1e3).collect();
    let p_s = vec![110.0; truth.t.len()];
    write_csv(
        &csv,
        &[
            "t [ms]",
            "p_in [bar]",
            "p_m [bar]",
            "p_out [bar]",
            "Q_in [l/min]",
            "Q_out [l/min]",
        ],
        &[
            &ms,
            &p_s,
            &bar(truth.col(0)),
            &bar(truth.col(1)),
            &lpm(truth.col(2)),
            &lpm(truth.col(3)),
        ],
    );
    let out = scratch.path().join("out");
    let (ok, stdout, stderr) = run_identify(&[
        "hose",
        csv.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    eprintln!("{stdout}");
    let json = read_json(&out.join("hose.json"));
    let toml = read_toml(&out.join("hose.toml"));
    assert_eq!(
        json, toml,
        "the JSON and the TOML fragment carry the same values"
    );
    for (name, v) in TRUE_HOSE {
        let e = get(&json, name);
        eprintln!("{name}: {e:.5e} vs {v:.5e} ({:.3} %)", 100.0 * rel(e, v));
        assert!(rel(e, v) < 0.01, "{name}");
    }
    // Rerun the FMU with the estimates (set by name straight from the JSON).
    let estimated: Vec<(&str, f64)> = json.iter().map(|(n, v)| (n.as_str(), *v)).collect();
    let again = simulate(&estimated, &HOSE_OUT);
    let default = simulate(&[], &HOSE_OUT);
    for (k, name) in HOSE_OUT.iter().enumerate() {
        let scale = rms_variation(truth.col(k));
        let err = rms_diff(again.col(k), truth.col(k)) / scale;
        let err_default = rms_diff(default.col(k), truth.col(k)) / scale;
        eprintln!("{name}: RMS difference / RMS variation: estimates {err:.2e}, defaults {err_default:.2e}");
        assert!(err < 0.01, "{name}: {err}");
        assert!(
            err < 0.1 * err_default,
            "{name}: the check must tell the hoses apart"
        );
    }
}

/// Friction that differs from the default: F_c 80 N, F_s 150 N, v_s 20 mm/s, sigma 600 N·s/m.
const TRUE_FRICTION: [(&str, f64); 4] = [
    ("F_c", 80.0),
    ("F_s", 150.0),
    ("v_s", 0.02),
    ("sigma", 600.0),
];

#[test]
fn friction_parameters_written_by_the_command_reproduce_the_fmu_motion() {
    let out_names = ["v_p", "F_fr", "x_p"];
    let truth = simulate(&TRUE_FRICTION, &out_names);
    let scratch = Scratch::new("rt-friction");
    let csv = scratch.path().join("friction.csv");
    let mm_s: Vec<f64> = truth.col(0).iter().map(|v| v * 1e3).collect();
    write_csv(
        &csv,
        &["v [mm/s]", "F [N]", "x_p [m]"],
        &[&mm_s, truth.col(1), truth.col(2)],
    );
    let out = scratch.path().join("out");
    let (ok, stdout, stderr) = run_identify(&[
        "friction",
        csv.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    eprintln!("{stdout}");
    let json = read_json(&out.join("friction.json"));
    for (name, v) in TRUE_FRICTION {
        let e = get(&json, name);
        eprintln!("{name}: {e:.5e} vs {v:.5e} ({:.3} %)", 100.0 * rel(e, v));
        assert!(rel(e, v) < 0.01, "{name}");
    }
    let estimated: Vec<(&str, f64)> = json.iter().map(|(n, v)| (n.as_str(), *v)).collect();
    let again = simulate(&estimated, &out_names);
    let default = simulate(&[], &out_names);
    let scale = rms_variation(truth.col(2));
    let err = rms_diff(again.col(2), truth.col(2)) / scale;
    let err_default = rms_diff(default.col(2), truth.col(2)) / scale;
    eprintln!(
        "x_p: RMS difference / RMS variation: estimates {err:.2e}, defaults {err_default:.2e}"
    );
    assert!(
        err < 0.01 && err < 0.1 * err_default,
        "{err} vs {err_default}"
    );
}
