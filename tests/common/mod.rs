//! Helpers shared by the whole-FMU tests: the packaged FMUs in `dist/`, a fresh unpack folder
//! per use, the standard call sequence, value access and log assertions.
#![allow(
    dead_code,
    unused_imports,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic
)]

use std::path::{Path, PathBuf};

pub use fmi_import::{ffi, Fmu, Instance, LogRecord, Status, StatusKind};
use model_description::{Causality, VariableKind};

/// One of the four FMUs of this project: the 1-dof servo's plant and controller, and the
/// 6-dof Stewart platform's.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Which {
    Plant,
    Controller,
    StewartPlant,
    StewartController,
}

impl Which {
    /// The two 1-dof FMUs (for tests of their physics).
    pub const BOTH: [Which; 2] = [Which::Plant, Which::Controller];
    /// The two Stewart platform FMUs.
    pub const STEWART: [Which; 2] = [Which::StewartPlant, Which::StewartController];
    /// Every FMU (for the generic FMI tests).
    pub const ALL: [Which; 4] = [
        Which::Plant,
        Which::Controller,
        Which::StewartPlant,
        Which::StewartController,
    ];

    /// The model identifier (= archive and library name).
    pub fn identifier(self) -> &'static str {
        match self {
            Which::Plant => "HydraulicServo",
            Which::Controller => "JointSpaceController",
            Which::StewartPlant => "StewartPlatform",
            Which::StewartController => "StewartController",
        }
    }

    /// The variant whose `Debug` name is `name` (for child processes).
    pub fn from_name(name: &str) -> Which {
        Which::ALL
            .into_iter()
            .find(|w| format!("{w:?}") == name)
            .unwrap_or_else(|| panic!("no FMU {name:?}"))
    }

    /// The other FMU of the same pair (plant <-> controller).
    pub fn other(self) -> Which {
        match self {
            Which::Plant => Which::Controller,
            Which::Controller => Which::Plant,
            Which::StewartPlant => Which::StewartController,
            Which::StewartController => Which::StewartPlant,
        }
    }

    /// A plant (an integrator inside fmi2DoStep, `canInterpolateInputs`), not a controller.
    pub fn is_plant(self) -> bool {
        matches!(self, Which::Plant | Which::StewartPlant)
    }

    /// One of the 6-dof Stewart platform FMUs.
    pub fn is_stewart(self) -> bool {
        matches!(self, Which::StewartPlant | Which::StewartController)
    }

    /// A Real input that is settable in every state that allows fmi2SetReal.
    pub fn input(self) -> &'static str {
        match self {
            Which::Plant => "i_v",
            Which::Controller => "x_p",
            Which::StewartPlant => "i_v[1]",
            Which::StewartController => "x_p[1]",
        }
    }

    /// A good value of [`Which::input`], different from its start value.
    pub fn input_value(self) -> f64 {
        match self {
            Which::Plant | Which::StewartPlant => 1e-3,
            Which::Controller => 0.095,
            Which::StewartController => 0.145,
        }
    }

    /// A Real output.
    pub fn output(self) -> &'static str {
        match self {
            Which::Plant => "x_p",
            Which::Controller => "i_v",
            Which::StewartPlant => "x_p[1]",
            Which::StewartController => "i_v[1]",
        }
    }

    /// A Boolean output.
    pub fn boolean(self) -> &'static str {
        if self.is_plant() {
            "cavitating"
        } else {
            "saturated"
        }
    }

    /// A parameter with a physical effect, and a value for it that differs from its default
    /// (`k` = 0, 1, ... gives different values).
    pub fn parameter(self, k: usize) -> (&'static str, f64) {
        let k = k as f64;
        match self {
            Which::Plant => ("m_load", 20.0 + 1.5 * k),
            Which::Controller | Which::StewartController => ("omega", 10.0 + 0.7 * k),
            Which::StewartPlant => ("m_pl", 200.0 + 2.5 * k),
        }
    }

    /// `dist/<identifier>.fmu`; panics with the build instruction when it is missing.
    pub fn archive(self) -> PathBuf {
        test_support::dist_fmu(&format!("{}.fmu", self.identifier()))
    }
}

