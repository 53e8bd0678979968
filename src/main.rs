//! `package-fmus`: writes `dist/HydraulicServo.fmu`, `dist/JointSpaceController.fmu`,
//! `dist/StewartPlatform.fmu` and `dist/StewartController.fmu`, and their FMI 3.0 editions
//! `dist/fmi3/<Name>.fmu` (the same binaries under FMI 3.0's platform tuples), from
//! the release libraries of each platform and the model descriptions that `build.rs`
//! generated from the variable declarations. The same inputs give byte-identical archives
//! (fixed timestamps and permissions, fixed entry order: the model description, the block
//! icon drawn from `servo_figures::icon`, the binaries in the order of [`PLATFORMS`], the
//! documentation).

use std::io::Write;
use std::path::{Path, PathBuf};
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

/// One FMU: its identifier, the crate's library name (the cdylib is `lib<name>.so` on Linux,
/// `<name>.dll` on Windows) and the generated files.
struct Fmu {
    identifier: &'static str,
    /// The block icon importers draw (`model.png`, `terminalsAndIcons/icon.png`).
    icon: servo_figures::icon::Icon,
    library: &'static str,
    model_description: &'static str,
    /// The FMI 3.0 edition's description and documentation (the same binaries serve both
    /// versions).
    model_description3: &'static str,
    documentation: &'static str,
    documentation3: &'static str,
}

/// One entry of [`FMUS`]: identifier, library file, generated files.
macro_rules! fmu {
    ($id:literal, $lib:literal, $icon:ident) => {
        Fmu {
            identifier: $id,
            icon: servo_figures::icon::Icon::$icon,
            library: $lib,
            model_description: include_str!(concat!(
                env!("OUT_DIR"),
                "/",
                $id,
                "/modelDescription.xml"
            )),
            model_description3: include_str!(concat!(
                env!("OUT_DIR"),
                "/",
                $id,
                "/modelDescription3.xml"
            )),
            documentation: include_str!(concat!(env!("OUT_DIR"), "/", $id, "/index.html")),
            documentation3: include_str!(concat!(env!("OUT_DIR"), "/", $id, "/index3.html")),
        }
    };
}

const FMUS: [Fmu; 4] = [
    fmu!("HydraulicServo", "hydraulic_servo", Servo),
    fmu!("JointSpaceController", "joint_space_controller", Law),
    fmu!("StewartPlatform", "stewart_platform", Platform),
    fmu!("StewartController", "stewart_controller", PlatformLaw),
];

/// One `binaries/<folder>` of the archives: the FMI 2.0 platform folder name, the library
/// file name cargo gives a cdylib on that target (`{}` = the crate's library name) and the
/// extension the standard requires there.
struct Platform {
    folder: &'static str,
    /// The FMI 3.0 platform tuple (FMI 3.0 §2.5.1.1).
    folder3: &'static str,
    cargo_file: &'static str,
    extension: &'static str,
}

/// Every platform the packager knows, in archive order. linux64, win64 and darwin64 are the
/// FMI 2.0 names for x86_64 (§2.3 of FMI 2.0.x); for every other platform FMI 2.0.4/2.0.5
/// refer to the FMI 3.0 platform tuples, so 64-bit ARM Linux is `aarch64-linux` and an
/// Apple-silicon Mac `aarch64-darwin`.
const PLATFORMS: [Platform; 5] = [
    Platform {
        folder: "linux64",
        folder3: "x86_64-linux",
        cargo_file: "lib{}.so",
        extension: "so",
    },
    Platform {
        folder: "win64",
        folder3: "x86_64-windows",
        cargo_file: "{}.dll",
        extension: "dll",
    },
    Platform {
        folder: "aarch64-linux",
        folder3: "aarch64-linux",
        cargo_file: "lib{}.so",
        extension: "so",
    },
    Platform {
        folder: "darwin64",
        folder3: "x86_64-darwin",
        cargo_file: "lib{}.dylib",
        extension: "dylib",
    },
    Platform {
        folder: "aarch64-darwin",
        folder3: "aarch64-darwin",
        cargo_file: "lib{}.dylib",
        extension: "dylib",
    },
];

const USAGE: &str = "usage: package-fmus [--out DIR] [--lib-dir DIR] [--platform NAME=DIR]...

Writes DIR/HydraulicServo.fmu, DIR/JointSpaceController.fmu, DIR/StewartPlatform.fmu and
DIR/StewartController.fmu (default DIR: dist), and their FMI 3.0 editions in DIR/fmi3/.
--platform NAME=DIR   take the libraries of binaries/NAME from DIR (NAME: linux64, win64,
                      aarch64-linux, darwin64 or aarch64-darwin; DIR holds cargo's
                      lib<crate>.so, <crate>.dll or lib<crate>.dylib files).
                      May be repeated; the archives list the platforms in the order above.
--lib-dir DIR         the same as --platform linux64=DIR.
Without either, the platforms and folders of the last `scripts/build-fmus.sh` into dist/
(target/fmu-platforms/dist.recipe, one NAME=DIR a line), so that a plain run repeats dist/;
without that file, linux64 from the folder of this binary (target/release after
`cargo build --release`).";

/// The FMI version of an archive: which description and platform folder names it takes.
#[derive(Clone, Copy, PartialEq)]
enum Version {
    Fmi2,
    Fmi3,
}

