//! `package-fmus`: writes `dist/HydraulicServo.fmu`, `dist/JointSpaceController.fmu`,
//! `dist/StewartPlatform.fmu` and `dist/StewartController.fmu` from
//! the release libraries beside this binary and the model descriptions that `build.rs`
//! generated from the variable declarations. The same inputs give byte-identical archives
//! (fixed timestamps and permissions, fixed entry order).

use std::io::Write;
use std::path::{Path, PathBuf};
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

/// One FMU: its identifier, the cdylib cargo builds for it and the generated files.
struct Fmu {
    identifier: &'static str,
    library: &'static str,
    model_description: &'static str,
    documentation: &'static str,
}

/// One entry of [`FMUS`]: identifier, library file, generated files.
macro_rules! fmu {
    ($id:literal, $lib:literal) => {
        Fmu {
            identifier: $id,
            library: $lib,
            model_description: include_str!(concat!(env!("OUT_DIR"), "/", $id, "/modelDescription.xml")),
            documentation: include_str!(concat!(env!("OUT_DIR"), "/", $id, "/index.html")),
        }
    };
}

const FMUS: [Fmu; 4] = [
    fmu!("HydraulicServo", "libhydraulic_servo.so"),
    fmu!("JointSpaceController", "libjoint_space_controller.so"),
    fmu!("StewartPlatform", "libstewart_platform.so"),
    fmu!("StewartController", "libstewart_controller.so"),
];

const USAGE: &str = "usage: package-fmus [--out DIR] [--lib-dir DIR]

Writes DIR/HydraulicServo.fmu, DIR/JointSpaceController.fmu, DIR/StewartPlatform.fmu and
DIR/StewartController.fmu (default DIR: dist).
The shared libraries are taken from --lib-dir (default: the folder of this binary,
i.e. target/release after `cargo build --release`).";

fn package(fmu: &Fmu, lib_dir: &Path, out: &Path) -> Result<PathBuf, String> {
    let lib_path = lib_dir.join(fmu.library);
    let binary = std::fs::read(&lib_path)
        .map_err(|e| format!("{}: {e} (build it first: scripts/build-fmus.sh)", lib_path.display()))?;
    let path = out.join(format!("{}.fmu", fmu.identifier));
    let file = std::fs::File::create(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut zip = ZipWriter::new(file);
    let options = SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .last_modified_time(DateTime::default())
        .unix_permissions(0o644);
    let entries: [(String, &[u8]); 3] = [
        ("modelDescription.xml".into(), fmu.model_description.as_bytes()),
        (format!("binaries/linux64/{}.so", fmu.identifier), &binary),
        ("documentation/index.html".into(), fmu.documentation.as_bytes()),
    ];
    for (name, bytes) in entries {
        zip.start_file(name.as_str(), options).map_err(|e| format!("{}: {name}: {e}", path.display()))?;
        zip.write_all(bytes).map_err(|e| format!("{}: {name}: {e}", path.display()))?;
    }
    zip.finish().map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(path)
}

fn run(args: &[String]) -> Result<(), String> {
    let mut out = PathBuf::from("dist");
    let mut lib_dir = std::env::current_exe()
        .map_err(|e| e.to_string())?
        .parent()
        .map(Path::to_path_buf)
        .ok_or("cannot locate this binary's folder")?;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--out" => out = it.next().map(PathBuf::from).ok_or("--out needs a folder")?,
            "--lib-dir" => lib_dir = it.next().map(PathBuf::from).ok_or("--lib-dir needs a folder")?,
            "-h" | "--help" => {
                println!("{USAGE}");
                return Ok(());
            }
            other => return Err(format!("unknown argument {other}\n{USAGE}")),
        }
    }
    std::fs::create_dir_all(&out).map_err(|e| format!("{}: {e}", out.display()))?;
    for fmu in &FMUS {
        let path = package(fmu, &lib_dir, &out)?;
        println!("wrote {}", path.display());
    }
    Ok(())
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if let Err(e) = run(&args) {
        eprintln!("package-fmus: {e}");
        std::process::exit(1);
    }
}