/// The `dist/` folder of the workspace.
pub fn dist_dir() -> PathBuf {
    test_support::repo().join("dist")
}

pub use test_support::TempDir;

/// An FMU unpacked into its own folder (so its library is a separate copy in this process).
/// `fmu` is declared first, so it is dropped before the folder is removed.
pub struct Loaded {
    pub fmu: Fmu,
    pub which: Which,
    pub dir: TempDir,
}

impl std::ops::Deref for Loaded {
    type Target = Fmu;
    fn deref(&self) -> &Fmu {
        &self.fmu
    }
}

/// Unpacks and loads `which` from `dist/` into a fresh folder.
pub fn open(which: Which, label: &str) -> Loaded {
    let archive = which.archive();
    let dir = TempDir::new(&format!("{}-{label}", which.identifier()));
    let fmu = Fmu::open(&archive, dir.path())
        .unwrap_or_else(|e| panic!("cannot open {}: {e}", archive.display()));
    Loaded { fmu, which, dir }
}

/// The value reference of `name` (panics with the name if there is none).
pub fn vr(fmu: &Fmu, name: &str) -> u32 {
    fmu.value_reference(name)
        .unwrap_or_else(|e| panic!("{e}"))
        .0
}

/// Value references of every Real output, in model description order.
pub fn real_outputs(fmu: &Fmu) -> Vec<u32> {
    fmu.model_description()
        .model_variables
        .iter()
        .filter(|v| v.causality == Causality::Output && matches!(v.kind, VariableKind::Real { .. }))
        .map(|v| v.value_reference)
        .collect()
}

/// `fmi2SetupExperiment(no tolerance, start 0, no stop)`, enter and exit initialization mode.
pub fn start(inst: &Instance) {
    start_with(inst, None);
}

/// As [`start`], with a stop time.
pub fn start_with(inst: &Instance, stop: Option<f64>) {
    assert_eq!(
        inst.setup_experiment(None, 0.0, stop),
        Status::Ok,
        "{:?}",
        inst.log()
    );
    assert_eq!(
        inst.enter_initialization_mode(),
        Status::Ok,
        "{:?}",
        inst.log()
    );
    assert_eq!(
        inst.exit_initialization_mode(),
        Status::Ok,
        "{:?}",
        inst.log()
    );
}

/// A new instance (logging on) in state stepComplete at t = 0.
pub fn initialized(fmu: &Fmu, name: &str) -> Instance {
    let inst = fmu
        .instantiate(name, false, true)
        .unwrap_or_else(|e| panic!("{e}"));
    start(&inst);
    inst
}

/// One Real.
pub fn get(inst: &Instance, vr: u32) -> f64 {
    let mut v = [f64::NAN];
    let s = inst.get_real(&[vr], &mut v).unwrap();
    assert_eq!(s, Status::Ok, "fmi2GetReal({vr}): {:?}", inst.log());
    v[0]
}

/// Several Reals.
pub fn get_all(inst: &Instance, vrs: &[u32]) -> Vec<f64> {
    let mut v = vec![f64::NAN; vrs.len()];
    let s = inst.get_real(vrs, &mut v).unwrap();
    assert_eq!(s, Status::Ok, "fmi2GetReal: {:?}", inst.log());
    v
}

/// Sets one Real and returns the status.
pub fn set(inst: &Instance, vr: u32, value: f64) -> Status {
    inst.set_real(&[vr], &[value]).unwrap()
}

/// Sets one Real that must be accepted.
pub fn set_ok(inst: &Instance, vr: u32, value: f64) {
    assert_eq!(
        set(inst, vr, value),
        Status::Ok,
        "fmi2SetReal({vr}, {value}): {:?}",
        inst.log()
    );
}

