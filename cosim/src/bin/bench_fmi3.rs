//! The FMI 3.0 face against the FMI 2.0 face of the same binary (figures; asserts nothing
//! about time): the plant's and the platform's co-simulation cycle (set the currents,
//! `DoStep` 1 ms, get the outputs) and Model Exchange evaluation (set the states, get the
//! derivatives), called through each version's C functions of the archives in `dist/` and
//! `dist/fmi3/`, interleaved (each pass alternating which version goes first), the best of
//! `-n` passes. The two faces' results are compared
//! to the bit on the way.
//!
//! `cargo run --release -p cosim --bin bench_fmi3 -- [-n PASSES]`

use std::ffi::CString;
use std::path::Path;
use std::time::Instant;

use fmi_import::ffi::fmi2Component;
use fmi_import::fmi3::{fmi3Instance, Exchange3, Functions3};
use fmi_import::{Callbacks, Fmu};

#[path = "common/raw2.rs"]
mod raw2;

fn main() -> std::process::ExitCode {
    match bench() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("bench_fmi3: {message}");
            std::process::ExitCode::from(1)
        }
    }
}

/// One model loaded in both versions (the FMI 3.0 archive's library is the same binary).
struct Faces {
    fmu2: Fmu,
    fmu3: Fmu,
    _dirs: [cosim::TempDir; 2],
}

impl Faces {
    fn load(root: &Path, name: &str) -> Result<Faces, String> {
        let dirs = [
            cosim::TempDir::new("bench2").map_err(|e| e.to_string())?,
            cosim::TempDir::new("bench3").map_err(|e| e.to_string())?,
        ];
        let fmu2 = Fmu::open(&root.join(format!("dist/{name}.fmu")), dirs[0].path())
            .map_err(|e| e.to_string())?;
        let fmu3 = Fmu::open(&root.join(format!("dist/fmi3/{name}.fmu")), dirs[1].path())
            .map_err(|e| e.to_string())?;
        Ok(Faces {
            fmu2,
            fmu3,
            _dirs: dirs,
        })
    }

    fn vr2(&self, name: &str) -> Result<u32, String> {
        self.fmu2
            .value_reference(name)
            .map(|(vr, _)| vr)
            .map_err(|e| e.to_string())
    }

    fn f3(&self) -> Result<(Functions3, Exchange3), String> {
        match self.fmu3.raw3() {
            Some((f, Some(me))) => Ok((*f, *me)),
            _ => Err("not an FMI 3.0 FMU with Model Exchange".into()),
        }
    }
}

/// An initialised instance of either version, in step mode (CS) or continuous-time mode (ME)
/// (an FMI 2.0 one keeps its callbacks alive).
#[allow(dead_code)]
enum Inst {
    V2(
        fmi_import::ffi::Functions,
        fmi_import::ffi::ExchangeFunctions,
        fmi2Component,
        Box<Callbacks>,
    ),
    V3(Functions3, Exchange3, fmi3Instance),
}

use raw2::ok;

impl Inst {
    fn new(faces: &Faces, v3: bool, me: bool) -> Result<Inst, String> {
        let name = CString::new("bench").map_err(|e| e.to_string())?;
        if v3 {
            let (f, x) = faces.f3()?;
            let token = CString::new(faces.fmu3.model_description().guid.clone())
                .map_err(|e| e.to_string())?;
            let res = CString::new("/tmp/").map_err(|e| e.to_string())?;
            // SAFETY: FMI 3.0 calls with valid strings; no logger.
            unsafe {
                let c = if me {
                    (x.fmi3InstantiateModelExchange)(
                        name.as_ptr(),
                        token.as_ptr(),
                        res.as_ptr(),
                        0,
                        0,
                        std::ptr::null_mut(),
                        None,
                    )
                } else {
                    (f.fmi3InstantiateCoSimulation)(
                        name.as_ptr(),
                        token.as_ptr(),
                        res.as_ptr(),
                        0,
                        0,
                        0,
                        0,
                        std::ptr::null(),
                        0,
                        std::ptr::null_mut(),
                        None,
                        std::ptr::null(),
                    )
                };
                if c.is_null() {
                    return Err("fmi3Instantiate failed".into());
                }
                ok(
                    (f.fmi3EnterInitializationMode)(c, 0, 0.0, 0.0, 0, 0.0),
                    "fmi3EnterInitializationMode",
                )?;
                ok(
                    (f.fmi3ExitInitializationMode)(c),
                    "fmi3ExitInitializationMode",
                )?;
                if me {
                    let (mut a, mut b, mut d, mut e, mut g, mut t) = (0, 0, 0, 0, 0, 0.0);
                    ok(
                        (f.fmi3UpdateDiscreteStates)(
                            c, &mut a, &mut b, &mut d, &mut e, &mut g, &mut t,
                        ),
                        "fmi3UpdateDiscreteStates",
                    )?;
                    ok(
                        (x.fmi3EnterContinuousTimeMode)(c),
                        "fmi3EnterContinuousTimeMode",
                    )?;
                }
                Ok(Inst::V3(f, x, c))
            }
        } else {
            let f = *faces.fmu2.raw();
            let x = *faces.fmu2.exchange_functions().map_err(|e| e.to_string())?;
            let cb = Box::new(Callbacks::new());
            let c = raw2::initialised(&faces.fmu2, &cb, &name, me)?;
            Ok(Inst::V2(f, x, c, cb))
        }
    }

