//! Helpers shared by the integration tests: where the repository and the FMUs are, and
//! running a scenario file.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use cosim::{Progress, RunOptions, RunResult, Scenario};

/// The repository root (the workspace folder).
pub fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from(".."))
}

/// `dist/<name>`, panicking with a clear message when the FMU has not been built.
pub fn fmu(name: &str) -> PathBuf {
    let path = repo().join("dist").join(name);
    assert!(
        path.is_file(),
        "{} is missing: build the FMUs first with `cd {} && scripts/build-fmus.sh`",
        path.display(),
        repo().display()
    );
    path
}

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
    let options = RunOptions { progress: Progress::Never, ..RunOptions::default() };
    scenario.run(&options).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// A fresh folder for a test's files (under cargo's target tmp dir), removed on drop.
pub struct Scratch(PathBuf);

impl Scratch {
    pub fn new(label: &str) -> Scratch {
        use std::sync::atomic::{AtomicU32, Ordering};
        static N: AtomicU32 = AtomicU32::new(0);
        let n = N.fetch_add(1, Ordering::Relaxed);
        let path = Path::new(env!("CARGO_TARGET_TMPDIR"))
            .join(format!("cosim-{label}-{}-{n}", std::process::id()));
        let _ = std::fs::remove_dir_all(&path);
        std::fs::create_dir_all(&path).unwrap();
        Scratch(path)
    }

    pub fn path(&self) -> &Path {
        &self.0
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}
