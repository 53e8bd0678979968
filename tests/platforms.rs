//! The shipped binaries of every platform in `dist/*.fmu`, tested as binaries (issues 13, 17):
//!
//! * each library exports exactly the 44 fmi2 functions of FMI 2.0 (common, Model Exchange
//!   and co-simulation; an FMU without a Model Exchange face refuses fmi2ModelExchange) and the
//!   75 fmi3 functions of FMI 3.0 (the FMI 3.0 archives hold the same libraries), whatever
//!   linker built it (ELF dynamic symbols, PE export table);
//! * the Linux libraries (linux64, aarch64-linux) need at most glibc 2.17 and no libgcc_s;
//!   the Windows DLLs import only DLLs of a stock Windows 10/11;
//! * the FMUs run: the Fig. 8 closed loop and the Stewart loop, from the FMI 2.0 archives and
//!   from the FMI 3.0 editions, with the project's own master `cosim`, built for each platform
//!   by the same route as the libraries
//!   (`scripts/build-masters.sh`): linux64 under Debian 11's glibc 2.31, win64 under Wine,
//!   aarch64-linux under qemu; each is compared with the native run on this machine;
//! * the zig-linked linux64 libraries give the Fig. 8 loop bit for bit as the natively
//!   linked ones (`scripts/build-fmus.sh --native --out target/fmu-native`);
//! * the variadic FMI logger works across the Windows x64 calling convention (fmi-import's
//!   C shim, cross-built, called from Rust and from the FMU DLLs).
//!
//! The archives tested are those of `target/fmu-all/` (`scripts/test.sh` writes them with
//! `scripts/build-fmus.sh --all-platforms --out target/fmu-all`) when it exists, else `dist/`.
//! A platform whose binaries or test drivers were not built is skipped with a SKIPPED line,
//! unless SERVO_FMUS_REQUIRE_PLATFORMS=1 (CI: scripts/test.sh sets it), which makes it fail.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::collections::BTreeSet;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use test_support::TempDir;

const FMUS: [&str; 4] = [
    "HydraulicServo",
    "JointSpaceController",
    "StewartPlatform",
    "StewartController",
];

/// The 44 functions of FMI 2.0 (fmi2Functions.h: the common functions, the Model Exchange
/// ones and the co-simulation ones).
const FMI2_FUNCTIONS: [&str; 44] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2EnterEventMode",
    "fmi2NewDiscreteStates",
    "fmi2EnterContinuousTimeMode",
    "fmi2CompletedIntegratorStep",
    "fmi2SetTime",
    "fmi2SetContinuousStates",
    "fmi2GetDerivatives",
    "fmi2GetEventIndicators",
    "fmi2GetContinuousStates",
    "fmi2GetNominalsOfContinuousStates",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

/// DLLs every Windows 10 and 11 has in System32 (api-ms-win-core-synch-l1-2-0 is an API set
/// of Windows 8 and later, resolved to kernelbase.dll; bcryptprimitives.dll's ProcessPrng is
/// there since Windows 10).
const STOCK_WINDOWS_DLLS: [&str; 9] = [
    "kernel32.dll",
    "kernelbase.dll",
    "ntdll.dll",
    "msvcrt.dll",
    "advapi32.dll",
    "userenv.dll",
    "ws2_32.dll",
    "bcryptprimitives.dll",
    "api-ms-win-core-synch-l1-2-0.dll",
];

fn repo() -> PathBuf {
    test_support::repo()
}

fn required() -> bool {
    std::env::var("SERVO_FMUS_REQUIRE_PLATFORMS").is_ok_and(|v| v == "1")
}

/// Skips a test (a SKIPPED line on stderr) or, with SERVO_FMUS_REQUIRE_PLATFORMS=1, fails it.
fn skip(test: &str, why: &str) {
    if required() {
        panic!("{test}: {why} (SERVO_FMUS_REQUIRE_PLATFORMS=1)");
    }
    eprintln!("SKIPPED {test}: {why}");
}

/// The folder of the archives under test: target/fmu-all when it holds them, else dist.
fn fmu_dir() -> PathBuf {
    let all = repo().join("target/fmu-all");
    if all.join("HydraulicServo.fmu").is_file() {
        all
    } else {
        repo().join("dist")
    }
}

/// An archive of [`fmu_dir`].
fn archive(name: &str) -> PathBuf {
    let path = fmu_dir().join(name);
    assert!(
        path.is_file(),
        "{} is missing: build the FMUs first with scripts/build-fmus.sh",
        path.display()
    );
    path
}

