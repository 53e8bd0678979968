//! Random call sequences through each FMI 3.0 archive's raw fmi3 functions (`dist/fmi3/`):
//! every state the sequences reach, hostile arguments (unknown value references, wrong
//! `nValues`, null arrays, non-finite values, bad times, foreign or corrupted FMU states,
//! wrong tokens). Proves that the process survives, every call returns an FMI 3.0 status,
//! every fmi3Error is logged with its reason through the callback, no Float64 is read as
//! NaN/inf, and fmi3Reset followed by a legal run reproduces a fresh instance to the bit.
//!
//! Deterministic: `FUZZ_SEED` and the sequence index make each sequence; more with
//! `FUZZ_SEQUENCES=20000 cargo test --release --test fuzz_fmi3 -- --nocapture`.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;
mod fuzzer;

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::ffi::{c_char, c_void, CStr, CString};

use common::Which;
use fmi_import::fmi3::{fmi3Instance, Exchange3, Functions3};
use fmi_import::Fmu;
use fuzzer::{Source, SplitMix64};
use model_description::fmi3 as md3;
use test_support::TempDir;

use fmi_import::fmi3::fmi3Status;

const OK: fmi3Status = fmi3Status::OK;
const ERROR: fmi3Status = fmi3Status::Error;

/// The messages an instance logged.
#[derive(Default)]
struct Log {
    messages: RefCell<Vec<(fmi3Status, String)>>,
}

unsafe extern "C" fn log_sink(
    env: *mut c_void,
    status: fmi3Status,
    _category: *const c_char,
    message: *const c_char,
) {
    // SAFETY: `env` is the `Log` the fuzzer passed at instantiation; the message is a string.
    let (log, text) = unsafe { (&*(env as *const Log), CStr::from_ptr(message)) };
    log.messages
        .borrow_mut()
        .push((status, text.to_string_lossy().into_owned()));
}

/// An FMI 3.0 archive loaded, with its variables.
struct Model {
    which: Which,
    /// Keeps the library loaded: the raw tables are valid while it lives.
    _fmu: Fmu,
    f: Functions3,
    me: Exchange3,
    token: CString,
    md: md3::ModelDescription,
    _dir: TempDir,
}

impl Model {
    fn load(which: Which) -> Model {
        let dir = TempDir::new(&format!("fuzz3-{}", which.identifier()));
        let archive = test_support::dist_fmu(&format!("fmi3/{}.fmu", which.identifier()));
        let fmu = Fmu::open(&archive, dir.path()).unwrap();
        let xml = std::fs::read_to_string(dir.path().join("modelDescription.xml")).unwrap();
        let md = md3::read::from_xml(&xml).unwrap();
        let (f, me) = fmu.raw3().unwrap();
        Model {
            which,
            f: *f,
            me: *me.unwrap(),
            token: CString::new(md.instantiation_token.clone()).unwrap(),
            _fmu: fmu,
            md,
            _dir: dir,
        }
    }

    /// Value references of the variables of element type `ty`, with their sizes.
    fn of(&self, ty: &str) -> Vec<(u32, usize)> {
        self.md
            .model_variables
            .iter()
            .filter(|v| v.kind.type_name() == ty)
            .map(|v| (v.value_reference, v.size() as usize))
            .collect()
    }

    fn states(&self) -> usize {
        self.md.number_of_continuous_states() as usize
    }

    fn indicators(&self) -> usize {
        self.md.number_of_event_indicators() as usize
    }
}

fn pick<T: Copy>(src: &mut impl Source, items: &[T]) -> T {
    items[(src.next_u64() % items.len() as u64) as usize]
}

fn coin(src: &mut impl Source, one_in: u64) -> bool {
    src.next_u64().is_multiple_of(one_in)
}

/// A Float64 that is sometimes hostile.
fn real(src: &mut impl Source) -> f64 {
    match src.next_u64() % 12 {
        0 => f64::NAN,
        1 => f64::INFINITY,
        2 => -1e300,
        3 => 0.0,
        _ => (src.next_u64() % 2001) as f64 * 1e-3 - 1.0,
    }
}

/// Value references for a call on `vars`: valid ones, sometimes an unknown one; and the
/// number of values they hold (sometimes off by one).
fn references(src: &mut impl Source, vars: &[(u32, usize)]) -> (Vec<u32>, usize) {
    let mut vrs = Vec::new();
    let mut n = 0;
    for _ in 0..1 + src.next_u64() % 3 {
        if vars.is_empty() || coin(src, 10) {
            vrs.push(src.next_u64() as u32 % 5000);
            n += 1;
        } else {
            let (vr, size) = pick(src, vars);
            vrs.push(vr);
            n += size;
        }
    }
    if coin(src, 8) {
        n = if n > 0 && coin(src, 2) { n - 1 } else { n + 1 };
    }
    (vrs, n)
}