    /// One co-simulation cycle: the inputs set, a step, the outputs read.
    fn cycle(&self, inputs: &[u32], u: &[f64], t: f64, h: f64, outputs: &[u32], y: &mut [f64]) {
        // SAFETY: an initialised instance; the arrays have the lengths passed.
        unsafe {
            match self {
                Inst::V2(f, _, c, _) => {
                    (f.fmi2SetReal)(*c, inputs.as_ptr(), inputs.len(), u.as_ptr());
                    (f.fmi2DoStep)(*c, t, h, 1);
                    (f.fmi2GetReal)(*c, outputs.as_ptr(), outputs.len(), y.as_mut_ptr());
                }
                Inst::V3(f, _, c) => {
                    (f.fmi3SetFloat64)(*c, inputs.as_ptr(), inputs.len(), u.as_ptr(), u.len());
                    let (mut a, mut b, mut d, mut last) = (0, 0, 0, 0.0);
                    (f.fmi3DoStep)(*c, t, h, 1, &mut a, &mut b, &mut d, &mut last);
                    (f.fmi3GetFloat64)(
                        *c,
                        outputs.as_ptr(),
                        outputs.len(),
                        y.as_mut_ptr(),
                        y.len(),
                    );
                }
            }
        }
    }

    fn states(&self, x: &mut [f64]) {
        // SAFETY: as above.
        unsafe {
            match self {
                Inst::V2(_, m, c, _) => (m.fmi2GetContinuousStates)(*c, x.as_mut_ptr(), x.len()),
                Inst::V3(_, m, c) => {
                    (m.fmi3GetContinuousStates)(*c, x.as_mut_ptr(), x.len()).into()
                }
            };
        }
    }

    /// One Model Exchange evaluation: states set, derivatives read.
    fn derivatives(&self, x: &[f64], dx: &mut [f64]) {
        // SAFETY: as above.
        unsafe {
            match self {
                Inst::V2(_, m, c, _) => {
                    (m.fmi2SetContinuousStates)(*c, x.as_ptr(), x.len());
                    (m.fmi2GetDerivatives)(*c, dx.as_mut_ptr(), dx.len());
                }
                Inst::V3(_, m, c) => {
                    (m.fmi3SetContinuousStates)(*c, x.as_ptr(), x.len());
                    (m.fmi3GetContinuousStateDerivatives)(*c, dx.as_mut_ptr(), dx.len());
                }
            }
        }
    }
}

impl Drop for Inst {
    fn drop(&mut self) {
        // SAFETY: freed once.
        unsafe {
            match self {
                Inst::V2(f, _, c, _) => (f.fmi2FreeInstance)(*c),
                Inst::V3(f, _, c) => (f.fmi3FreeInstance)(*c),
            }
        }
    }
}

/// The model's co-simulation inputs and outputs in each version's value references.
struct Signals {
    inputs: [Vec<u32>; 2],
    outputs: [Vec<u32>; 2],
    n_in: usize,
    n_out: usize,
}

fn signals(faces: &Faces, arrays: bool) -> Result<Signals, String> {
    let names = |base: &str| -> Vec<String> {
        if arrays {
            (1..=6).map(|k| format!("{base}[{k}]")).collect()
        } else {
            vec![base.to_owned()]
        }
    };
    let (i_v, x_p) = (names("i_v"), names("x_p"));
    let v2 = |ns: &[String]| {
        ns.iter()
            .map(|n| faces.vr2(n))
            .collect::<Result<Vec<_>, _>>()
    };
    // FMI 3.0: an array is one value reference (its first element's FMI 2.0 one).
    let v3 = |ns: &[String]| -> Result<Vec<u32>, String> { Ok(vec![faces.vr2(&ns[0])?]) };
    Ok(Signals {
        inputs: [v2(&i_v)?, v3(&i_v)?],
        outputs: [v2(&x_p)?, v3(&x_p)?],
        n_in: i_v.len(),
        n_out: x_p.len(),
    })
}