/// `n` steps of `h` from `t`, each returning OK; returns the final time.
pub fn steps(inst: &Instance, t: f64, h: f64, n: usize) -> f64 {
    let mut t = t;
    for _ in 0..n {
        let s = inst.do_step(t, h, true);
        assert_eq!(s, Status::Ok, "fmi2DoStep({t}, {h}): {:?}", inst.log());
        t += h;
    }
    t
}

/// The bit patterns of `values` (for bit-for-bit comparisons that also see -0.0 and NaNs).
pub fn bits(values: &[f64]) -> Vec<u64> {
    values.iter().map(|v| v.to_bits()).collect()
}

/// Asserts `status` is `fmi2Error` and that the log (which is emptied) holds an error record
/// naming `function` whose message contains every one of `needles`.
pub fn expect_error(inst: &Instance, status: Status, function: &str, needles: &[&str]) {
    let log = inst.take_log();
    assert_eq!(
        status,
        Status::Error,
        "{function} must return fmi2Error; log: {log:#?}"
    );
    expect_logged(&log, Status::Error, function, needles);
}

/// Asserts `log` holds a record of `status` whose message names `function` and contains
/// every one of `needles`.
pub fn expect_logged(log: &[LogRecord], status: Status, function: &str, needles: &[&str]) {
    let found = log.iter().any(|r| {
        r.status == status
            && r.message.contains(function)
            && needles.iter().all(|n| r.message.contains(n))
    });
    assert!(
        found,
        "expected a {status:?} record naming {function} and containing {needles:?}; log: {log:#?}"
    );
}

/// Asserts the instance is in the error state: fmi2DoStep, fmi2SetReal, fmi2Terminate and
/// fmi2EnterInitializationMode are illegal, fmi2GetReal (a finite value) and fmi2GetFMUstate
/// still work (FMI 2.0 §4.2.4). Leaves the instance in the error state with an empty log.
pub fn assert_error_state(inst: &Instance, input: u32, output: u32) {
    let illegal = |status: Status, function: &str| {
        expect_error(inst, status, function, &["illegal call sequence", "error"]);
    };
    illegal(inst.do_step(0.0, 1e-3, true), "fmi2DoStep");
    illegal(set(inst, input, 0.0), "fmi2SetReal");
    illegal(inst.terminate(), "fmi2Terminate");
    illegal(
        inst.enter_initialization_mode(),
        "fmi2EnterInitializationMode",
    );
    let mut v = [f64::NAN];
    assert_eq!(
        inst.get_real(&[output], &mut v).unwrap(),
        Status::Ok,
        "{:?}",
        inst.log()
    );
    assert!(
        v[0].is_finite(),
        "fmi2GetReal in the error state gave {}",
        v[0]
    );
    let state = inst
        .get_fmu_state()
        .unwrap_or_else(|e| panic!("fmi2GetFMUstate in error: {e}"));
    drop(state);
    assert!(inst.take_log().iter().all(|r| r.status != Status::Error));
}

/// fmi2Reset (must be OK) and the standard sequence up to stepComplete at t = 0.
pub fn reset_and_start(inst: &Instance) {
    assert_eq!(inst.reset(), Status::Ok, "{:?}", inst.log());
    start(inst);
    inst.take_log();
}

/// FNV-1a 64 (offset basis 0xcbf29ce484222325, prime 0x100000001b3): the checksum the
/// serialized states end with, written here from its definition.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Replaces the trailing 8-byte little-endian checksum of a serialized state by the right one
/// for its (modified) body.
pub fn reseal(bytes: &mut [u8]) {
    let n = bytes.len() - 8;
    let sum = fnv1a64(&bytes[..n]);
    bytes[n..].copy_from_slice(&sum.to_le_bytes());
}

