//! `cosim batch`: every case's trajectory equals `cosim run` of the scenario with the case's
//! values written into it, to the bit, whatever ran before it in the same process; a case the
//! FMU refuses is a line with its error and the batch goes on.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use std::path::Path;
use std::process::Command;

use common::{cosim, require_fmus, s, scenario_path, Scratch};
use cosim::Table;

/// `achieve3_compliant_10pi.toml` with `lines` added to the plant's and the controller's
/// parameters, FMU paths made absolute, stop at 0.3 s.
fn variant(dir: &Path, name: &str, plant: &str, controller: &str) -> std::path::PathBuf {
    let base = std::fs::read_to_string(scenario_path("achieve3_compliant_10pi.toml")).unwrap();
    let dist = scenario_path("").join("../dist");
    let text = base
        .replace("../dist", s(&dist))
        .replace("stop = 2.0", "stop = 0.3")
        .replace("x_0 = 0.100          # m", &format!("x_0 = 0.100\n{plant}"))
        .replace(
            "reference = \"hold\"",
            &format!("reference = \"hold\"\n{controller}"),
        );
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn f64s(bytes: &[u8]) -> Vec<f64> {
    bytes
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

#[test]
fn batch_cases_equal_single_runs_to_the_bit() {
    require_fmus();
    let dir = Scratch::new("batch");
    let cases = dir.path().join("cases.toml");
    std::fs::write(
        &cases,
        r#"format = 1
experiment = { stop = 0.3 }
record = ["plant.x_p", "plant.p_1", "controller.e", "controller.i_v", "controller.saturated", "plant.cavitating"]
[[case]]
id = 7
set = { "plant.C_11" = 3e-12, "plant.C_12" = 3e-12, "controller.omega" = 12.5 }
[[case]]
id = 8
set = { "plant.x_0" = 0.9 }
[[case]]
id = 9
set = { "controller.omega" = 40, "plant.m_load" = 71.25 }
[[case]]
id = 10
set = { "plant.C_11" = 3e-12, "plant.C_12" = 3e-12, "controller.omega" = 12.5 }
"#,
    )
    .unwrap();
    let prefix = dir.path().join("out/b");
    let out = Command::new(env!("CARGO_BIN_EXE_cosim"))
        .args([
            "batch",
            s(&scenario_path("achieve3_compliant_10pi.toml")),
            "--cases",
            s(&cases),
            "--out",
            s(&prefix),
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let index = std::fs::read_to_string(dir.path().join("out/b.jsonl")).unwrap();
    let lines: Vec<&str> = index.lines().collect();
    assert_eq!(lines.len(), 5, "{index}");
    assert!(
        lines[0].contains("\"columns\":[\"time\",\"plant.x_p\",\"plant.p_1\",\"controller.e\""),
        "{}",
        lines[0]
    );
    assert!(
        lines[2].starts_with("{\"id\":8,\"ok\":false,\"stage\":\"setup\""),
        "{}",
        lines[2]
    );
    assert!(
        lines[2].contains("x_0") && lines[2].contains("must lie in [0, stroke]"),
        "{}",
        lines[2]
    );
    let data = f64s(&std::fs::read(dir.path().join("out/b.f64")).unwrap());
    let width = 7;
    let rows = 301;
    assert_eq!(data.len(), 3 * rows * width);

    let record = r#"outputs = ["plant.x_p", "plant.p_1", "controller.e", "controller.i_v", "controller.saturated", "plant.cavitating"]"#;
    let singles = [
        variant(
            dir.path(),
            "a.toml",
            "C_11 = 3e-12\nC_12 = 3e-12",
            "omega = 12.5",
        ),
        variant(dir.path(), "b.toml", "m_load = 71.25", "omega = 40"),
    ];
    for (k, (path, block)) in singles.iter().zip([0usize, 1]).enumerate() {
        // The record list of the cases file; the controller's omega replaced where written.
        let text = std::fs::read_to_string(path).unwrap();
        let text = text.replace("omega = 31.41592653589793   # 10π rad/s\n", "");
        let start = text.find("outputs = [").unwrap();
        let text = format!("{}{record}\n", &text[..start]);
        std::fs::write(path, text).unwrap();
        let csv = dir.path().join(format!("single{k}.csv"));
        let out = Command::new(env!("CARGO_BIN_EXE_cosim"))
            .args(["run", s(path), "--out", s(&csv), "--qualified-names"])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let table = Table::load_csv(&csv).unwrap();
        let got = &data[block * rows * width..(block + 1) * rows * width];
        for (c, column) in table.columns.iter().enumerate() {
            for (r, x) in column.iter().enumerate() {
                assert_eq!(
                    x.to_bits(),
                    got[r * width + c].to_bits(),
                    "case {k}, {} at row {r}",
                    table.headers[c]
                );
            }
        }
    }
    // The first and the last case are the same case: the same bits after other cases ran.
    assert_eq!(&data[..rows * width], &data[2 * rows * width..]);
}

#[test]
fn batch_usage_and_whole_batch_errors() {
    let help = String::from_utf8_lossy(&cosim(&["--help"]).stdout).into_owned();
    assert!(
        help.contains("cosim batch SCENARIO --cases CASES.toml --out PREFIX"),
        "{help}"
    );
    for args in [
        &["batch", "x.toml"][..],
        &["batch", "x.toml", "--cases", "c.toml"],
        &["batch", "x.toml", "--progress"],
    ] {
        assert_eq!(cosim(args).status.code(), Some(2), "{args:?}");
    }
    // A cases file that cannot be read fails the batch as a whole (exit 1), naming it.
    let dir = Scratch::new("batch-bad");
    let cases = dir.path().join("cases.toml");
    std::fs::write(&cases, "format = 1\n[[case]]\nid = -1\n").unwrap();
    let out = cosim(&[
        "batch",
        s(&scenario_path("fig8.toml")),
        "--cases",
        s(&cases),
        "--out",
        s(&dir.path().join("o")),
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("cases.toml"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
