//! Writes the reference-shaped C test FMUs as archives, for the Python harness (which has no
//! C build of its own):
//!
//!     cargo run --release -p test-support --bin reference-fmu -- <folder> [--fmi3] <Model>…
//!
//! `<folder>/<Model>.fmu` (FMI 2.0) or `<folder>/<Model>3.fmu` (FMI 3.0), compiled for this
//! machine with its C compiler.

use std::path::PathBuf;
use std::process::ExitCode;

fn main() -> ExitCode {
    let mut args = std::env::args().skip(1);
    let Some(folder) = args.next().map(PathBuf::from) else {
        eprintln!("usage: reference-fmu <folder> [--fmi3] <Model>...");
        return ExitCode::from(2);
    };
    let rest: Vec<String> = args.collect();
    let fmi3 = rest.iter().any(|a| a == "--fmi3");
    let models: Vec<&String> = rest.iter().filter(|a| *a != "--fmi3").collect();
    let known: &[&str] = if fmi3 {
        &test_support::REFERENCE_MODELS3
    } else {
        &[
            "BouncingBall",
            "Dahlquist",
            "Feedthrough",
            "Stair",
            "VanDerPol",
        ]
    };
    for model in models {
        if !known.contains(&model.as_str()) {
            eprintln!(
                "reference-fmu: no model {model:?} (known: {})",
                known.join(", ")
            );
            return ExitCode::from(2);
        }
        let suffix = if fmi3 { "3" } else { "" };
        let unpacked = folder.join(format!("{model}{suffix}-unpacked"));
        let library = if fmi3 {
            let platform = if cfg!(target_os = "windows") {
                ("x86_64-windows", "dll")
            } else if cfg!(target_arch = "aarch64") {
                ("aarch64-linux", "so")
            } else {
                ("x86_64-linux", "so")
            };
            test_support::reference_fmu3(model, &unpacked, platform)
        } else {
            let platform = if cfg!(target_os = "windows") {
                ("win64", "dll")
            } else if cfg!(target_arch = "aarch64") {
                ("aarch64-linux", "so")
            } else {
                ("linux64", "so")
            };
            test_support::reference_fmu(model, &unpacked, platform)
        };
        let archive = folder.join(format!("{model}{suffix}.fmu"));
        test_support::pack_fmu(&unpacked, &library, &archive);
        println!("{}", archive.display());
    }
    ExitCode::SUCCESS
}
