//! Helpers the integration tests of every crate share.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU32, Ordering};

/// The repository root (the workspace folder; this crate sits directly in it).
pub fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map_or_else(|| PathBuf::from(".."), Path::to_path_buf)
}

/// `dist/<name>` of the repository, panicking with the build instruction when the FMU has not
/// been built.
#[allow(clippy::panic)]
pub fn dist_fmu(name: &str) -> PathBuf {
    let path = repo().join("dist").join(name);
    if !path.is_file() {
        panic!(
            "{} is missing: build the FMUs first with `cd {} && scripts/build-fmus.sh`",
            path.display(),
            repo().display()
        );
    }
    path
}

/// A fresh, uniquely named folder under the system's temp dir, removed on drop.
pub struct TempDir(PathBuf);

impl TempDir {
    /// `<temp>/servo-<label>-<pid>-<n>-<ns>`, created empty. Panics (it is for tests) when the
    /// folder cannot be created.
    #[allow(clippy::panic)]
    pub fn new(label: &str) -> TempDir {
        static COUNTER: AtomicU32 = AtomicU32::new(0);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.subsec_nanos())
            .unwrap_or(0);
        let path =
            std::env::temp_dir().join(format!("servo-{label}-{}-{n}-{nanos}", std::process::id()));
        let _ = std::fs::remove_dir_all(&path);
        if let Err(e) = std::fs::create_dir_all(&path) {
            panic!("cannot create {}: {e}", path.display());
        }
        TempDir(path)
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.0
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// `test-support/c`: `fmi2_types.h`, the FMI 2.0 types every C test FMU includes.
pub fn c_include() -> PathBuf {
    repo().join("test-support").join("c")
}

/// Compiles C `sources` into the shared library `library` with the system's C compiler
/// (`$CC`, else `cc`): `-shared -fPIC -O2 -Wall -Wextra`, [`c_include`] and the `include` folders, `-D` for each
/// of `defines`, and libm. Panics (it is for tests) with the compiler's output on failure.
#[allow(clippy::panic)]
pub fn compile_c_library(
    sources: &[PathBuf],
    include: &[PathBuf],
    defines: &[&str],
    library: &Path,
) {
    let compiler = std::env::var("CC").unwrap_or_else(|_| "cc".to_owned());
    let mut command = std::process::Command::new(&compiler);
    command
        .args(["-shared", "-fPIC", "-O2", "-Wall", "-Wextra", "-o"])
        .arg(library);
    command.args(sources);
    command.arg("-I").arg(c_include());
    for folder in include {
        command.arg("-I").arg(folder);
    }
    for define in defines {
        command.arg(format!("-D{define}"));
    }
    command.arg("-lm");
    let output = command
        .output()
        .unwrap_or_else(|e| panic!("cannot run {compiler}: {e}"));
    if !output.status.success() {
        panic!(
            "compiling {} failed:\n{}",
            library.display(),
            String::from_utf8_lossy(&output.stderr)
        );
    }
}

/// The reference-shaped C test FMUs of fmi-import's test suite (after the Modelica
/// Association's Reference FMUs, one folder each under `fmi-import/tests/c/reference/`) that
/// also have an FMI 3.0 description (`modelDescription3.xml`, compiled with `fmu_base3.c`).
pub const REFERENCE_MODELS3: [&str; 4] = ["BouncingBall", "Dahlquist", "Feedthrough", "StateSpace"];

/// `fmi-import/tests/c/reference`: the entry points of each version (`fmu_base.c`,
/// `fmu_base3.c`), the hooks a model may leave out (`model_defaults.c`), one folder per model.
pub fn reference_sources() -> PathBuf {
    repo()
        .join("fmi-import")
        .join("tests")
        .join("c")
        .join("reference")
}

/// Writes the unpacked FMI 2.0 FMU `model` (a folder of [`reference_sources`]) into `dir`:
/// its `modelDescription.xml` and `binaries/<platform>/<model>.<extension>` for this machine
/// (`fmi_sys::fmi2::PLATFORM`), compiled from `fmu_base.c` and the model's `model.c`. Returns
/// the library path.
pub fn reference_fmu(model: &str, dir: &Path) -> PathBuf {
    let platform = fmi_sys::fmi2::PLATFORM;
    build_reference_fmu(model, dir, platform, "modelDescription.xml", "fmu_base.c")
}

/// [`reference_fmu`] for the model's FMI 3.0 face (one of [`REFERENCE_MODELS3`]): its
/// `modelDescription3.xml` as the archive's `modelDescription.xml`, the library compiled from
/// `fmu_base3.c` under the FMI 3.0 platform tuple (`fmi_sys::fmi3::PLATFORM`).
pub fn reference_fmu3(model: &str, dir: &Path) -> PathBuf {
    let platform = (fmi_sys::fmi3::PLATFORM, fmi_sys::fmi2::PLATFORM.1);
    build_reference_fmu(model, dir, platform, "modelDescription3.xml", "fmu_base3.c")
}

/// [`reference_fmu`] packed as `<dir>/<model>.fmu` (unpacked beside it). Returns the archive.
pub fn reference_fmu_archive(dir: &Path, model: &str) -> PathBuf {
    archive(dir, &format!("{model}.fmu"), |unpacked| {
        reference_fmu(model, unpacked)
    })
}

/// [`reference_fmu3`] packed as `<dir>/<model>3.fmu`. Returns the archive.
pub fn reference_fmu3_archive(dir: &Path, model: &str) -> PathBuf {
    archive(dir, &format!("{model}3.fmu"), |unpacked| {
        reference_fmu3(model, unpacked)
    })
}

/// `<dir>/<name>` packed from the FMU `build` writes into `<dir>/<name>-unpacked`.
fn archive(dir: &Path, name: &str, build: impl FnOnce(&Path) -> PathBuf) -> PathBuf {
    let unpacked = dir.join(format!("{name}-unpacked"));
    let library = build(&unpacked);
    let archive = dir.join(name);
    pack_fmu(&unpacked, &library, &archive);
    archive
}

/// Packs the unpacked FMU `unpacked` (its `modelDescription.xml` and `library`, a path
/// inside it) as the archive `archive`. Panics (it is for tests) when a file cannot be read or
/// written.
#[allow(clippy::panic)]
pub fn pack_fmu(unpacked: &Path, library: &Path, archive: &Path) {
    use std::io::Write;
    let fail =
        |what: &dyn std::fmt::Display| -> ! { panic!("packing {}: {what}", archive.display()) };
    let file = std::fs::File::create(archive).unwrap_or_else(|e| fail(&e));
    let mut zip = zip::ZipWriter::new(file);
    let options = zip::write::SimpleFileOptions::default();
    let entry = library
        .strip_prefix(unpacked)
        .unwrap_or_else(|e| fail(&e))
        .to_string_lossy()
        .replace('\\', "/");
    for (name, path) in [
        (
            "modelDescription.xml".to_owned(),
            unpacked.join("modelDescription.xml"),
        ),
        (entry, library.to_path_buf()),
    ] {
        let data = std::fs::read(&path).unwrap_or_else(|e| fail(&e));
        zip.start_file(name, options).unwrap_or_else(|e| fail(&e));
        zip.write_all(&data).unwrap_or_else(|e| fail(&e));
    }
    zip.finish().unwrap_or_else(|e| fail(&e));
}

#[allow(clippy::panic)]
fn build_reference_fmu(
    model: &str,
    dir: &Path,
    platform: (&str, &str),
    description: &str,
    base: &str,
) -> PathBuf {
    let sources = reference_sources();
    let (folder, extension) = platform;
    let bin = dir.join("binaries").join(folder);
    if let Err(e) = std::fs::create_dir_all(&bin) {
        panic!("cannot create {}: {e}", bin.display());
    }
    let xml = sources.join(model).join(description);
    if let Err(e) = std::fs::copy(&xml, dir.join("modelDescription.xml")) {
        panic!("cannot copy {}: {e}", xml.display());
    }
    let library = bin.join(format!("{model}.{extension}"));
    // A model whose description declares Model Exchange supplies its hooks (model.h).
    let exchange = std::fs::read_to_string(&xml).is_ok_and(|x| x.contains("<ModelExchange"));
    let defines: &[&str] = if exchange { &["MODEL_EXCHANGE"] } else { &[] };
    compile_c_library(
        &[
            sources.join(base),
            sources.join("model_defaults.c"),
            sources.join(model).join("model.c"),
        ],
        std::slice::from_ref(&sources),
        defines,
        &library,
    );
    library
}

/// A global allocator that forwards to the system allocator and counts the allocations made
/// on a thread while [`allocations_in`] runs there. Install it in a test binary of its own:
///
/// ```ignore
/// #[global_allocator]
/// static GLOBAL: test_support::CountingAllocator = test_support::CountingAllocator;
/// ```
pub struct CountingAllocator;

thread_local! {
    static ARMED: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
    static COUNT: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
}

fn note_allocation() {
    // `try_with`: the thread-locals may already be gone during thread teardown.
    let _ = ARMED.try_with(|armed| {
        if armed.get() {
            let _ = COUNT.try_with(|c| c.set(c.get() + 1));
        }
    });
}

// SAFETY: forwards every call unchanged to the system allocator; only counts.
unsafe impl std::alloc::GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: std::alloc::Layout) -> *mut u8 {
        note_allocation();
        // SAFETY: same contract as the caller's.
        unsafe { std::alloc::System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: std::alloc::Layout) -> *mut u8 {
        note_allocation();
        // SAFETY: same contract as the caller's.
        unsafe { std::alloc::System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: std::alloc::Layout, new_size: usize) -> *mut u8 {
        note_allocation();
        // SAFETY: same contract as the caller's.
        unsafe { std::alloc::System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: std::alloc::Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { std::alloc::System.dealloc(ptr, layout) }
    }
}

/// Allocations made by `f` on this thread (0 unless [`CountingAllocator`] is installed).
pub fn allocations_in(f: impl FnOnce()) -> u64 {
    let before = COUNT.with(std::cell::Cell::get);
    ARMED.with(|a| a.set(true));
    f();
    ARMED.with(|a| a.set(false));
    COUNT.with(std::cell::Cell::get) - before
}

/// Installs [`CountingAllocator`] as the test binary's global allocator, with a test that it
/// counts (so a test of "no allocation" cannot pass because nothing is counted).
#[macro_export]
macro_rules! install_counting_allocator {
    () => {
        #[global_allocator]
        static GLOBAL: $crate::CountingAllocator = $crate::CountingAllocator;

        /// The counter itself works (a test of the test).
        #[test]
        fn the_counter_counts() {
            let n = $crate::allocations_in(|| {
                std::hint::black_box(Vec::<u64>::with_capacity(16));
            });
            assert_eq!(n, 1);
        }
    };
}

/// Reproducible draws in [0, 1) without a dependency (xorshift64*), for tests that sample
/// states.
pub struct Draws(pub u64);

impl Draws {
    /// The next draw in [0, 1).
    #[allow(clippy::should_implement_trait)]
    pub fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A draw in [lo, hi).
    pub fn between(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }

    /// A draw in [−1, 1).
    pub fn sym(&mut self) -> f64 {
        self.between(-1.0, 1.0)
    }
}
