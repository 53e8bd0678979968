//! The `identify` binary: help, outputs, PNG, and every bad-data error path (message names the
//! cause, exit code non-zero).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use std::path::Path;

use common::{run_identify, Scratch};

/// A clean synthetic hose record (R = 6.57e8, I = 3.75e7, C = 1.072e-12) at 10 kHz, in display
/// units: `rows` samples of a two-tone outlet flow.
fn hose_csv(rows: usize) -> Vec<String> {
    let (r, i, c) = (6.57e8, 3.75e7, 1.072e-12);
    let mut lines =
        vec!["t [s],p_in [bar],p_m [bar],p_out [bar],Q_in [l/min],Q_out [l/min]".to_string()];
    for k in 0..rows {
        let t = k as f64 * 1e-4;
        let w = 2.0 * std::f64::consts::PI;
        // Q_out and p_m chosen; the rest from eq. (7).
        let q_out = 1e-4 + 2e-5 * (w * 30.0 * t).sin() + 1e-5 * (w * 170.0 * t).sin();
        let dq_out =
            2e-5 * w * 30.0 * (w * 30.0 * t).cos() + 1e-5 * w * 170.0 * (w * 170.0 * t).cos();
        let p_m = 109e5 + 0.5e5 * (w * 45.0 * t).sin();
        let dp_m = 0.5e5 * w * 45.0 * (w * 45.0 * t).cos();
        let q_in = q_out + c * dp_m;
        let p_in = p_m + r * q_in;
        let p_out = p_m - i * dq_out;
        lines.push(format!(
            "{t:e},{},{},{},{},{}",
            p_in / 1e5,
            p_m / 1e5,
            p_out / 1e5,
            q_in * 6e4,
            q_out * 6e4
        ));
    }
    lines
}

fn write(dir: &Path, name: &str, lines: &[String]) -> String {
    let path = dir.join(name);
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();
    path.to_str().unwrap().to_string()
}

/// Runs `identify KIND FILE` expecting failure; returns stderr.
fn fails(kind: &str, file: &str) -> String {
    let (ok, _, stderr) = run_identify(&[kind, file, "--out", &(file.to_string() + ".out")]);
    assert!(!ok, "identify {kind} {file} should fail");
    stderr
}

#[test]
fn help_describes_every_kind_and_exits_zero() {
    let (ok, stdout, _) = run_identify(&["--help"]);
    assert!(ok);
    for word in [
        "identify hose",
        "identify valve",
        "identify friction",
        "[[fmu]] entry",
        "start_values",
        "bar",
        "l/min",
    ] {
        assert!(stdout.contains(word), "help lacks {word}");
    }
    let (ok, _, stderr) = run_identify(&["pump", "x.csv"]);
    assert!(!ok && stderr.contains("unknown kind `pump`"), "{stderr}");
}

#[test]
fn hose_from_display_units_writes_toml_json_and_a_png() {
    let s = Scratch::new("cli-hose");
    let file = write(s.path(), "h.csv", &hose_csv(3000));
    let out = s.path().join("out");
    let (ok, stdout, stderr) = run_identify(&[
        "hose",
        &file,
        "--out",
        out.to_str().unwrap(),
        "--line",
        "12",
    ]);
    assert!(ok, "{stderr}");
    assert!(stdout.contains("paper procedure"), "{stdout}");
    let json = common::read_json(&out.join("hose.json"));
    for (name, truth) in [("R_12", 6.57e8), ("I_12", 3.75e7), ("C_12", 1.072e-12)] {
        let e = common::get(&json, name);
        assert!(common::rel(e, truth) < 0.01, "{name} {e}");
    }
    // The PNG: three panels of 900×300, with data (blue) and fit (orange) drawn.
    let (w, h, buf) = decode(&out.join("hose.png"));
    assert_eq!((w, h), (900, 900));
    let count = |c: [u8; 3]| buf.chunks(3).filter(|p| *p == c).count();
    // An exact fit draws the fit (orange) over the data (blue): blue shows in the legends.
    assert!(count(identify::plot::BLUE) > 50 && count(identify::plot::ORANGE) > 1000);
    assert!(count([0, 0, 0]) > 2000, "axes and labels");
}

