//! Helpers shared by the integration tests: where the repository and the FMUs are, and
//! running a scenario file.
#![allow(dead_code, unused_imports)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use cosim::{Progress, RunOptions, RunResult, Scenario};

pub use test_support::{dist_fmu as fmu, repo};

pub mod block_fmu;

/// Both FMUs, checked.
pub fn require_fmus() -> (PathBuf, PathBuf) {
    (fmu("HydraulicServo.fmu"), fmu("JointSpaceController.fmu"))
}

/// `scenarios/<name>`.
pub fn scenario_path(name: &str) -> PathBuf {
    repo().join("scenarios").join(name)
}

/// Loads and runs `scenarios/<name>` (quietly).
pub fn run_scenario(name: &str) -> RunResult {
    require_fmus();
    let scenario = Scenario::load(&scenario_path(name)).unwrap_or_else(|e| panic!("{e}"));
    let options = RunOptions {
        progress: Progress::Never,
        ..RunOptions::default()
    };
    scenario
        .run(&options)
        .unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The `cosim` command with `args`, run in `dir`.
pub fn cosim_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_cosim"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

/// The `cosim` command with `args`, run in the repository (scenario paths as in the README).
pub fn cosim(args: &[&str]) -> Output {
    cosim_in(&repo(), args)
}

/// A command's output as text.
pub fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// A path as a command-line argument.
pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A fresh folder for a test's files, removed on drop.
pub use test_support::TempDir as Scratch;

/// The reference-shaped C test FMU `model` of fmi-import's test suite
/// (`fmi-import/tests/c/reference/`), compiled and packed as `<dir>/<model>.fmu`.
pub use test_support::reference_fmu_archive;

/// Its FMI 3.0 face (`test_support::REFERENCE_MODELS3`), packed as `<dir>/<model>3.fmu`.
pub use test_support::reference_fmu3_archive;

/// Runs the scenario `text` (written as `<dir>/scenario.toml`) without progress, at the
/// integrator `tolerance` of its Model Exchange FMUs; panics with the error.
pub fn run_text(text: &str, dir: &Path, tolerance: Option<f64>) -> cosim::RunResult {
    let path = dir.join("scenario.toml");
    std::fs::write(&path, text).unwrap();
    let scenario = cosim::Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let options = cosim::RunOptions {
        progress: cosim::Progress::Never,
        tolerance,
        ..cosim::RunOptions::default()
    };
    scenario.run(&options).unwrap_or_else(|e| panic!("{e}"))
}

/// A scenario of the one FMU `path` as the instance `m` (`interface` "cs" or "me"), recording
/// `record` (its variables' names).
pub fn single_fmu(path: &str, interface: &str, step: f64, stop: f64, record: &[&str]) -> String {
    let outputs: Vec<String> = record.iter().map(|r| format!("\"m.{r}\"")).collect();
    format!(
        r#"format = 2
[experiment]
step = {step}
stop = {stop}
[[fmu]]
name = "m"
path = "{path}"
interface = "{interface}"
[record]
outputs = [{}]
"#,
        outputs.join(", ")
    )
}

/// A recorded column by its name; panics when it is not recorded.
pub fn column<'a>(r: &'a cosim::RunResult, name: &str) -> &'a [f64] {
    r.recording.require(name).unwrap()
}