fn package(
    fmu: &Fmu,
    version: Version,
    libs: &[(&Platform, PathBuf)],
    out: &Path,
) -> Result<PathBuf, String> {
    let mut binaries = Vec::with_capacity(libs.len());
    for (platform, dir) in libs {
        let lib_path = dir.join(platform.cargo_file.replace("{}", fmu.library));
        let binary = std::fs::read(&lib_path).map_err(|e| {
            format!(
                "{}: {e} (build it first: scripts/build-fmus.sh)",
                lib_path.display()
            )
        })?;
        let folder = match version {
            Version::Fmi2 => platform.folder,
            Version::Fmi3 => platform.folder3,
        };
        binaries.push((
            format!(
                "binaries/{folder}/{}.{}",
                fmu.identifier, platform.extension
            ),
            binary,
        ));
    }
    let path = out.join(format!("{}.fmu", fmu.identifier));
    let file = std::fs::File::create(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut zip = ZipWriter::new(file);
    let options = SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .last_modified_time(DateTime::default())
        .unix_permissions(0o644);
    let description = match version {
        Version::Fmi2 => fmu.model_description,
        Version::Fmi3 => fmu.model_description3,
    };
    let icon = servo_figures::icon::icon(fmu.icon)
        .map_err(|e| format!("{}: drawing the icon: {e}", fmu.identifier))?;
    let icon_entry = match version {
        Version::Fmi2 => "model.png",
        Version::Fmi3 => "terminalsAndIcons/icon.png",
    };
    let mut entries: Vec<(String, &[u8])> = vec![
        ("modelDescription.xml".into(), description.as_bytes()),
        (icon_entry.into(), icon.as_slice()),
    ];
    entries.extend(
        binaries
            .iter()
            .map(|(name, bytes)| (name.clone(), bytes.as_slice())),
    );
    let documentation = match version {
        Version::Fmi2 => fmu.documentation,
        Version::Fmi3 => fmu.documentation3,
    };
    entries.push(("documentation/index.html".into(), documentation.as_bytes()));
    for (name, bytes) in entries {
        zip.start_file(name.as_str(), options)
            .map_err(|e| format!("{}: {name}: {e}", path.display()))?;
        zip.write_all(bytes)
            .map_err(|e| format!("{}: {name}: {e}", path.display()))?;
    }
    zip.finish()
        .map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(path)
}

type Dirs = [Option<PathBuf>; PLATFORMS.len()];

/// Records DIR as the library folder of the platform NAME.
fn set(dirs: &mut Dirs, name: &str, dir: PathBuf) -> Result<(), String> {
    let index = PLATFORMS
        .iter()
        .position(|p| p.folder == name)
        .ok_or_else(|| format!("unknown platform {name:?} (linux64, win64, aarch64-linux, darwin64 or aarch64-darwin)"))?;
    dirs[index] = Some(dir);
    Ok(())
}

/// The default platforms: the recipe of the last `scripts/build-fmus.sh` into dist/ when
/// there is one, else linux64 from this binary's folder.
fn default_dirs(dirs: &mut Dirs) -> Result<(), String> {
    let here = std::env::current_exe()
        .map_err(|e| e.to_string())?
        .parent()
        .map(Path::to_path_buf)
        .ok_or("cannot locate this binary's folder")?;
    let recipe = here.join("..").join("fmu-platforms").join("dist.recipe");
    let Ok(text) = std::fs::read_to_string(&recipe) else {
        dirs[0] = Some(here);
        return Ok(());
    };
    for line in text.lines().map(str::trim).filter(|l| !l.is_empty()) {
        let (name, dir) = line
            .split_once('=')
            .ok_or_else(|| format!("{}: expected NAME=DIR, got {line:?}", recipe.display()))?;
        set(dirs, name, PathBuf::from(dir))?;
    }
    Ok(())
}

fn run(args: &[String]) -> Result<(), String> {
    let mut out = PathBuf::from("dist");
    let mut dirs: Dirs = Default::default();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--out" => out = it.next().map(PathBuf::from).ok_or("--out needs a folder")?,
            "--lib-dir" => set(
                &mut dirs,
                "linux64",
                it.next()
                    .map(PathBuf::from)
                    .ok_or("--lib-dir needs a folder")?,
            )?,
            "--platform" => {
                let spec = it.next().ok_or("--platform needs NAME=DIR")?;
                let (name, dir) = spec
                    .split_once('=')
                    .ok_or_else(|| format!("--platform needs NAME=DIR, got {spec:?}"))?;
                set(&mut dirs, name, PathBuf::from(dir))?;
            }
            "-h" | "--help" => {
                println!("{USAGE}");
                return Ok(());
            }
            other => return Err(format!("unknown argument {other}\n{USAGE}")),
        }
    }
    if dirs.iter().all(Option::is_none) {
        default_dirs(&mut dirs)?;
    }
    let libs: Vec<(&Platform, PathBuf)> = PLATFORMS
        .iter()
        .zip(dirs)
        .filter_map(|(p, d)| d.map(|d| (p, d)))
        .collect();
    std::fs::create_dir_all(&out).map_err(|e| format!("{}: {e}", out.display()))?;
    let names: Vec<&str> = libs.iter().map(|(p, _)| p.folder).collect();
    let out3 = out.join("fmi3");
    std::fs::create_dir_all(&out3).map_err(|e| format!("{}: {e}", out3.display()))?;
    for fmu in &FMUS {
        let path = package(fmu, Version::Fmi2, &libs, &out)?;
        println!("wrote {} ({})", path.display(), names.join(", "));
        let path = package(fmu, Version::Fmi3, &libs, &out3)?;
        println!("wrote {} (FMI 3.0)", path.display());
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
