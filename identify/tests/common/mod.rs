//! Shared by the integration tests: the plant FMU run through `fmi-import`, a rich current
//! profile, a deterministic Gaussian noise source, CSV writing and running the binary.
#![allow(dead_code, unused_imports)]

use std::path::{Path, PathBuf};

use fmi_import::{Fmu, Status};

pub use test_support::repo;

/// `dist/HydraulicServo.fmu`, with a clear message when it has not been built.
pub fn plant_fmu() -> PathBuf {
    test_support::dist_fmu("HydraulicServo.fmu")
}

/// A fresh folder for a test's files, removed on drop.
pub use test_support::TempDir as Scratch;

/// Communication step of the generated data: 0.1 ms (10 kHz sampling).
pub const STEP: f64 = 1e-4;
/// Length of the generated records.
pub const DURATION: f64 = 1.0;

/// The test current profile, A, about the hold current: 0–0.5 s a staircase of ±0.5…2 mA
/// levels held 25 ms each, with raised-cosine transitions of 5 ms, whose signs alternate (the
/// piston returns near where it started); 0.5–1 s a linear chirp of ±1 mA from 1 Hz to 200 Hz.
/// Both signs of the current, slow and fast flows. The reversals of the 60 kg load through
/// the closing valve drain a chamber briefly below p_cavitation (the entrained air keeps it
/// above zero; the plant only warns); the hose equations do not depend on the chambers. The master passes the slope to the FMU
/// (fmi2SetRealInputDerivatives), so the current is continuous, as a real amplifier's.
pub fn current(t: f64, i_hold: f64) -> f64 {
    const LEVELS: [f64; 20] = [
        1.0, -1.0, 2.0, -2.0, 0.5, -0.5, -1.5, 1.5, 1.0, -1.0, 2.0, -2.0, -0.5, 0.5, 1.5, -1.5,
        -2.0, 2.0, 0.5, 0.0,
    ];
    const HOLD: f64 = 0.025;
    const RAMP: f64 = 0.005;
    let di = if t < 0.5 {
        let k = ((t / HOLD) as usize).min(LEVELS.len() - 1);
        let prev = if k == 0 { 0.0 } else { LEVELS[k - 1] };
        let u = ((t - k as f64 * HOLD) / RAMP).min(1.0);
        let w = 0.5 - 0.5 * (std::f64::consts::PI * u).cos();
        (prev + (LEVELS[k] - prev) * w) * 1e-3
    } else {
        let tau = t - 0.5;
        let (f0, f1, span) = (1.0, 200.0, 0.5);
        let phase = 2.0 * std::f64::consts::PI * (f0 * tau + 0.5 * (f1 - f0) / span * tau * tau);
        let fade = (tau / RAMP).min(1.0);
        1e-3 * fade * phase.sin()
    };
    i_hold + di
}

/// A recorded run: time and one column per requested variable.
pub struct Record {
    pub t: Vec<f64>,
    pub columns: Vec<Vec<f64>>,
}

impl Record {
    pub fn col(&self, k: usize) -> &[f64] {
        &self.columns[k]
    }
}

/// Runs the plant FMU for `DURATION` at `STEP` with `params` set before initialisation and the
/// current profile [`current`] (about the FMU's own `i_hold`); records `outputs` at every
/// communication point (also t = 0) and returns them.
pub fn simulate(params: &[(&str, f64)], outputs: &[&str]) -> Record {
    simulate_at(params, outputs, STEP)
}