#[derive(Default, Debug)]
struct Stats {
    sequences: u64,
    calls: u64,
    by_status: [u64; 5],
    by_function: BTreeMap<&'static str, u64>,
    refused_instantiations: u64,
    reset_checks: u64,
    states_deserialized: u64,
}

struct Sequence<'a, S: Source> {
    m: &'a Model,
    src: S,
    c: fmi3Instance,
    log: Box<Log>,
    me: bool,
    time: f64,
    fmu_states: Vec<*mut c_void>,
    blob: Vec<u8>,
    stats: &'a mut Stats,
    label: String,
}

impl<S: Source> Sequence<'_, S> {
    /// Records a call's status and checks the standard's rules on it.
    fn check(&mut self, function: &'static str, status: fmi3Status, logged_before: usize) {
        self.stats.calls += 1;
        *self.stats.by_function.entry(function).or_default() += 1;
        assert!(
            (0..=4).contains(&status.0),
            "{}: {function} returned {status:?}",
            self.label
        );
        self.stats.by_status[status.0 as usize] += 1;
        if status == ERROR {
            let messages = self.log.messages.borrow();
            assert!(
                messages[logged_before..]
                    .iter()
                    .any(|(s, m)| *s == ERROR && m.contains(function)),
                "{}: {function} returned fmi3Error without naming itself in a logged reason: {:?}",
                self.label,
                &messages[logged_before..]
            );
        }
    }

    fn call(&mut self) {
        let (f, x, c) = (self.m.f, self.m.me, self.c);
        let before = self.log.messages.borrow().len();
        let floats = self.m.of("Float64");
        let op = self.src.next_u64() % 22;
        // SAFETY (every call below): a live instance of this library; arrays as long as the
        // lengths passed, or deliberately null with a length (the FMU must refuse those).
        let (name, status) = unsafe {
            match op {
                0 => {
                    let tol = real(&mut self.src);
                    let start = if coin(&mut self.src, 6) {
                        real(&mut self.src)
                    } else {
                        0.0
                    };
                    let stop = real(&mut self.src);
                    self.time = start;
                    let td = u8::from(coin(&mut self.src, 2));
                    let sd = u8::from(coin(&mut self.src, 3));
                    (
                        "fmi3EnterInitializationMode",
                        (f.fmi3EnterInitializationMode)(c, td, tol, start, sd, stop),
                    )
                }
                1 => (
                    "fmi3ExitInitializationMode",
                    (f.fmi3ExitInitializationMode)(c),
                ),
                2 | 3 => {
                    let (vrs, n) = references(&mut self.src, &floats);
                    let mut values = vec![0.0; n];
                    let null = coin(&mut self.src, 20) && n > 0;
                    let out = if null {
                        std::ptr::null_mut()
                    } else {
                        values.as_mut_ptr()
                    };
                    let s = (f.fmi3GetFloat64)(c, vrs.as_ptr(), vrs.len(), out, n);
                    if s == OK {
                        assert!(
                            values.iter().all(|v| v.is_finite()),
                            "{}: fmi3GetFloat64 gave {values:?}",
                            self.label
                        );
                    }
                    ("fmi3GetFloat64", s)
                }
                4 | 5 => {
                    let (vrs, n) = references(&mut self.src, &floats);
                    let values: Vec<f64> = (0..n).map(|_| real(&mut self.src)).collect();
                    (
                        "fmi3SetFloat64",
                        (f.fmi3SetFloat64)(c, vrs.as_ptr(), vrs.len(), values.as_ptr(), n),
                    )
                }
                6 => {
                    let (vrs, n) = references(&mut self.src, &self.m.of("Int32"));
                    let mut v = vec![0i32; n];
                    (
                        "fmi3GetInt32",
                        (f.fmi3GetInt32)(c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr(), n),
                    )
                }
                7 => {
                    let (vrs, n) = references(&mut self.src, &self.m.of("Enumeration"));
                    let v: Vec<i64> = (0..n)
                        .map(|_| (self.src.next_u64() % 6) as i64 - 1)
                        .collect();
                    (
                        "fmi3SetInt64",
                        (f.fmi3SetInt64)(c, vrs.as_ptr(), vrs.len(), v.as_ptr(), n),
                    )
                }
                8 => {
                    let (vrs, n) = references(&mut self.src, &self.m.of("Boolean"));
                    let mut v = vec![0u8; n];
                    (
                        "fmi3GetBoolean",
                        (f.fmi3GetBoolean)(c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr(), n),
                    )
                }
                9 => {
                    let (vrs, n) = references(&mut self.src, &self.m.of("String"));
                    let mut v = vec![std::ptr::null(); n];
                    (
                        "fmi3GetString",
                        (f.fmi3GetString)(c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr(), n),
                    )
                }
                10 => {
                    let (vrs, n) = references(&mut self.src, &floats);
                    let mut v = vec![0.0f32; n];
                    (
                        "fmi3GetFloat32",
                        (f.fmi3GetFloat32)(c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr(), n),
                    )
                }
                11 | 12 => {
                    let t = if coin(&mut self.src, 8) {
                        real(&mut self.src)
                    } else {
                        self.time
                    };
                    let h = if coin(&mut self.src, 8) {
                        real(&mut self.src)
                    } else {
                        1e-3 * (1 + self.src.next_u64() % 20) as f64
                    };
                    let (mut e, mut term, mut early, mut last) = (9u8, 9u8, 9u8, f64::NAN);
                    let s = (f.fmi3DoStep)(c, t, h, 1, &mut e, &mut term, &mut early, &mut last);
                    if s == OK {
                        self.time = t + h;
                        assert!(
                            e == 0 && early == 0 && last == t + h,
                            "{}: doStep outputs {e} {early} {last}",
                            self.label
                        );
                    }
                    ("fmi3DoStep", s)
                }
                13 => ("fmi3Terminate", (f.fmi3Terminate)(c)),
                14 => {
                    self.time = 0.0;
                    ("fmi3Reset", (f.fmi3Reset)(c))
                }
                15 => {
                    let mut s: *mut c_void = std::ptr::null_mut();
                    let st = (f.fmi3GetFMUState)(c, &mut s);
                    if st == OK {
                        self.fmu_states.push(s);
                        let mut size = 0usize;
                        if (f.fmi3SerializedFMUStateSize)(c, s, &mut size) == OK {
                            self.blob = vec![0; size];
                            (f.fmi3SerializeFMUState)(c, s, self.blob.as_mut_ptr(), size);
                        }
                    }
                    ("fmi3GetFMUState", st)
                }
                16 => match self.fmu_states.last() {
                    Some(s) if !coin(&mut self.src, 5) => {
                        self.time = f64::NAN; // unknown after a restore: steps use random times
                        ("fmi3SetFMUState", (f.fmi3SetFMUState)(c, *s))
                    }
                    _ => (
                        "fmi3SetFMUState",
                        (f.fmi3SetFMUState)(c, 0x1234 as *mut c_void),
                    ),
                },
                17 => {
                    let mut bytes = self.blob.clone();
                    if !bytes.is_empty() && coin(&mut self.src, 2) {
                        let i = (self.src.next_u64() % bytes.len() as u64) as usize;
                        bytes[i] ^= 1 << (self.src.next_u64() % 8);
                    }
                    let mut s: *mut c_void = std::ptr::null_mut();
                    let st = (f.fmi3DeserializeFMUState)(c, bytes.as_ptr(), bytes.len(), &mut s);
                    if st == OK {
                        self.stats.states_deserialized += 1;
                        self.fmu_states.push(s);
                    }
                    ("fmi3DeserializeFMUState", st)
                }
                18 => {
                    let (u, nu) = references(&mut self.src, &floats);
                    let (k, nk) = references(&mut self.src, &floats);
                    let seed: Vec<f64> = (0..nk).map(|_| real(&mut self.src)).collect();
                    let mut out = vec![0.0; nu];
                    (
                        "fmi3GetDirectionalDerivative",
                        (f.fmi3GetDirectionalDerivative)(
                            c,
                            u.as_ptr(),
                            u.len(),
                            k.as_ptr(),
                            k.len(),
                            seed.as_ptr(),
                            nk,
                            out.as_mut_ptr(),
                            nu,
                        ),
                    )
                }
                19 => {
                    let n = if coin(&mut self.src, 6) {
                        self.src.next_u64() as usize % 60
                    } else {
                        self.m.states()
                    };
                    let xs: Vec<f64> = (0..n)
                        .map(|_| {
                            if coin(&mut self.src, 10) {
                                real(&mut self.src)
                            } else {
                                1e5
                            }
                        })
                        .collect();
                    (
                        "fmi3SetContinuousStates",
                        (x.fmi3SetContinuousStates)(c, xs.as_ptr(), n),
                    )
                }
                20 => {
                    let n = if coin(&mut self.src, 6) {
                        self.src.next_u64() as usize % 60
                    } else {
                        self.m.states()
                    };
                    let mut dx = vec![0.0; n];
                    let s = (x.fmi3GetContinuousStateDerivatives)(c, dx.as_mut_ptr(), n);
                    ("fmi3GetContinuousStateDerivatives", s)
                }
                _ => match self.src.next_u64() % 6 {
                    0 => (
                        "fmi3EnterContinuousTimeMode",
                        (x.fmi3EnterContinuousTimeMode)(c),
                    ),
                    1 => ("fmi3EnterEventMode", (f.fmi3EnterEventMode)(c)),
                    2 => {
                        let (mut a, mut b, mut d, mut e, mut g, mut t) = (0, 0, 0, 0, 0, 0.0);
                        (
                            "fmi3UpdateDiscreteStates",
                            (f.fmi3UpdateDiscreteStates)(
                                c, &mut a, &mut b, &mut d, &mut e, &mut g, &mut t,
                            ),
                        )
                    }
                    3 => ("fmi3SetTime", (x.fmi3SetTime)(c, real(&mut self.src))),
                    4 => {
                        let n = self.m.indicators();
                        let mut z = vec![0.0; n];
                        (
                            "fmi3GetEventIndicators",
                            (x.fmi3GetEventIndicators)(c, z.as_mut_ptr(), n),
                        )
                    }
                    _ => {
                        let (mut e, mut t) = (0u8, 0u8);
                        (
                            "fmi3CompletedIntegratorStep",
                            (x.fmi3CompletedIntegratorStep)(c, 1, &mut e, &mut t),
                        )
                    }
                },
            }
        };
        self.check(name, status, before);
    }
}