/// The route that built each platform of [`fmu_dir`] (scripts/build-fmus.sh writes it).
fn route(platform: &str) -> Option<String> {
    let name = fmu_dir()
        .file_name()
        .unwrap()
        .to_string_lossy()
        .into_owned();
    let text =
        std::fs::read_to_string(repo().join(format!("target/fmu-platforms/{name}.txt"))).ok()?;
    text.lines().find_map(|l| {
        l.strip_prefix(platform)
            .and_then(|r| r.strip_prefix(' '))
            .map(str::to_string)
    })
}

/// The entries of an archive.
fn entries(archive: &Path) -> Vec<String> {
    let file =
        std::fs::File::open(archive).unwrap_or_else(|e| panic!("{}: {e}", archive.display()));
    let zip = zip::ZipArchive::new(file).unwrap();
    zip.file_names().map(|n| n.unwrap().to_string()).collect()
}

/// The FMU's library for `platform` (`binaries/<platform>/<id>.<ext>`), written to `dir`;
/// None when the archive has none.
fn library(id: &str, platform: &str, dir: &Path) -> Option<PathBuf> {
    let archive = archive(&format!("{id}.fmu"));
    let ext = if platform.starts_with("win") {
        "dll"
    } else {
        "so"
    };
    let name = format!("binaries/{platform}/{id}.{ext}");
    let file = std::fs::File::open(&archive).unwrap();
    let mut zip = zip::ZipArchive::new(file).unwrap();
    let mut entry = zip.by_name(&name).ok()?;
    let mut bytes = Vec::new();
    entry.read_to_end(&mut bytes).unwrap();
    let path = dir.join(format!("{id}-{platform}.{ext}"));
    std::fs::write(&path, bytes).unwrap();
    Some(path)
}

fn run(program: &str, args: &[&str]) -> Output {
    Command::new(program)
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {program}: {e} (binutils)"))
}