/// [`simulate`] with another communication step.
pub fn simulate_at(params: &[(&str, f64)], outputs: &[&str], step: f64) -> Record {
    let dir = Scratch::new("fmu");
    let fmu = Fmu::open(&plant_fmu(), dir.path()).unwrap();
    let vr = |name: &str| {
        fmu.value_reference(name)
            .unwrap_or_else(|e| panic!("{name}: {e}"))
            .0
    };
    let slave = fmu.instantiate("plant", false, false).unwrap();
    for (name, value) in params {
        assert!(
            slave
                .set_real(&[vr(name)], &[*value])
                .unwrap()
                .is_ok_or_warning(),
            "set {name}"
        );
    }
    assert_eq!(
        slave.setup_experiment(None, 0.0, Some(DURATION)),
        Status::Ok
    );
    assert!(slave.enter_initialization_mode().is_ok_or_warning());
    assert!(slave.exit_initialization_mode().is_ok_or_warning());
    let mut i_hold = [0.0];
    slave.get_real(&[vr("i_hold")], &mut i_hold).unwrap();
    let vrs: Vec<u32> = outputs.iter().map(|n| vr(n)).collect();
    let i_v = vr("i_v");
    let n = (DURATION / step).round() as usize;
    let mut rec = Record {
        t: Vec::with_capacity(n + 1),
        columns: vec![Vec::with_capacity(n + 1); outputs.len()],
    };
    let mut values = vec![0.0; vrs.len()];
    for k in 0..=n {
        let t = k as f64 * step;
        // The input at t first: the outputs that feed through (p_P) then belong to the
        // current at t, as a sampled rig's would.
        let (i_0, i_1) = (current(t, i_hold[0]), current(t + step, i_hold[0]));
        slave.set_real(&[i_v], &[i_0]).unwrap();
        slave.get_real(&vrs, &mut values).unwrap();
        rec.t.push(t);
        for (c, v) in rec.columns.iter_mut().zip(&values) {
            c.push(*v);
        }
        if k == n {
            break;
        }
        slave
            .set_real_input_derivatives(&[i_v], &[1], &[(i_1 - i_0) / step])
            .unwrap();
        let status = slave.do_step(t, step, true);
        assert!(
            status.is_ok_or_warning(),
            "do_step at {t}: {status:?} {:?}",
            slave.log()
        );
    }
    rec
}

/// A deterministic Gaussian source (SplitMix64 + Box–Muller), so noisy tests are repeatable.
pub struct Noise(u64);

impl Noise {
    pub fn new(seed: u64) -> Noise {
        Noise(seed)
    }
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        ((z >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    /// A standard normal sample.
    pub fn gauss(&mut self) -> f64 {
        let (u1, u2) = (self.uniform(), self.uniform());
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
    /// `x` plus white noise of standard deviation `sd`.
    pub fn add(&mut self, x: &[f64], sd: f64) -> Vec<f64> {
        x.iter().map(|v| v + sd * self.gauss()).collect()
    }
}

/// Writes a CSV with header `names` (units included) and columns `cols` (already in the
/// header's units).
pub fn write_csv(path: &Path, names: &[&str], cols: &[&[f64]]) {
    let mut s = names.join(",");
    s.push('\n');
    for k in 0..cols[0].len() {
        let row: Vec<String> = cols.iter().map(|c| format!("{:.10e}", c[k])).collect();
        s.push_str(&row.join(","));
        s.push('\n');
    }
    std::fs::write(path, s).unwrap();
}

/// Runs the built `identify` binary; returns (exit success, stdout, stderr).
pub fn run_identify(args: &[&str]) -> (bool, String, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_identify"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Relative error.
pub fn rel(estimate: f64, truth: f64) -> f64 {
    (estimate - truth).abs() / truth.abs()
}

/// Reads the JSON object the command writes (`{"name": number, ...}`).
pub fn read_json(path: &Path) -> Vec<(String, f64)> {
    let text = std::fs::read_to_string(path).unwrap();
    let body = text.trim().trim_start_matches('{').trim_end_matches('}');
    body.split(',')
        .filter(|s| !s.trim().is_empty())
        .map(|kv| {
            let (k, v) = kv.split_once(':').unwrap();
            (
                k.trim().trim_matches('"').to_string(),
                v.trim().parse().unwrap(),
            )
        })
        .collect()
}

/// Reads the scenario entry the command writes: `name = number` lines after `[fmu.parameters]`.
pub fn read_toml(path: &Path) -> Vec<(String, f64)> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut in_plant = false;
    let mut out = Vec::new();
    for line in text.lines() {
        let line = line.split('#').next().unwrap().trim();
        if line == "[fmu.parameters]" {
            in_plant = true;
        } else if in_plant && !line.is_empty() {
            let (k, v) = line.split_once('=').unwrap();
            out.push((k.trim().to_string(), v.trim().parse().unwrap()));
        }
    }
    out
}

/// The value of `name` in `values`.
pub fn get(values: &[(String, f64)], name: &str) -> f64 {
    values
        .iter()
        .find(|(n, _)| n == name)
        .unwrap_or_else(|| panic!("{name} not in {values:?}"))
        .1
}

/// RMS of `a − b`.
pub fn rms_diff(a: &[f64], b: &[f64]) -> f64 {
    (a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / a.len() as f64).sqrt()
}

/// RMS of `a − mean(a)`.
pub fn rms_variation(a: &[f64]) -> f64 {
    let m = a.iter().sum::<f64>() / a.len() as f64;
    (a.iter().map(|x| (x - m).powi(2)).sum::<f64>() / a.len() as f64).sqrt()
}