/// Decodes a PNG: its size and RGB pixels.
fn decode(path: &Path) -> (u32, u32, Vec<u8>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

#[test]
fn friction_command_plots_fig5_in_one_panel() {
    let s = Scratch::new("cli-friction");
    let (f_c, f_s, v_s, sigma, v_th) = (300.0, 450.0, 0.01, 2000.0, 1e-3);
    let mut lines = vec!["v [mm/s],F [N]".to_string()];
    for k in 0..400 {
        let v = -0.2 + 0.4 * k as f64 / 399.0;
        let f =
            (f_c + (f_s - f_c) * (-(v / v_s) * (v / v_s)).exp()) * (v / v_th).tanh() + sigma * v;
        lines.push(format!("{},{f}", v * 1e3));
    }
    let file = write(s.path(), "f.csv", &lines);
    let out = s.path().join("out");
    let (ok, _, stderr) = run_identify(&["friction", &file, "--out", out.to_str().unwrap()]);
    assert!(ok, "{stderr}");
    let (w, h, px) = decode(&out.join("friction.png"));
    assert_eq!((w, h), (900, 300));
    let count = |c: [u8; 3]| px.chunks(3).filter(|p| *p == c).count();
    assert!(count(identify::plot::ORANGE) > 500, "the fit line");
    assert!(count(identify::plot::BLUE) > 400, "the data markers");
    let dark = px.chunks(3).filter(|p| p.iter().all(|v| *v < 100)).count();
    assert!(dark > 1500, "axes, ticks, labels and title: {dark}");
    // Not a blank canvas: most pixels white, but far from all.
    let white = count([255, 255, 255]);
    assert!(
        white > px.len() / 3 / 2 && white < px.len() / 3 * 98 / 100,
        "{white}"
    );
}

#[test]
fn too_few_samples_is_refused() {
    let s = Scratch::new("cli-few");
    let e = fails("hose", &write(s.path(), "h.csv", &hose_csv(30)));
    assert!(e.contains("too few samples for the hose: 30"), "{e}");
}

#[test]
fn a_constant_column_is_refused_naming_it() {
    let s = Scratch::new("cli-const");
    let mut lines = hose_csv(500);
    for l in lines.iter_mut().skip(1) {
        let mut cells: Vec<String> = l.split(',').map(String::from).collect();
        cells[5] = "6".into();
        *l = cells.join(",");
    }
    let e = fails("hose", &write(s.path(), "h.csv", &lines));
    assert!(
        e.contains("column `Q_out` is constant") && e.contains("inertance"),
        "{e}"
    );
}

#[test]
fn nan_is_refused_naming_column_and_line() {
    let s = Scratch::new("cli-nan");
    let mut lines = hose_csv(500);
    lines[10] = lines[10].replacen(',', ",NaN,", 1).replacen(",,", ",", 1);
    let mut cells: Vec<String> = lines[10].split(',').map(String::from).collect();
    cells.truncate(6);
    lines[10] = cells.join(",");
    let file = write(s.path(), "h.csv", &lines);
    let e = fails("hose", &file);
    assert!(
        e.contains(&format!(
            "identify: error: {file}:11: column `p_in`: NaN or infinite value"
        )),
        "{e}"
    );
}

#[test]
fn malformed_rows_and_words_are_refused_naming_file_line_and_column() {
    let s = Scratch::new("cli-malformed");
    let mut lines = hose_csv(500);
    lines.insert(1, "# a comment line, counted in the line numbers".into());
    lines[20] = lines[20].replacen(',', ",1.2.3,", 1);
    lines[20] = lines[20].rsplit_once(',').unwrap().0.to_string();
    let file = write(s.path(), "h.csv", &lines);
    let e = fails("hose", &file);
    assert!(
        e.contains(&format!(
            "{file}:21: column `p_in`: `1.2.3` is not a number"
        )),
        "{e}"
    );
    let mut lines = hose_csv(500);
    lines[7].push_str(",9");
    let file = write(s.path(), "h2.csv", &lines);
    let e = fails("hose", &file);
    assert!(
        e.contains(&format!(
            "{file}:8: 7 cells, the header has 6 (t, p_in, p_m, p_out, Q_in, Q_out)"
        )),
        "{e}"
    );
}

#[test]
fn missing_and_misnamed_columns_are_refused() {
    let s = Scratch::new("cli-missing");
    let mut lines = hose_csv(500);
    lines[0] = lines[0].replace("Q_out", "Qout");
    let file = write(s.path(), "h.csv", &lines);
    let e = fails("hose", &file);
    assert!(
        e.contains(&format!("{file}: missing column `Q_out`")) && e.contains("Qout"),
        "{e}"
    );
    let lines: Vec<String> = hose_csv(500)
        .iter()
        .map(|l| l.rsplit_once(',').unwrap().0.to_string())
        .collect();
    let e = fails("hose", &write(s.path(), "h2.csv", &lines));
    assert!(e.contains("missing column `Q_out`"), "{e}");
}

#[test]
fn unknown_and_missing_units_are_refused() {
    let s = Scratch::new("cli-unit");
    let mut lines = hose_csv(500);
    lines[0] = lines[0].replace("p_in [bar]", "p_in [atm]");
    let e = fails("hose", &write(s.path(), "h.csv", &lines));
    assert!(
        e.contains("column `p_in`: unknown unit `[atm]`") && e.contains("bar"),
        "{e}"
    );
    let mut lines = hose_csv(500);
    lines[0] = lines[0].replace("Q_in [l/min]", "Q_in");
    let e = fails("hose", &write(s.path(), "h2.csv", &lines));
    assert!(e.contains("column `Q_in` states no unit"), "{e}");
}

#[test]
fn uneven_sampling_is_refused() {
    let s = Scratch::new("cli-time");
    let mut lines = hose_csv(500);
    lines.remove(200);
    let e = fails("hose", &write(s.path(), "h.csv", &lines));
    assert!(e.contains("not uniformly sampled at data row 200"), "{e}");
}

#[test]
fn an_ill_conditioned_valve_problem_is_refused() {
    // Main path only, one current: |i|·s(Δp) and s(Δp) are proportional, K_1 and K_0 inseparable.
    let s = Scratch::new("cli-ill");
    let mut lines = vec!["i [mA],Q [l/min],dp [bar],path".to_string()];
    for k in 1..=20 {
        let dp = k as f64 * 5.0;
        lines.push(format!(
            "5,{},{dp},main",
            2.25687e-5 * 5e-3 * (dp * 1e5).sqrt() * 6e4
        ));
    }
    let e = fails("valve", &write(s.path(), "v.csv", &lines));
    assert!(
        e.contains("ill-conditioned valve problem") && e.contains("condition number"),
        "{e}"
    );
}

#[test]
fn a_bad_path_and_unknown_options_are_refused() {
    let s = Scratch::new("cli-path");
    let lines = vec![
        "i [mA],Q [l/min],dp [bar],path".to_string(),
        "5,1,10,main".into(),
        "0,0.1,10,closed".into(),
    ];
    let file = write(s.path(), "v.csv", &lines);
    let e = fails("valve", &file);
    assert!(
        e.contains(&format!(
            "{file}:3: column `path`: `closed` is neither `main` nor `leakage`"
        )),
        "{e}"
    );
    let file = write(s.path(), "h.csv", &hose_csv(500));
    let (ok, _, e) = run_identify(&["hose", &file, "--windw", "5"]);
    assert!(!ok && e.contains("unknown option --windw"), "{e}");
}

#[test]
fn valve_command_writes_q_n_k_0_and_the_fig4_curve() {
    let s = Scratch::new("cli-valve");
    let (k_1, k_0) = (2.25687e-5, 5e-9);
    let mut lines = vec!["i [mA],Q [l/min],dp [bar],path".to_string()];
    for ii in -10..=10 {
        for pp in 1..=5 {
            let (i, dp) = (ii as f64 * 1.5e-3, pp as f64 * 20e5);
            lines.push(format!(
                "{},{},{},main",
                i * 1e3,
                (k_1 * i.abs() + k_0) * servo_physics::actuator::valve::s(dp, 1e4) * 6e4,
                dp / 1e5
            ));
        }
    }
    for pp in 1..=10 {
        let dp = pp as f64 * 10e5;
        lines.push(format!(
            "0,{},{},leakage",
            k_0 * servo_physics::actuator::valve::s(dp, 1e4) * 6e4,
            dp / 1e5
        ));
    }
    let file = write(s.path(), "v.csv", &lines);
    let out = s.path().join("out");
    let (ok, stdout, stderr) = run_identify(&[
        "valve",
        &file,
        "--out",
        out.to_str().unwrap(),
        "--i_N",
        "0.02",
    ]);
    assert!(ok, "{stderr}");
    assert!(stdout.contains("given"), "{stdout}");
    let json = common::read_json(&out.join("valve.json"));
    let q_n = common::get(&json, "Q_N");
    assert_eq!(common::get(&json, "i_N"), 0.02);
    assert!(
        common::rel(q_n / (0.02 * 35e5f64.sqrt()), k_1) < 1e-6,
        "{q_n}"
    );
    assert!(common::rel(common::get(&json, "K_0"), k_0) < 1e-6);
    let curve = std::fs::read_to_string(out.join("valve_fig4.csv")).unwrap();
    assert!(
        curve.starts_with("i [A],k_main") && curve.contains("Q_100%"),
        "{curve}"
    );
    assert!(out.join("valve.png").is_file());
}