fn stdout_of(program: &str, args: &[&str]) -> String {
    let out = run(program, args);
    assert!(
        out.status.success(),
        "{program} {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// Defined global/weak dynamic symbols of an ELF library (readelf reads every architecture).
fn elf_exports(lib: &Path) -> BTreeSet<String> {
    let text = stdout_of("readelf", &["--dyn-syms", "-W", lib.to_str().unwrap()]);
    text.lines()
        .filter_map(|l| {
            let f: Vec<&str> = l.split_whitespace().collect();
            // Num: Value Size Type Bind Vis Ndx Name
            (f.len() >= 8
                && f[0].ends_with(':')
                && f[6] != "UND"
                && f[6] != "Ndx"
                && matches!(f[4], "GLOBAL" | "WEAK"))
            .then(|| f[7].split('@').next().unwrap_or(f[7]).to_string())
        })
        .collect()
}

/// The GLIBC_x.y versions an ELF library requires (its .gnu.version_r), as (x, y).
fn glibc_versions(lib: &Path) -> BTreeSet<(u32, u32)> {
    let text = stdout_of("readelf", &["--version-info", "-W", lib.to_str().unwrap()]);
    text.split_whitespace()
        .filter_map(|w| w.strip_prefix("GLIBC_"))
        .filter_map(|v| {
            let mut it = v.split('.');
            Some((
                it.next()?.parse().ok()?,
                it.next().unwrap_or("0").parse().ok()?,
            ))
        })
        .collect()
}

fn elf_needed(lib: &Path) -> Vec<String> {
    let text = stdout_of("readelf", &["-d", "-W", lib.to_str().unwrap()]);
    text.lines()
        .filter(|l| l.contains("(NEEDED)"))
        .filter_map(|l| {
            l.split('[')
                .nth(1)
                .map(|s| s.trim_end_matches(']').to_string())
        })
        .collect()
}

/// The PE export table's names and the imported DLLs (objdump -p).
fn pe_exports_and_imports(dll: &Path) -> (BTreeSet<String>, Vec<String>) {
    let text = stdout_of("objdump", &["-p", dll.to_str().unwrap()]);
    let imports = text
        .lines()
        .filter_map(|l| l.trim().strip_prefix("DLL Name: ").map(str::to_string))
        .collect();
    let mut exports = BTreeSet::new();
    let mut in_table = false;
    for line in text.lines() {
        if line.starts_with("[Ordinal/Name Pointer] Table") {
            in_table = true;
        } else if in_table {
            // "\t[   0] fmi2CancelStep"
            match line.trim().split_once(']') {
                Some((_, name)) if line.trim().starts_with('[') => {
                    exports.insert(name.trim().to_string());
                }
                _ => in_table = false,
            }
        }
    }
    (exports, imports)
}

/// Every function of FMI 3.0's `fmi3Functions.h`: the same libraries serve the FMI 3.0
/// archives (`dist/fmi3/`).
const FMI3_FUNCTIONS: [&str; 75] = [
    "fmi3ActivateModelPartition",
    "fmi3CompletedIntegratorStep",
    "fmi3DeserializeFMUState",
    "fmi3DoStep",
    "fmi3EnterConfigurationMode",
    "fmi3EnterContinuousTimeMode",
    "fmi3EnterEventMode",
    "fmi3EnterInitializationMode",
    "fmi3EnterStepMode",
    "fmi3EvaluateDiscreteStates",
    "fmi3ExitConfigurationMode",
    "fmi3ExitInitializationMode",
    "fmi3FreeFMUState",
    "fmi3FreeInstance",
    "fmi3GetAdjointDerivative",
    "fmi3GetBinary",
    "fmi3GetBoolean",
    "fmi3GetClock",
    "fmi3GetContinuousStateDerivatives",
    "fmi3GetContinuousStates",
    "fmi3GetDirectionalDerivative",
    "fmi3GetEventIndicators",
    "fmi3GetFMUState",
    "fmi3GetFloat32",
    "fmi3GetFloat64",
    "fmi3GetInt16",
    "fmi3GetInt32",
    "fmi3GetInt64",
    "fmi3GetInt8",
    "fmi3GetIntervalDecimal",
    "fmi3GetIntervalFraction",
    "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfContinuousStates",
    "fmi3GetNumberOfEventIndicators",
    "fmi3GetNumberOfVariableDependencies",
    "fmi3GetOutputDerivatives",
    "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction",
    "fmi3GetString",
    "fmi3GetUInt16",
    "fmi3GetUInt32",
    "fmi3GetUInt64",
    "fmi3GetUInt8",
    "fmi3GetVariableDependencies",
    "fmi3GetVersion",
    "fmi3InstantiateCoSimulation",
    "fmi3InstantiateModelExchange",
    "fmi3InstantiateScheduledExecution",
    "fmi3Reset",
    "fmi3SerializeFMUState",
    "fmi3SerializedFMUStateSize",
    "fmi3SetBinary",
    "fmi3SetBoolean",
    "fmi3SetClock",
    "fmi3SetContinuousStates",
    "fmi3SetDebugLogging",
    "fmi3SetFMUState",
    "fmi3SetFloat32",
    "fmi3SetFloat64",
    "fmi3SetInt16",
    "fmi3SetInt32",
    "fmi3SetInt64",
    "fmi3SetInt8",
    "fmi3SetIntervalDecimal",
    "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction",
    "fmi3SetString",
    "fmi3SetTime",
    "fmi3SetUInt16",
    "fmi3SetUInt32",
    "fmi3SetUInt64",
    "fmi3SetUInt8",
    "fmi3Terminate",
    "fmi3UpdateDiscreteStates",
];

fn expected_exports() -> BTreeSet<String> {
    FMI2_FUNCTIONS
        .iter()
        .chain(&FMI3_FUNCTIONS)
        .map(|s| s.to_string())
        .collect()
}

#[test]
fn every_library_exports_exactly_the_fmi2_and_fmi3_functions() {
    let dir = TempDir::new("platform-exports");
    let mut checked = Vec::new();
    for id in FMUS {
        for platform in ["linux64", "win64", "aarch64-linux"] {
            let Some(lib) = library(id, platform, dir.path()) else {
                continue;
            };
            let exports = if platform == "win64" {
                pe_exports_and_imports(&lib).0
            } else {
                elf_exports(&lib)
            };
            assert_eq!(
                exports,
                expected_exports(),
                "{id} {platform}: the exported symbols are not the 44 fmi2 and 75 fmi3 functions"
            );
            checked.push(format!("{id}/{platform}"));
        }
    }
    assert!(
        checked.iter().filter(|c| c.ends_with("/linux64")).count() == 4,
        "every FMU has linux64"
    );
    println!(
        "exactly the 44 fmi2 and 75 fmi3 functions: {}",
        checked.join(", ")
    );
}

#[test]
fn linux_libraries_need_at_most_glibc_2_17_and_no_libgcc() {
    let dir = TempDir::new("platform-glibc");
    for platform in ["linux64", "aarch64-linux"] {
        match route(platform) {
            Some(r) if r.contains("glibc-2.17") => {}
            Some(r) => {
                skip(
                    "linux_libraries_need_at_most_glibc_2_17",
                    &format!("{platform} was built by the fallback route ({r})"),
                );
                continue;
            }
            None if platform == "linux64" => {
                panic!("target/fmu-platforms/*.txt is missing: build with scripts/build-fmus.sh")
            }
            None => {
                skip(
                    "linux_libraries_need_at_most_glibc_2_17",
                    &format!("the archives have no {platform} binaries"),
                );
                continue;
            }
        }
        for id in FMUS {
            let lib = library(id, platform, dir.path())
                .unwrap_or_else(|| panic!("{id} has no {platform} library"));
            let versions = glibc_versions(&lib);
            let max = versions.iter().max().copied().unwrap_or((0, 0));
            assert!(
                max <= (2, 17),
                "{id} {platform} needs GLIBC_{}.{} > 2.17: {versions:?}",
                max.0,
                max.1
            );
            let needed = elf_needed(&lib);
            assert!(
                !needed
                    .iter()
                    .any(|n| n.contains("gcc") || n.contains("stdc++")),
                "{id} {platform} needs {needed:?}"
            );
            println!(
                "{id} {platform}: max GLIBC_{}.{}, needs {}",
                max.0,
                max.1,
                needed.join(" ")
            );
        }
    }
}

#[test]
fn windows_dlls_import_only_dlls_of_a_stock_windows() {
    let dir = TempDir::new("platform-imports");
    for id in FMUS {
        let Some(dll) = library(id, "win64", dir.path()) else {
            skip(
                "windows_dlls_import_only_dlls_of_a_stock_windows",
                "the archives have no win64 binaries",
            );
            return;
        };
        let (_, imports) = pe_exports_and_imports(&dll);
        for name in &imports {
            assert!(
                STOCK_WINDOWS_DLLS.contains(&name.to_ascii_lowercase().as_str()),
                "{id}.dll imports {name}, which a stock Windows does not have (imports: {imports:?})"
            );
        }
        println!("{id}.dll imports {}", imports.join(", "));
    }
}

// ---------------------------------------------------------------------------------------
// Running the FMUs on each platform.

/// A scenario of scenarios/ with its FMUs taken from `fmus` (a folder with the four .fmu) and
/// its stop time replaced, written into `dir`.
fn scenario(name: &str, fmus: &Path, stop: Option<&str>, dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(repo().join("scenarios").join(name)).unwrap();
    let mut text = text.replace("\"../dist/", &format!("\"{}/", fmus.display()));
    if let Some(stop) = stop {
        let line = text
            .lines()
            .find(|l| l.starts_with("stop = "))
            .unwrap()
            .to_string();
        text = text.replacen(&line, &format!("stop = {stop}"), 1);
    }
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// The two loops every platform runs: (scenario, stop time).
const LOOPS: [(&str, Option<&str>); 2] =
    [("fig8.toml", None), ("stewart_showcase.toml", Some("1.0"))];

/// The loops with the archives they run on: the FMI 2.0 ones, then the FMI 3.0 editions
/// (the same binaries, driven through their fmi3 functions): (label, folder, scenario,
/// stop time).
fn runs() -> Vec<(&'static str, PathBuf, &'static str, Option<&'static str>)> {
    let mut runs: Vec<_> = LOOPS
        .iter()
        .map(|(name, stop)| ("FMI 2.0", fmu_dir(), *name, *stop))
        .collect();
    runs.extend(
        LOOPS
            .iter()
            .map(|(name, stop)| ("FMI 3.0", fmu_dir().join("fmi3"), *name, *stop)),
    );
    runs
}

/// `cosim run SCENARIO --out CSV` through `launcher` (e.g. the old loader, qemu, wine);
/// returns the CSV text and the master's stderr.
fn cosim(
    launcher: &[&str],
    master: &Path,
    scenario: &Path,
    csv: &Path,
    env: &[(&str, &str)],
) -> (String, String) {
    let (program, pre) = match launcher.split_first() {
        Some((p, rest)) => (p.to_string(), rest.to_vec()),
        None => (master.display().to_string(), Vec::new()),
    };
    let mut cmd = Command::new(&program);
    cmd.args(pre);
    if !launcher.is_empty() {
        cmd.arg(master);
    }
    cmd.args([
        "run",
        scenario.to_str().unwrap(),
        "--out",
        csv.to_str().unwrap(),
    ]);
    cmd.envs(env.iter().copied());
    let out = cmd
        .output()
        .unwrap_or_else(|e| panic!("cannot run {program}: {e}"));
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(
        out.status.success(),
        "{program} {}: {stderr}",
        master.display()
    );
    (
        std::fs::read_to_string(csv).unwrap_or_else(|e| panic!("{}: {e}; {stderr}", csv.display())),
        stderr,
    )
}

fn native_master() -> PathBuf {
    let master = repo().join("target/release/cosim");
    assert!(
        master.is_file(),
        "{} is missing: cargo build --release -p cosim",
        master.display()
    );
    master
}

/// Worst differences of two CSVs of the same run: (values compared, values that differ,
/// worst difference relative to its column's largest |value|, its column).
fn compare_csv(a: &str, b: &str) -> (usize, usize, f64, String) {
    let (mut n, mut differ, mut worst, mut column) = (0, 0, 0.0f64, String::new());
    let mut la = a.lines();
    let mut lb = b.lines();
    let header: Vec<&str> = la.next().unwrap().split(',').collect();
    assert_eq!(
        lb.next().unwrap().split(',').collect::<Vec<_>>(),
        header,
        "headers differ"
    );
    let rows_a: Vec<Vec<f64>> = la
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let rows_b: Vec<Vec<f64>> = lb
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows_a.len(), rows_b.len(), "row counts differ");
    for (j, name) in header.iter().enumerate() {
        let scale = rows_a
            .iter()
            .map(|r| r[j].abs())
            .fold(0.0, f64::max)
            .max(f64::MIN_POSITIVE);
        for (ra, rb) in rows_a.iter().zip(&rows_b) {
            n += 1;
            if ra[j].to_bits() != rb[j].to_bits() {
                differ += 1;
                let rel = (ra[j] - rb[j]).abs() / scale;
                // NaN counts as worst too.
                if rel.is_nan() || rel > worst {
                    worst = rel;
                    column = name.to_string();
                }
            }
        }
    }
    (n, differ, worst, column)
}

#[test]
fn zig_linked_linux64_fmus_give_the_native_builds_results_to_the_bit() {
    let native = repo().join("target/fmu-native");
    if !route("linux64").is_some_and(|r| r.starts_with("zig")) {
        return skip("zig_linked_..._to_the_bit", "linux64 was not built by zig");
    }
    if !native.join("HydraulicServo.fmu").is_file() {
        return skip(
            "zig_linked_..._to_the_bit",
            "target/fmu-native is missing (scripts/build-fmus.sh --native --out target/fmu-native)",
        );
    }
    let dir = TempDir::new("platform-zig-native");
    for (name, stop) in LOOPS {
        let zig = cosim(
            &[],
            &native_master(),
            &scenario(name, &fmu_dir(), stop, dir.path()),
            &dir.path().join("zig.csv"),
            &[],
        )
        .0;
        let nat_dir = dir.path().join("native");
        std::fs::create_dir_all(&nat_dir).unwrap();
        let nat = cosim(
            &[],
            &native_master(),
            &scenario(name, &native, stop, &nat_dir),
            &dir.path().join("native.csv"),
            &[],
        )
        .0;
        assert!(
            zig == nat,
            "{name}: the zig-linked FMUs differ from the native ones: {:?}",
            compare_csv(&nat, &zig)
        );
        println!("{name}: zig-linked and natively linked FMUs give the same CSV, byte for byte ({} bytes)", zig.len());
    }
}

#[test]
fn linux64_fmus_run_under_debian_11_glibc_2_31_as_here() {
    let lib = repo().join(".tools/glibc-2.31/lib/x86_64-linux-gnu");
    let master = repo().join("target/cross-linux64/x86_64-unknown-linux-gnu/release/cosim");
    if !lib.join("ld-2.31.so").is_file() || !master.is_file() {
        return skip(
            "linux64_fmus_run_under_debian_11_glibc_2_31",
            "scripts/fetch-glibc.sh and scripts/build-masters.sh were not run",
        );
    }
    if !route("linux64").is_some_and(|r| r.contains("glibc-2.17")) {
        return skip(
            "linux64_fmus_run_under_debian_11_glibc_2_31",
            "linux64 was built natively (needs this machine's glibc)",
        );
    }
    let loader = lib.join("ld-2.31.so");
    let launcher = [
        loader.to_str().unwrap(),
        "--library-path",
        lib.to_str().unwrap(),
    ];
    let dir = TempDir::new("platform-glibc231");
    for (name, stop) in LOOPS {
        let s = scenario(name, &fmu_dir(), stop, dir.path());
        let here = cosim(&[], &native_master(), &s, &dir.path().join("here.csv"), &[]).0;
        let (old, stderr) = cosim(&launcher, &master, &s, &dir.path().join("old.csv"), &[]);
        let (n, differ, worst, column) = compare_csv(&here, &old);
        // The FMUs call the host's libm, and glibc's is not the same in 2.31 and 2.36: hypot
        // (rewritten in 2.35), tanh, atan2, asin and acos round differently in the last bit
        // for some arguments (exp, pow, sin, cos agree). Fig. 8 moves 2 values by round-off;
        // the Stewart loop, whose kinematics use atan2/asin, carries such differences on to
        // about 1e-11 of a column's scale.
        assert!(
            worst <= 1e-9,
            "{name} under glibc 2.31: worst {worst:e} of the column scale in {column}\n{stderr}"
        );
        println!("{name} under Debian 11's glibc 2.31: {differ} of {n} values differ from glibc 2.36's, worst {worst:.1e} of its column's scale ({column})");
    }
}

/// The Windows test programs, run by wine with WINEPREFIX=target/wine-prefix.
fn wine() -> Option<(PathBuf, Vec<(&'static str, String)>)> {
    let dir = repo().join("target/cross-debian/wine");
    if !dir.join("cosim.exe").is_file() || Command::new("wine").arg("--version").output().is_err() {
        return None;
    }
    let prefix = repo().join("target/wine-prefix");
    std::fs::create_dir_all(&prefix).unwrap();
    Some((
        dir,
        vec![
            ("WINEPREFIX", prefix.display().to_string()),
            ("WINEDEBUG", "-all".to_string()),
        ],
    ))
}

fn env_refs<'a>(env: &'a [(&'static str, String)]) -> Vec<(&'static str, &'a str)> {
    env.iter().map(|(k, v)| (*k, v.as_str())).collect()
}

#[test]
fn win64_fmus_run_under_wine_and_agree_with_linux64() {
    let Some((dir, env)) = wine() else {
        return skip("win64_fmus_run_under_wine", "no wine or no cross-built cosim.exe (scripts/install-cross.sh, scripts/build-masters.sh)");
    };
    if !entries(&archive("HydraulicServo.fmu"))
        .iter()
        .any(|e| e.starts_with("binaries/win64/"))
    {
        return skip(
            "win64_fmus_run_under_wine",
            "the archives have no win64 binaries (scripts/build-fmus.sh --all-platforms)",
        );
    }
    let tmp = TempDir::new("platform-wine");
    for (version, fmus, name, stop) in runs() {
        let s = scenario(name, &fmus, stop, tmp.path());
        let linux = cosim(
            &[],
            &native_master(),
            &s,
            &tmp.path().join("linux.csv"),
            &[],
        )
        .0;
        let (windows, stderr) = cosim(
            &["wine"],
            &dir.join("cosim.exe"),
            &s,
            &tmp.path().join("windows.csv"),
            &env_refs(&env),
        );
        let (n, differ, worst, column) = compare_csv(&linux, &windows);
        // The DLLs' libm is msvcrt's (here Wine's), not glibc's: exp, pow, hypot, tanh,
        // atan2, ... round differently in the last bit for some arguments, and the
        // closed loop carries those differences on.
        assert!(
            worst <= 1e-9,
            "{name} under Wine: worst {worst:e} of the column scale in {column}\n{stderr}"
        );
        println!("{name} ({version}), win64 under Wine vs linux64: {differ} of {n} values differ, worst {worst:.1e} of its column's scale ({column})");
    }
}

#[test]
fn the_variadic_logger_works_across_the_windows_calling_convention() {
    let Some((dir, env)) = wine() else {
        return skip(
            "the_variadic_logger_works_across_the_windows_calling_convention",
            "no wine or no cross-built test programs",
        );
    };
    // 1. fmi-import's own logger test, cross-built: Rust calls the C shim's variadic
    //    fmi_import_logger with strings, ints and doubles.
    let out = Command::new("wine")
        .arg(dir.join("logger.exe"))
        .envs(env_refs(&env))
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success() && text.contains("test result: ok"),
        "logger.exe under wine:\n{text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    println!(
        "fmi-import's logger tests under Wine: {}",
        text.lines()
            .find(|l| l.contains("test result"))
            .unwrap_or("")
    );
    // 2. An FMU DLL logs through the master's C shim: an out-of-range parameter, the same
    //    message as on linux64.
    if !entries(&archive("HydraulicServo.fmu"))
        .iter()
        .any(|e| e.starts_with("binaries/win64/"))
    {
        return skip(
            "the_variadic_logger_works_across_the_windows_calling_convention",
            "the archives have no win64 binaries",
        );
    }
    let tmp = TempDir::new("platform-wine-log");
    let s = scenario("fig8.toml", &fmu_dir(), None, tmp.path());
    let text = std::fs::read_to_string(&s)
        .unwrap()
        .replacen("\nm_load = 60 ", "\nm_load = -5 ", 1);
    std::fs::write(&s, text).unwrap();
    let message = |program: &str, args: &[&str], env: &[(&str, &str)]| {
        let out = Command::new(program)
            .args(args)
            .arg("run")
            .arg(&s)
            .envs(env.iter().copied())
            .output()
            .unwrap();
        assert!(!out.status.success(), "m_load = -5 must fail");
        let err = String::from_utf8_lossy(&out.stderr).into_owned();
        err.lines()
            .find(|l| l.contains("FMU message"))
            .map(|l| l.split("FMU message: ").nth(1).unwrap_or("").to_string())
            .unwrap_or(err)
    };
    let linux = message(native_master().to_str().unwrap(), &[], &[]);
    let windows = message(
        "wine",
        &[dir.join("cosim.exe").to_str().unwrap()],
        &env_refs(&env),
    );
    assert!(linux.contains("must be >= 0, is -5"), "{linux}");
    assert_eq!(
        windows, linux,
        "the FMU's log message differs under Windows"
    );
    println!("HydraulicServo.dll's log message through the shim: {windows}");
}

#[test]
fn aarch64_fmus_run_under_qemu_and_agree_with_linux64() {
    let master = repo().join("target/cross-debian/aarch64/cosim");
    let sysroot = Path::new("/usr/aarch64-linux-gnu");
    if !master.is_file()
        || !sysroot.is_dir()
        || Command::new("qemu-aarch64-static")
            .arg("--version")
            .output()
            .is_err()
    {
        return skip("aarch64_fmus_run_under_qemu", "no qemu-aarch64-static, sysroot or cross-built master (scripts/install-cross.sh, scripts/build-masters.sh)");
    }
    if !entries(&archive("HydraulicServo.fmu"))
        .iter()
        .any(|e| e.starts_with("binaries/aarch64-linux/"))
    {
        return skip(
            "aarch64_fmus_run_under_qemu",
            "the archives have no aarch64-linux binaries (scripts/build-fmus.sh --all-platforms)",
        );
    }
    let tmp = TempDir::new("platform-qemu");
    for (version, fmus, name, stop) in runs() {
        let s = scenario(name, &fmus, stop, tmp.path());
        let linux = cosim(
            &[],
            &native_master(),
            &s,
            &tmp.path().join("linux.csv"),
            &[],
        )
        .0;
        let (arm, stderr) = cosim(
            &["qemu-aarch64-static", "-L", sysroot.to_str().unwrap()],
            &master,
            &s,
            &tmp.path().join("arm.csv"),
            &[],
        );
        let (n, differ, worst, column) = compare_csv(&linux, &arm);
        assert!(
            worst <= 1e-9,
            "{name} on aarch64: worst {worst:e} of the column scale in {column}\n{stderr}"
        );
        println!("{name} ({version}), aarch64-linux under qemu vs linux64: {differ} of {n} values differ, worst {worst:.1e} of its column's scale ({column})");
    }
}

// ---------------------------------------------------------------------------------------
// The whole-FMU API tests, the fuzzer and the instances/threads tests (tests/fmi_api.rs,
// tests/fuzz_api.rs, tests/instances.rs), cross-built
// and run against the foreign libraries. They read `dist/` (a path fixed when they were
// compiled), so they run in a private mount namespace in which `dist/` is the folder of the
// all-platform archives (root: unshare -m, mount --bind). Left out: fmi_api's packaging
// test, which runs the packager of the platform it was built for on that platform's build
// folders (a host-side check; it runs natively in `cargo test`).

/// `program args` with `dist/` replaced by [`fmu_dir`]; for Wine, a Wine server of its own
/// inside the namespace (it opens the files), waited for before returning.
fn in_namespace(program: &str, args: &[&str], env: &[(&str, &str)]) -> Option<Output> {
    let probe = Command::new("unshare")
        .args(["-m", "--propagation", "private", "true"])
        .output();
    if !probe.is_ok_and(|o| o.status.success()) {
        return None;
    }
    let script = r#"mount --bind "$1" "$2" || exit 97; shift 2; "$@"; rc=$?; [ -z "${WINEPREFIX:-}" ] || wineserver -w; exit $rc"#;
    let out = Command::new("unshare")
        .args(["-m", "--propagation", "private", "sh", "-c", script, "sh"])
        .arg(fmu_dir())
        .arg(repo().join("dist"))
        .arg(program)
        .args(args)
        .envs(env.iter().copied())
        .output()
        .unwrap();
    Some(out)
}

/// Runs the cross-built fmi_api, fuzz_api and instances test programs of `folder` through
/// `launcher`; `fmi_api_args` go to fmi_api.
fn whole_fmu_tests(
    test: &str,
    launcher: &[&str],
    folder: &Path,
    suffix: &str,
    env: &[(&str, &str)],
    fmi_api_args: &[&str],
) {
    let mut api = vec!["--skip", "packaging_is_reproducible"];
    api.extend_from_slice(fmi_api_args);
    for (name, args) in [
        ("fmi_api", api),
        ("fuzz_api", vec![]),
        ("instances", vec![]),
    ] {
        let exe = folder.join(format!("{name}{suffix}"));
        if !exe.is_file() {
            return skip(
                test,
                &format!("{} was not built (scripts/build-masters.sh)", exe.display()),
            );
        }
        let (program, mut all) = match launcher.split_first() {
            Some((p, rest)) => (*p, rest.to_vec()),
            None => (exe.to_str().unwrap(), Vec::new()),
        };
        if !launcher.is_empty() {
            all.push(exe.to_str().unwrap());
        }
        all.extend(args.iter().copied());
        let Some(out) = in_namespace(program, &all, env) else {
            return skip(test, "no private mount namespace (unshare -m needs root)");
        };
        let stdout = String::from_utf8_lossy(&out.stdout);
        let result = stdout
            .lines()
            .rev()
            .find(|l| l.starts_with("test result:"))
            .unwrap_or("");
        assert!(
            out.status.success() && result.starts_with("test result: ok"),
            "{test}: {name}{suffix} failed:\n{stdout}\n{}",
            String::from_utf8_lossy(&out.stderr)
        );
        println!("{test}: {name}{suffix}: {result}");
    }
}

#[test]
fn whole_fmu_api_and_fuzz_tests_pass_under_wine_against_the_win64_dlls() {
    let test = "whole_fmu_tests_under_wine";
    let Some((dir, _)) = wine() else {
        return skip(test, "no wine or no cross-built test programs");
    };
    if !entries(&archive("HydraulicServo.fmu"))
        .iter()
        .any(|e| e.starts_with("binaries/win64/"))
    {
        return skip(test, "the archives have no win64 binaries");
    }
    let prefix = repo().join("target/wine-prefix-api");
    std::fs::create_dir_all(&prefix).unwrap();
    let prefix = prefix.display().to_string();
    whole_fmu_tests(
        test,
        &["wine"],
        &dir,
        ".exe",
        &[("WINEPREFIX", &prefix), ("WINEDEBUG", "-all")],
        &[],
    );
}

#[test]
fn whole_fmu_api_and_fuzz_tests_pass_under_qemu_against_the_aarch64_libraries() {
    let test = "whole_fmu_tests_under_qemu";
    let folder = repo().join("target/cross-debian/aarch64");
    if Command::new("qemu-aarch64-static")
        .arg("--version")
        .output()
        .is_err()
    {
        return skip(test, "no qemu-aarch64-static (scripts/install-cross.sh)");
    }
    if !entries(&archive("HydraulicServo.fmu"))
        .iter()
        .any(|e| e.starts_with("binaries/aarch64-linux/"))
    {
        return skip(test, "the archives have no aarch64-linux binaries");
    }
    // The fuzzer's default 2000 sequences per FMU take minutes under emulation: 300.
    // fmi_api runs one test at a time: with parallel test threads, which load and unload
    // fresh copies of the libraries all the time, qemu-user 7.2 lets the emulated program
    // fault now and then (SIGSEGV in about half of the runs on a loaded machine; none in
    // 6 runs with one thread), while the threads-and-instances tests (tests/instances.rs:
    // many instances of one loaded library on many threads) pass under the same load.
    whole_fmu_tests(
        test,
        &["qemu-aarch64-static", "-L", "/usr/aarch64-linux-gnu"],
        &folder,
        "",
        &[("FUZZ_SEQUENCES", "300")],
        &["--test-threads=1"],
    );
}