/// A smooth input signal: (input name, value at time t).
pub type Signal = (&'static str, fn(f64) -> f64);

/// A [`Signal`] with its input resolved to a value reference.
pub type VrSignal = (u32, fn(f64) -> f64);

/// The Stewart platform's hold current at home (stewart.md: i_hold = -0.02798 mA).
pub const STEWART_I_HOLD: f64 = -2.797_893_8e-5;

/// Smooth input signals within the declared ranges. The Stewart platform's legs get the hold
/// current plus sines of different phases (the platform moves by a few mm within 0.6 s); the
/// Stewart controller's measured legs move by ±2 mm about mid-stroke (home).
pub fn signals(which: Which) -> Vec<Signal> {
    match which {
        Which::Plant => vec![("i_v", |t| 1e-3 * (0.6 + (12.0 * t).sin()))],
        Which::Controller => vec![
            ("x_p", |t| 0.1 + 0.02 * t),
            ("v_p", |t| 0.02 + 1e-3 * (30.0 * t).sin()),
        ],
        Which::StewartPlant => vec![
            ("i_v[1]", |t| STEWART_I_HOLD + 0.4e-3 * (12.0 * t).sin()),
            ("i_v[2]", |t| {
                STEWART_I_HOLD + 0.3e-3 * (15.0 * t + 1.0).sin()
            }),
            ("i_v[3]", |t| STEWART_I_HOLD - 0.4e-3 * (10.0 * t).sin()),
            ("i_v[4]", |t| {
                STEWART_I_HOLD + 0.2e-3 * (20.0 * t + 2.0).sin()
            }),
            ("i_v[5]", |t| {
                STEWART_I_HOLD + 0.3e-3 * (9.0 * t + 0.5).sin()
            }),
            ("i_v[6]", |t| {
                STEWART_I_HOLD - 0.2e-3 * (14.0 * t + 3.0).sin()
            }),
        ],
        Which::StewartController => vec![
            ("x_p[1]", |t| 0.15 + 0.002 * (10.0 * t).sin()),
            ("x_p[2]", |t| 0.15 - 0.002 * (8.0 * t).sin()),
            ("x_p[3]", |t| 0.149 + 0.01 * t),
            ("x_p[4]", |t| 0.151 - 0.01 * t),
            ("x_p[5]", |t| 0.15 + 0.001 * (12.0 * t + 1.0).sin()),
            ("x_p[6]", |_| 0.15),
            ("v_p[1]", |t| 0.02 * (10.0 * t).cos()),
            ("v_p[2]", |t| -0.016 * (8.0 * t).cos()),
            ("v_p[3]", |_| 0.01),
            ("v_p[4]", |_| -0.01),
            ("v_p[5]", |t| 0.012 * (12.0 * t + 1.0).cos()),
            ("v_p[6]", |t| 1e-3 * (30.0 * t).sin()),
        ],
    }
}

/// `n` times: sets the [`signals`] for time `t`, steps over `h` and appends the bits of every
/// Real output. Returns the final time and the bits.
pub fn run_signals(
    which: Which,
    fmu: &Fmu,
    inst: &Instance,
    t: f64,
    h: f64,
    n: usize,
) -> (f64, Vec<u64>) {
    let inputs: Vec<VrSignal> = signals(which)
        .into_iter()
        .map(|(name, f)| (vr(fmu, name), f))
        .collect();
    let outputs = real_outputs(fmu);
    let mut t = t;
    let mut out = Vec::with_capacity(n * outputs.len());
    for _ in 0..n {
        let (vrs, values): (Vec<u32>, Vec<f64>) = inputs.iter().map(|(vr, f)| (*vr, f(t))).unzip();
        assert_eq!(
            inst.set_real(&vrs, &values).unwrap(),
            Status::Ok,
            "{:?}",
            inst.log()
        );
        t = steps(inst, t, h, 1);
        out.extend(bits(&get_all(inst, &outputs)));
    }
    (t, out)
}

/// Runs test `test` of this test binary in a child process with `env` set and returns its
/// stdout; panics with its output unless it succeeds.
pub fn run_child(test: &str, env: &[(&str, String)]) -> String {
    let exe = std::env::current_exe().unwrap();
    let out = std::process::Command::new(exe)
        .args([test, "--exact", "--nocapture", "--test-threads=1"])
        .envs(env.iter().map(|(k, v)| (*k, v.as_str())))
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "child {test} {env:?} failed: {}\n{stdout}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}
