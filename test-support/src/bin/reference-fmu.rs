//! Writes the FMI 3.0 faces of the reference-shaped C test FMUs as archives, for the Python
//! harness (which has no C build of its own):
//!
//!     cargo run --release -p test-support --bin reference-fmu -- <folder> <Model>…
//!
//! `<folder>/<Model>3.fmu` for each of `test_support::REFERENCE_MODELS3`, compiled for this
//! machine with its C compiler; each archive's path on a line.

use std::path::PathBuf;
use std::process::ExitCode;

fn main() -> ExitCode {
    let mut args = std::env::args().skip(1);
    let Some(folder) = args.next().map(PathBuf::from) else {
        eprintln!("usage: reference-fmu <folder> <Model>...");
        return ExitCode::from(2);
    };
    let models: Vec<String> = args.collect();
    let known = test_support::REFERENCE_MODELS3;
    if let Some(unknown) = models.iter().find(|m| !known.contains(&m.as_str())) {
        eprintln!(
            "reference-fmu: no model {unknown:?} (known: {})",
            known.join(", ")
        );
        return ExitCode::from(2);
    }
    for model in &models {
        let archive = test_support::reference_fmu3_archive(&folder, model);
        println!("{}", archive.display());
    }
    ExitCode::SUCCESS
}