/// The Float64 outputs after a legal run (initialization, five 2 ms steps or, in Model
/// Exchange, the event update and the derivatives at the initial state).
///
/// # Safety
///
/// `c` is a live instance of `m` in the state after instantiation or reset.
unsafe fn legal_run(m: &Model, c: fmi3Instance, me: bool) -> Vec<f64> {
    let (f, x) = (m.f, m.me);
    let outputs: Vec<(u32, usize)> = m
        .md
        .model_variables
        .iter()
        .filter(|v| {
            v.causality == model_description::Causality::Output && v.kind.type_name() == "Float64"
        })
        .map(|v| (v.value_reference, v.size() as usize))
        .collect();
    let vrs: Vec<u32> = outputs.iter().map(|o| o.0).collect();
    let n: usize = outputs.iter().map(|o| o.1).sum();
    let mut y = vec![0.0; n];
    // SAFETY: by the caller's contract.
    unsafe {
        assert_eq!((f.fmi3EnterInitializationMode)(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!((f.fmi3ExitInitializationMode)(c), OK);
        if me {
            let (mut a, mut b, mut d, mut e, mut g, mut t) = (0, 0, 0, 0, 0, 0.0);
            assert_eq!(
                (f.fmi3UpdateDiscreteStates)(c, &mut a, &mut b, &mut d, &mut e, &mut g, &mut t),
                OK
            );
            assert_eq!((x.fmi3EnterContinuousTimeMode)(c), OK);
            let mut dx = vec![0.0; m.states()];
            assert_eq!(
                (x.fmi3GetContinuousStateDerivatives)(c, dx.as_mut_ptr(), dx.len()),
                OK
            );
            y.extend(dx);
        } else {
            for k in 0..5 {
                let (mut e, mut t, mut r, mut l) = (0, 0, 0, 0.0);
                assert_eq!(
                    (f.fmi3DoStep)(
                        c,
                        f64::from(k) * 2e-3,
                        2e-3,
                        1,
                        &mut e,
                        &mut t,
                        &mut r,
                        &mut l
                    ),
                    OK
                );
            }
        }
        assert_eq!(
            (f.fmi3GetFloat64)(c, vrs.as_ptr(), vrs.len(), y.as_mut_ptr(), n),
            OK
        );
    }
    y
}

/// A fresh instance (its log at `log`), or null.
///
/// # Safety
///
/// `log` outlives the instance.
unsafe fn instantiate(m: &Model, me: bool, token: &CStr, name: &CStr, log: &Log) -> fmi3Instance {
    let env = log as *const Log as *mut c_void;
    let res = c"/nonexistent/";
    // SAFETY: FMI 3.0 calls with valid strings.
    unsafe {
        if me {
            (m.me.fmi3InstantiateModelExchange)(
                name.as_ptr(),
                token.as_ptr(),
                res.as_ptr(),
                0,
                1,
                env,
                Some(log_sink),
            )
        } else {
            (m.f.fmi3InstantiateCoSimulation)(
                name.as_ptr(),
                token.as_ptr(),
                res.as_ptr(),
                0,
                1,
                0,
                0,
                std::ptr::null(),
                0,
                env,
                Some(log_sink),
                std::ptr::null(),
            )
        }
    }
}

fn fuzz(which: Which, sequences: u64) -> Stats {
    let seed = std::env::var("FUZZ_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(0x5eed3u64);
    let sequences = std::env::var("FUZZ_SEQUENCES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(sequences);
    let m = Model::load(which);
    let mut stats = Stats::default();
    let name = c"fuzz3";
    for k in 0..sequences {
        let mut src = SplitMix64(seed ^ k.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ which as u64);
        let me = coin(&mut src, 2);
        let log = Box::<Log>::default();
        let label = format!("{which:?} FUZZ_SEED={seed} sequence {k}");
        // Now and then a wrong token or an empty name: refused (NULL) with a logged reason.
        if coin(&mut src, 15) {
            let bad = CString::new("{not-this-build}").unwrap();
            let empty = c"";
            let wrong_name = coin(&mut src, 2);
            // SAFETY: valid strings, `log` outlives the call.
            let c = unsafe {
                instantiate(
                    &m,
                    me,
                    if wrong_name { &m.token } else { &bad },
                    if wrong_name { empty } else { name },
                    &log,
                )
            };
            assert!(c.is_null(), "{label}: a bad instantiation was accepted");
            assert!(
                log.messages.borrow().iter().any(|(s, _)| *s == ERROR),
                "{label}: refused without a reason"
            );
            stats.refused_instantiations += 1;
            continue;
        }
        // SAFETY: valid strings, `log` outlives the instance.
        let c = unsafe { instantiate(&m, me, &m.token, name, &log) };
        assert!(
            !c.is_null(),
            "{label}: instantiation failed: {:?}",
            log.messages.borrow()
        );
        let mut seq = Sequence {
            m: &m,
            src,
            c,
            log,
            me,
            time: 0.0,
            fmu_states: Vec::new(),
            blob: Vec::new(),
            stats: &mut stats,
            label,
        };
        for _ in 0..40 {
            seq.call();
        }
        // fmi3Reset, then a legal run: the same outputs as a fresh instance's.
        // SAFETY: live instances; the logs outlive them.
        unsafe {
            assert_eq!((m.f.fmi3Reset)(c), OK, "{}: fmi3Reset", seq.label);
            let after_reset = legal_run(&m, c, seq.me);
            let fresh_log = Log::default();
            let fresh = instantiate(&m, seq.me, &m.token, name, &fresh_log);
            let want = legal_run(&m, fresh, seq.me);
            (m.f.fmi3FreeInstance)(fresh);
            assert!(
                after_reset
                    .iter()
                    .zip(&want)
                    .all(|(a, b)| a.to_bits() == b.to_bits()),
                "{}: after fmi3Reset the legal run differs from a fresh instance's",
                seq.label
            );
            seq.stats.reset_checks += 1;
            for s in seq.fmu_states.iter_mut().rev().take(1) {
                assert_eq!((m.f.fmi3FreeFMUState)(c, s), OK);
            }
            (m.f.fmi3FreeInstance)(c);
        }
        stats.sequences += 1;
    }
    println!(
        "{:?} (FMI 3.0): {} sequences, {} calls; statuses OK/Warning/Discard/Error/Fatal {:?}; {} refused instantiations; {} reset checks; {} states deserialized",
        m.which, stats.sequences, stats.calls, stats.by_status, stats.refused_instantiations, stats.reset_checks, stats.states_deserialized
    );
    stats
}

fn assert_coverage(s: &Stats) {
    // Every function the sequences pick from (the unsupported ones refuse in one line each
    // and are covered by test_fmi3.py).
    assert!(
        s.by_function.len() == 24,
        "functions called: {:?}",
        s.by_function.keys()
    );
    assert!(
        s.by_status[0] > 0 && s.by_status[3] > 0,
        "{:?}",
        s.by_status
    );
    assert!(
        s.refused_instantiations > 0 && s.reset_checks > 0 && s.states_deserialized > 0,
        "{s:?}"
    );
}

/// Sequences per FMU in the test run.
const SEQUENCES: u64 = 300;

#[test]
fn every_fmi3_archive_survives_random_call_sequences() {
    for which in Which::ALL {
        let s = fuzz(which, SEQUENCES);
        assert_coverage(&s);
    }
}