/// The versions in the order pass `pass` runs them (alternating).
fn order(pass: u32) -> [usize; 2] {
    if pass.is_multiple_of(2) {
        [0, 1]
    } else {
        [1, 0]
    }
}

/// Seconds per co-simulation cycle of each version, the best of `passes`; the outputs of the
/// two must agree to the bit.
fn cycles(faces: &Faces, s: &Signals, passes: u32, steps: usize) -> Result<[f64; 2], String> {
    let mut best = [f64::INFINITY; 2];
    let mut last = [Vec::new(), Vec::new()];
    for pass in 0..passes {
        // Alternate which version runs first: the second instance of a pass is measurably
        // slower (by up to 10 %) whichever version it is.
        for v in order(pass) {
            let inst = Inst::new(faces, v == 1, false)?;
            let mut u = vec![0.0; s.n_in];
            let mut y = vec![0.0; s.n_out];
            let mut trace = Vec::with_capacity(steps);
            let start = Instant::now();
            for n in 0..steps {
                let level = if (n / 50) % 2 == 0 { 3e-3 } else { -3e-3 };
                for (k, x) in u.iter_mut().enumerate() {
                    *x = level * (1.0 + 0.1 * k as f64);
                }
                inst.cycle(
                    &s.inputs[v],
                    &u,
                    n as f64 * 1e-3,
                    1e-3,
                    &s.outputs[v],
                    &mut y,
                );
                trace.push(y[0]);
            }
            best[v] = best[v].min(start.elapsed().as_secs_f64() / steps as f64);
            last[v] = trace;
        }
    }
    if last[0] != last[1] {
        return Err("the FMI 2.0 and FMI 3.0 faces give different outputs".into());
    }
    Ok(best)
}

/// Seconds per Model Exchange evaluation of each version at states around the initial ones.
fn evaluations(faces: &Faces, n: usize, passes: u32) -> Result<[f64; 2], String> {
    let mut best = [f64::INFINITY; 2];
    for pass in 0..passes {
        for v in order(pass) {
            let inst = Inst::new(faces, v == 1, true)?;
            let mut x0 = vec![0.0; n];
            inst.states(&mut x0);
            let xs: Vec<Vec<f64>> = (0..64)
                .map(|k| {
                    x0.iter()
                        .map(|x| x * (1.0 + 1e-3 * (k as f64 * 0.37).sin()))
                        .collect()
                })
                .collect();
            let mut dx = vec![0.0; n];
            let reps = 200;
            let start = Instant::now();
            for _ in 0..reps {
                for x in &xs {
                    inst.derivatives(x, &mut dx);
                }
            }
            best[v] = best[v].min(start.elapsed().as_secs_f64() / (reps * xs.len()) as f64);
        }
    }
    Ok(best)
}

fn line(what: &str, t: [f64; 2]) {
    println!(
        "  {what:<52} FMI 2.0 {:>8.0} ns   FMI 3.0 {:>8.0} ns   ratio {:.3}",
        t[0] * 1e9,
        t[1] * 1e9,
        t[1] / t[0]
    );
}

fn bench() -> Result<(), String> {
    let mut passes = 7;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "-n" => {
                passes = args
                    .next()
                    .and_then(|v| v.parse().ok())
                    .filter(|n| *n > 0)
                    .ok_or("-n needs a positive integer")?
            }
            other => return Err(format!("unknown argument {other:?} (-n PASSES)")),
        }
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    println!(
        "bench_fmi3: the same binary through its FMI 2.0 and FMI 3.0 functions (best of {passes})"
    );
    let plant = Faces::load(&root, "HydraulicServo")?;
    line(
        "HydraulicServo CS cycle (set i_v, 1 ms step, get x_p)",
        cycles(&plant, &signals(&plant, false)?, passes, 2000)?,
    );
    line(
        "HydraulicServo ME set states + get derivatives (8)",
        evaluations(&plant, 8, passes)?,
    );
    let platform = Faces::load(&root, "StewartPlatform")?;
    line(
        "StewartPlatform CS cycle (6 currents, step, 6 x_p)",
        cycles(&platform, &signals(&platform, true)?, passes, 500)?,
    );
    line(
        "StewartPlatform ME set states + get derivatives (49)",
        evaluations(&platform, 49, passes)?,
    );
    Ok(())
}
