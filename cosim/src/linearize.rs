//! `cosim linearize`: the state-space model of one FMU at an operating point, from its
//! directional derivatives (`fmi2GetDirectionalDerivative`), and the modes of its `A`.
//!
//! `ẋ ≈ A·δx + B·δu`, `y ≈ y₀ + C·δx + D·δu` with the states those the ModelStructure's
//! `Derivatives` name (their `derivative` attribute), the inputs the continuous Real inputs and
//! the outputs the Real outputs; `A`, `B`, `C`, `D` are taken column by column (one Known
//! seeded at a time). The operating point is the FMU after initialization from its start
//! values and the parameters given, optionally advanced to time `at` with the inputs held.

use std::path::Path;

use model_description::{Causality, ModelDescription, Variability, VariableKind};
use nalgebra::{DMatrix, DVector};

use crate::error::{Error, Result};
use crate::slave::Slave;
use crate::value::Value;

/// One eigenvalue of `A` with its frequency `|λ|/2π` (Hz) and damping `−Re λ/|λ|`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mode {
    pub re: f64,
    pub im: f64,
    pub frequency_hz: f64,
    pub damping: f64,
}

impl Mode {
    fn of(re: f64, im: f64) -> Mode {
        let magnitude = re.hypot(im);
        Mode {
            re,
            im,
            frequency_hz: magnitude / (2.0 * std::f64::consts::PI),
            damping: if magnitude > 0.0 {
                -re / magnitude
            } else {
                1.0
            },
        }
    }
}

/// The linearised model at one operating point.
#[derive(Clone, Debug, PartialEq)]
pub struct StateSpace {
    pub states: Vec<String>,
    pub inputs: Vec<String>,
    pub outputs: Vec<String>,
    pub time: f64,
    pub x: Vec<f64>,
    pub u: Vec<f64>,
    /// Row-major: `a[i][j] = ∂ẋ_i/∂x_j`.
    pub a: Vec<Vec<f64>>,
    pub b: Vec<Vec<f64>>,
    pub c: Vec<Vec<f64>>,
    pub d: Vec<Vec<f64>>,
    /// The eigenvalues of `A`, ordered by frequency (conjugates next to each other).
    pub eigenvalues: Vec<Mode>,
    /// The states' nominal sizes (their `nominal` attributes, 1 where none is declared): the
    /// scales of the mode shapes.
    pub nominals: Vec<f64>,
}

impl StateSpace {
    /// The most lightly damped oscillatory mode (the oil column of a hydraulic plant):
    /// `(ω, ζ)`, `None` when every mode is real.
    pub fn least_damped_pair(&self) -> Option<(f64, f64)> {
        self.eigenvalues
            .iter()
            .filter(|m| m.im > 1e-9 * m.re.hypot(m.im))
            .min_by(|p, q| p.damping.total_cmp(&q.damping))
            .map(|m| (2.0 * std::f64::consts::PI * m.frequency_hz, m.damping))
    }

    /// The shape of the least damped oscillatory mode ([`mode_shape`] over the nominals),
    /// aligned with `states`.
    pub fn least_damped_shape(&self) -> Option<Vec<f64>> {
        let m = self
            .eigenvalues
            .iter()
            .filter(|m| m.im > 1e-9 * m.re.hypot(m.im))
            .min_by(|p, q| p.damping.total_cmp(&q.damping))?;
        mode_shape(&self.a, &self.nominals, m.re, m.im)
    }

    /// The JSON of `cosim linearize --json` (format: the command's help).
    pub fn to_json(&self) -> String {
        let names = |v: &[String]| {
            let quoted: Vec<String> = v.iter().map(|s| format!("\"{}\"", escape(s))).collect();
            format!("[{}]", quoted.join(", "))
        };
        let numbers = |v: &[f64]| {
            let s: Vec<String> = v.iter().map(|x| number(*x)).collect();
            format!("[{}]", s.join(", "))
        };
        let matrix = |m: &[Vec<f64>]| {
            let rows: Vec<String> = m.iter().map(|r| numbers(r)).collect();
            format!("[{}]", rows.join(",\n    "))
        };
        let modes: Vec<String> = self
            .eigenvalues
            .iter()
            .map(|m| {
                format!(
                    "{{\"re\": {}, \"im\": {}, \"frequency_hz\": {}, \"damping\": {}}}",
                    number(m.re),
                    number(m.im),
                    number(m.frequency_hz),
                    number(m.damping)
                )
            })
            .collect();
        format!(
            "{{\n  \"states\": {},\n  \"inputs\": {},\n  \"outputs\": {},\n  \"time\": {},\n  \
             \"x\": {},\n  \"u\": {},\n  \"A\": {},\n  \"B\": {},\n  \"C\": {},\n  \"D\": {},\n  \
             \"eigenvalues\": [{}],\n  \"least_damped_shape\": {}\n}}\n",
            names(&self.states),
            names(&self.inputs),
            names(&self.outputs),
            number(self.time),
            numbers(&self.x),
            numbers(&self.u),
            matrix(&self.a),
            matrix(&self.b),
            matrix(&self.c),
            matrix(&self.d),
            modes.join(",\n    "),
            self.least_damped_shape()
                .map_or("null".to_owned(), |shape| numbers(&shape))
        )
    }
}

/// A JSON number (shortest round trip); JSON has no NaN or infinity, so those are `null`.
fn number(x: f64) -> String {
    if x.is_finite() {
        format!("{x:e}")
    } else {
        "null".into()
    }
}

fn escape(s: &str) -> String {
    s.replace('\\', "\\\\").replace('"', "\\\"")
}

/// The value references and names of the states, inputs and outputs, and of the state
/// derivatives (in the Derivatives' order).
pub(crate) struct Interface {
    pub(crate) states: Vec<(u32, String)>,
    pub(crate) derivatives: Vec<u32>,
    inputs: Vec<(u32, String)>,
    outputs: Vec<(u32, String)>,
}

pub(crate) fn interface(md: &ModelDescription, fmu: &str) -> Result<Interface> {
    let var = |index: u32| md.model_variables.get((index as usize).wrapping_sub(1));
    let mut states = Vec::new();
    let mut derivatives = Vec::new();
    for unknown in &md.model_structure.derivatives {
        let der = var(unknown.index).ok_or_else(|| Error::Variable {
            fmu: fmu.into(),
            variable: format!("index {}", unknown.index),
            message: "a Derivatives entry names no variable".into(),
        })?;
        let state = match &der.kind {
            VariableKind::Real {
                derivative: Some(s),
                ..
            } => var(*s),
            _ => None,
        }
        .ok_or_else(|| Error::Variable {
            fmu: fmu.into(),
            variable: der.name.clone(),
            message: "is listed under Derivatives but names no state (derivative attribute)".into(),
        })?;
        derivatives.push(der.value_reference);
        states.push((state.value_reference, state.name.clone()));
    }
    let real = |v: &&model_description::ScalarVariable| matches!(v.kind, VariableKind::Real { .. });
    let inputs = md
        .model_variables
        .iter()
        .filter(real)
        .filter(|v| v.causality == Causality::Input && v.variability == Variability::Continuous)
        .map(|v| (v.value_reference, v.name.clone()))
        .collect();
    let outputs = md
        .model_variables
        .iter()
        .filter(real)
        .filter(|v| v.causality == Causality::Output)
        .map(|v| (v.value_reference, v.name.clone()))
        .collect();
    Ok(Interface {
        states,
        derivatives,
        inputs,
        outputs,
    })
}

/// Linearises the FMU in `archive`: instantiated, `parameters` set, initialized at t = 0,
/// advanced to `at` with steps of `step` (the inputs at their start values), then every
/// column of the Jacobian.
pub fn linearize_fmu(
    archive: &Path,
    parameters: &[(String, Value)],
    at: f64,
    step: f64,
) -> Result<StateSpace> {
    let name = archive
        .file_stem()
        .map_or("fmu".into(), |s| s.to_string_lossy().into_owned());
    let slave = Slave::open(&name, archive)?;
    let md = slave.model_description().clone();
    let label = slave.label().to_owned();
    if !md
        .co_simulation
        .as_ref()
        .is_some_and(|c| c.provides_directional_derivative)
    {
        return Err(Error::Experiment {
            message: format!(
                "{label} provides no directional derivatives (providesDirectionalDerivative = \
                 false): it cannot be linearised from its own Jacobian"
            ),
        });
    }
    let io = interface(&md, &label)?;
    if io.states.is_empty() {
        return Err(Error::Experiment {
            message: format!("{label} has no continuous states (no ModelStructure/Derivatives)"),
        });
    }
    for (name, value) in parameters {
        slave.set(name, value)?;
    }
    let inst = slave.instance();
    slave.check(
        inst.setup_experiment(None, 0.0, None),
        || "fmi2SetupExperiment(start = 0)".into(),
        None,
        false,
    )?;
    slave.check(
        inst.enter_initialization_mode(),
        || "fmi2EnterInitializationMode".into(),
        None,
        false,
    )?;
    slave.check(
        inst.exit_initialization_mode(),
        || "fmi2ExitInitializationMode".into(),
        None,
        false,
    )?;
    let mut t = 0.0;
    let n = (at / step).round() as u64;
    for k in 0..n {
        let h = if k + 1 == n { at - t } else { step };
        slave.check(
            inst.do_step(t, h, true),
            || format!("fmi2DoStep(t = {t}, h = {h})"),
            Some(t),
            true,
        )?;
        t += h;
    }
    let read = |refs: &[(u32, String)]| -> Result<Vec<f64>> {
        let vrs: Vec<u32> = refs.iter().map(|r| r.0).collect();
        let mut values = vec![0.0; vrs.len()];
        let status = inst
            .get_real(&vrs, &mut values)
            .map_err(|source| Error::Import {
                fmu: label.clone(),
                context: "fmi2GetReal".into(),
                source: Box::new(source),
            })?;
        slave.check(status, || "fmi2GetReal".into(), Some(t), false)?;
        Ok(values)
    };
    let (x, u) = (read(&io.states)?, read(&io.inputs)?);
    let unknowns: Vec<u32> = io
        .derivatives
        .iter()
        .copied()
        .chain(io.outputs.iter().map(|o| o.0))
        .collect();
    let knowns: Vec<u32> = io.states.iter().chain(&io.inputs).map(|k| k.0).collect();
    let (ns, nu, ny) = (io.states.len(), io.inputs.len(), io.outputs.len());
    let mut columns = Vec::with_capacity(knowns.len());
    for known in &knowns {
        let mut column = vec![0.0; unknowns.len()];
        let status = inst
            .get_directional_derivative(&unknowns, &[*known], &[1.0], &mut column)
            .map_err(|source| Error::Import {
                fmu: label.clone(),
                context: "fmi2GetDirectionalDerivative".into(),
                source: Box::new(source),
            })?;
        slave.check(
            status,
            || format!("fmi2GetDirectionalDerivative(known vr {known})"),
            Some(t),
            false,
        )?;
        columns.push(column);
    }
    let block = |rows: std::ops::Range<usize>, cols: std::ops::Range<usize>| -> Vec<Vec<f64>> {
        rows.map(|i| cols.clone().map(|j| columns[j][i]).collect())
            .collect()
    };
    let a = block(0..ns, 0..ns);
    let names = |v: &[(u32, String)]| v.iter().map(|r| r.1.clone()).collect::<Vec<_>>();
    Ok(StateSpace {
        states: names(&io.states),
        inputs: names(&io.inputs),
        outputs: names(&io.outputs),
        time: t,
        x,
        u,
        eigenvalues: eigenvalues(&a),
        nominals: io.states.iter().map(|(vr, _)| nominal(&md, *vr)).collect(),
        b: block(0..ns, ns..ns + nu),
        c: block(ns..ns + ny, 0..ns),
        d: block(ns..ns + ny, ns..ns + nu),
        a,
    })
}

/// The `nominal` attribute of the Real variable with value reference `vr` (1 where none is
/// declared, as the standard's default).
pub(crate) fn nominal(md: &ModelDescription, vr: u32) -> f64 {
    md.model_variables
        .iter()
        .find(|v| v.value_reference == vr && matches!(v.kind, VariableKind::Real { .. }))
        .and_then(|v| match &v.kind {
            VariableKind::Real { attributes, .. } => attributes.nominal,
            _ => None,
        })
        .unwrap_or(1.0)
}

/// The eigenvalues of the square matrix `a` (rows), ordered by frequency, then by the sign of
/// the imaginary part (each conjugate pair: negative first). The matrix is balanced first
/// ([`balance`]): a hydraulic system's A spans twenty orders of magnitude (Pa/s per m³/s
/// beside 1/s per rad), where an unbalanced Schur decomposition finds unstable eigenvalues
/// that are not there.
pub fn eigenvalues(a: &[Vec<f64>]) -> Vec<Mode> {
    let n = a.len();
    let mut m = DMatrix::from_fn(n, n, |i, j| a[i][j]);
    balance(&mut m);
    let mut modes: Vec<Mode> = m
        .complex_eigenvalues()
        .iter()
        .map(|z| Mode::of(z.re, z.im))
        .collect();
    modes.sort_by(|p, q| {
        p.frequency_hz
            .total_cmp(&q.frequency_hz)
            .then(p.im.total_cmp(&q.im))
    });
    modes
}

/// Balances `m` in place by a diagonal similarity `D⁻¹·m·D` of powers of two (exact, so the
/// eigenvalues are unchanged; an eigenvector v of the result is `D·v` of the original): each
/// state's row and column brought to comparable norms, as Parlett and Reinsch's algorithm
/// (LAPACK's `gebal` without the permutations). Returns D's diagonal.
pub fn balance(m: &mut DMatrix<f64>) -> DVector<f64> {
    let n = m.nrows();
    let mut d = DVector::from_element(n, 1.0);
    let mut changed = true;
    while changed {
        changed = false;
        for i in 0..n {
            let c: f64 = (0..n).filter(|&k| k != i).map(|k| m[(k, i)].abs()).sum();
            let r: f64 = (0..n).filter(|&k| k != i).map(|k| m[(i, k)].abs()).sum();
            if c == 0.0 || r == 0.0 || !(c + r).is_finite() {
                continue;
            }
            let mut f = 1.0;
            let (mut cf, mut rf) = (c, r);
            while cf < rf / 2.0 {
                (f, cf, rf) = (f * 2.0, cf * 2.0, rf / 2.0);
            }
            while cf >= rf * 2.0 {
                (f, cf, rf) = (f / 2.0, cf / 2.0, rf * 2.0);
            }
            if cf + rf < 0.95 * (c + r) {
                changed = true;
                d[i] *= f;
                for k in 0..n {
                    m[(i, k)] /= f;
                    m[(k, i)] *= f;
                }
            }
        }
    }
    d
}

/// The shape of the mode `λ = re + i·im` of `a` (rows): each state's share of
/// `Σ|v_k/s_k|²` for the eigenvector v and the states' scales `s` (their nominals), from
/// inverse iteration on the balanced matrix; `None` when the shifted matrix cannot be
/// factored.
pub fn mode_shape(a: &[Vec<f64>], scales: &[f64], re: f64, im: f64) -> Option<Vec<f64>> {
    use nalgebra::Complex;
    let n = a.len();
    let mut b = DMatrix::from_fn(n, n, |i, j| a[i][j]);
    let d = balance(&mut b);
    // Shifted off the eigenvalue by 1e-9 of its size, so that the factor is regular.
    let shift = 1e-9 * (re.hypot(im) + 1.0);
    let lambda = Complex::new(re + shift, im + shift);
    let m = DMatrix::from_fn(n, n, |i, j| {
        Complex::new(b[(i, j)], 0.0)
            - if i == j {
                lambda
            } else {
                Complex::new(0.0, 0.0)
            }
    });
    let lu = m.lu();
    let mut v = DVector::from_element(n, Complex::new(1.0, 0.0));
    for _ in 0..3 {
        v = lu.solve(&v)?;
        let norm = v.norm();
        if !(norm.is_finite() && norm > 0.0) {
            return None;
        }
        v /= Complex::new(norm, 0.0);
    }
    let weights: Vec<f64> = (0..n)
        .map(|k| (v[k].norm() * d[k] / scales[k].abs().max(f64::MIN_POSITIVE)).powi(2))
        .collect();
    let total: f64 = weights.iter().sum();
    (total.is_finite() && total > 0.0).then(|| weights.iter().map(|w| w / total).collect())
}

/// The frequency response `G(jω) = C·(jω·I − A)⁻¹·B + D` of `s` at `omega` (rad/s): rows the
/// outputs, columns the inputs; `None` where `jω·I − A` is singular (ω an eigenvalue).
pub fn frequency_response(s: &StateSpace, omega: f64) -> Option<DMatrix<nalgebra::Complex<f64>>> {
    use nalgebra::Complex;
    let (n, nu, ny) = (s.states.len(), s.inputs.len(), s.outputs.len());
    let c = |re: f64| Complex::new(re, 0.0);
    let m = DMatrix::from_fn(n, n, |i, j| {
        c(-s.a[i][j])
            + if i == j {
                Complex::new(0.0, omega)
            } else {
                c(0.0)
            }
    });
    let b = DMatrix::from_fn(n, nu, |i, j| c(s.b[i][j]));
    let x = m.lu().solve(&b)?;
    Some(DMatrix::from_fn(ny, nu, |i, j| {
        (0..n)
            .map(|k| c(s.c[i][k]) * x[(k, j)])
            .sum::<Complex<f64>>()
            + c(s.d[i][j])
    }))
}

/// The frequencies of a Bode plot of `s`, Hz: 300 log-spaced from a tenth of its slowest
/// mode (at least 0.01 Hz) to ten times its fastest oscillatory one (at most 100 kHz).
fn bode_frequencies(s: &StateSpace) -> Vec<f64> {
    let moving = s.eigenvalues.iter().filter(|m| m.frequency_hz > 0.0);
    let slowest = moving
        .clone()
        .map(|m| m.frequency_hz)
        .fold(f64::INFINITY, f64::min);
    let fastest = s
        .eigenvalues
        .iter()
        .filter(|m| m.im.abs() > 0.0)
        .map(|m| m.frequency_hz)
        .fold(0.0, f64::max);
    let lo = (0.1 * slowest).clamp(0.01, 1e3);
    let hi = (10.0 * fastest.max(slowest)).clamp(10.0 * lo, 1e5);
    (0..300)
        .map(|k| lo * (hi / lo).powf(f64::from(k) / 299.0))
        .collect()
}

/// `cosim linearize FMU --bode FILE.png`: for each input, the magnitude (dB) and phase
/// (degrees, unwrapped along the frequency) of the outputs that are states (all outputs
/// when none is), against log₁₀ of the frequency.
pub fn bode(s: &StateSpace, path: &Path) -> Result<()> {
    use servo_figures::{axis_label, Panel, Series, Style, BLUE, GREEN, ORANGE, RED};
    let failed = |reason: String| Error::Experiment {
        message: format!("{}: cannot draw the Bode plot: {reason}", path.display()),
    };
    if s.inputs.is_empty() || s.outputs.is_empty() {
        return Err(failed(
            "a Bode plot needs inputs and outputs (an FMU, not a coupled scenario)".into(),
        ));
    }
    let mut chosen: Vec<usize> = (0..s.outputs.len())
        .filter(|&i| s.states.contains(&s.outputs[i]))
        .collect();
    if chosen.is_empty() {
        chosen = (0..s.outputs.len()).collect();
    }
    let f = bode_frequencies(s);
    let responses: Vec<DMatrix<nalgebra::Complex<f64>>> = f
        .iter()
        .map(|&f| frequency_response(s, 2.0 * std::f64::consts::PI * f))
        .collect::<Option<_>>()
        .ok_or_else(|| failed("jω·I − A is singular at a plotted frequency".into()))?;
    let x: Vec<f64> = f.iter().map(|f| f.log10()).collect();
    let colours = [
        BLUE,
        ORANGE,
        GREEN,
        RED,
        [148, 103, 189],
        [140, 86, 75],
        [227, 119, 194],
        [127, 127, 127],
    ];
    let mut panels = Vec::new();
    for (j, input) in s.inputs.iter().enumerate() {
        let (mut magnitude, mut phase) = (Vec::new(), Vec::new());
        for (n, &i) in chosen.iter().enumerate() {
            let label = format!("{} / {input}", s.outputs[i]);
            let colour = colours[n % colours.len()];
            let db = responses
                .iter()
                .map(|g| 20.0 * g[(i, j)].norm().log10())
                .collect();
            let mut unwrapped: Vec<f64> = Vec::with_capacity(f.len());
            for g in &responses {
                let p = g[(i, j)].arg().to_degrees();
                let p = match unwrapped.last() {
                    Some(&prev) => p + 360.0 * ((prev - p) / 360.0).round(),
                    None => p,
                };
                unwrapped.push(p);
            }
            let series = |label: String, y: Vec<f64>| Series {
                label,
                x: x.clone(),
                y,
                color: colour,
                style: Style::Line,
            };
            magnitude.push(series(label.clone(), db));
            phase.push(series(label, unwrapped));
        }
        let x_label = axis_label("log₁₀ f", "Hz");
        panels.push(Panel {
            title: format!("Magnitude of the response to {input} at t = {} s", s.time),
            x_label: x_label.clone(),
            y_label: axis_label("|G|", "dB"),
            series: magnitude,
        });
        panels.push(Panel {
            title: format!("Phase of the response to {input}"),
            x_label,
            y_label: axis_label("∠G", "°"),
            series: phase,
        });
    }
    servo_figures::draw(&panels, 900, 300, path).map_err(failed)
}

/// The states that carry the least damped mode (a share of 5 % or more, largest first, at
/// most eight), or nothing when its shape is not found.
fn shape_line(s: &StateSpace) -> String {
    let Some(shape) = s.least_damped_shape() else {
        return String::new();
    };
    let mut carriers: Vec<(usize, f64)> = shape.into_iter().enumerate().collect();
    carriers.sort_by(|p, q| q.1.total_cmp(&p.1));
    let named: Vec<String> = carriers
        .iter()
        .take(8)
        .filter(|(_, share)| *share >= 0.05)
        .map(|(i, share)| format!("{} {:.0} %", s.states[*i], 100.0 * share))
        .collect();
    format!(
        "its shape (share of |v_k/nominal_k|²): {}\n",
        named.join(", ")
    )
}

/// The text report: the operating point, the modes and the oscillatory mode's bound.
pub fn report(archive: &Path, s: &StateSpace) -> String {
    let mut out = format!(
        "{}: linearised at t = {} s: {} states, {} inputs, {} outputs\n",
        archive.display(),
        s.time,
        s.states.len(),
        s.inputs.len(),
        s.outputs.len()
    );
    out.push_str("eigenvalues of A (1/s), frequency |λ|/2π, damping −Re λ/|λ|:\n");
    for m in &s.eigenvalues {
        out.push_str(&format!(
            "  {:>14.6e} {:>+14.6e}i   {:>11.4} Hz   ζ = {:.4}\n",
            m.re, m.im, m.frequency_hz, m.damping
        ));
    }
    if s.inputs.is_empty() && s.outputs.is_empty() {
        let unstable = s.eigenvalues.iter().filter(|m| m.re >= 0.0).count();
        out.push_str(&if unstable == 0 {
            "the closed loop is stable here: every eigenvalue has a negative real part\n".to_owned()
        } else {
            format!("the closed loop is not asymptotically stable here: {unstable} eigenvalues with Re ≥ 0\n")
        });
        if let Some((omega, zeta)) = s.least_damped_pair() {
            out.push_str(&format!(
                "least damped oscillatory mode of the closed loop: ω = {omega:.4} rad/s ({:.3} Hz), ζ = {zeta:.5}\n",
                omega / (2.0 * std::f64::consts::PI)
            ));
            out.push_str(&shape_line(s));
        }
        return out;
    }
    match s.least_damped_pair() {
        Some((omega, zeta)) => out.push_str(
            &(format!(
            "least damped oscillatory mode (the oil column of a hydraulic plant): ω_h = {omega:.4} \
             rad/s ({:.3} Hz), ζ_h = {zeta:.5}; the valve-controlled servo's velocity gain \
             bound 2·ζ_h·ω_h = {:.4} 1/s (a joint-space law with K_v = 2·zeta·omega above it \
             does not settle on this plant)\n",
            omega / (2.0 * std::f64::consts::PI),
            2.0 * zeta * omega
        ) + &shape_line(s)),
        ),
        None => out.push_str(
            "every mode is real (no oscillatory mode; for a hydraulic plant at rest the \
             friction's sign smoothing is a large viscous slope: linearise with F_c = F_s = 0 \
             for the oil column)\n",
        ),
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The first-order lag `ẋ = −2x + 2u`, `y = x`: `G(jω) = 2/(jω + 2)`, 1 at rest, 1/√2 and
    /// −45° at ω = 2, and its Bode plot is a PNG.
    #[test]
    fn the_frequency_response_of_a_first_order_lag() {
        let s = StateSpace {
            states: vec!["x".into()],
            inputs: vec!["u".into()],
            outputs: vec!["x".into()],
            time: 0.0,
            x: vec![0.0],
            u: vec![0.0],
            a: vec![vec![-2.0]],
            b: vec![vec![2.0]],
            c: vec![vec![1.0]],
            d: vec![vec![0.0]],
            eigenvalues: eigenvalues(&[vec![-2.0]]),
            nominals: vec![1.0],
        };
        let at = |w: f64| frequency_response(&s, w).unwrap()[(0, 0)];
        assert!((at(0.0).re - 1.0).abs() < 1e-15 && at(0.0).im.abs() < 1e-15);
        assert!((at(2.0).norm() - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-15);
        assert!((at(2.0).arg().to_degrees() + 45.0).abs() < 1e-12);
        let dir = std::env::temp_dir().join(format!("cosim-bode-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let png = dir.join("lag.png");
        bode(&s, &png).unwrap();
        let bytes = std::fs::read(&png).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// A matrix with known eigenvalues (`Q·T·Qᵀ`, T block triangular with the pairs
    /// `a ± b·i` and reals, Q a Householder reflection), scaled by `D·(·)·D⁻¹` over twenty
    /// orders of magnitude as a hydraulic A is: its eigenvalues come back to 1e-9 of the
    /// largest, every one stable.
    #[test]
    fn eigenvalues_of_a_badly_scaled_matrix_are_found_after_balancing() {
        let pairs = [
            (-20.3, 302.5),
            (-5.6, 376.7),
            (-629.4, 772.4),
            (-1.5e4, 3.9e4),
        ];
        let reals = [-0.3, -2.1, -1.3e3, -2.8e4];
        let n = 2 * pairs.len() + reals.len();
        let mut t = DMatrix::<f64>::zeros(n, n);
        for (p, &(a, b)) in pairs.iter().enumerate() {
            let i = 2 * p;
            t[(i, i)] = a;
            t[(i + 1, i + 1)] = a;
            t[(i, i + 1)] = b;
            t[(i + 1, i)] = -b;
        }
        for (r, &l) in reals.iter().enumerate() {
            let i = 2 * pairs.len() + r;
            t[(i, i)] = l;
        }
        for i in 0..n {
            for j in i + 2..n {
                t[(i, j)] = 10.0 * ((i * 7 + j * 3) % 5) as f64 - 20.0;
            }
        }
        let v = DVector::from_fn(n, |i, _| 1.0 + i as f64);
        let q = DMatrix::identity(n, n) - (&v * v.transpose()) * (2.0 / v.norm_squared());
        let d = DVector::from_fn(n, |i, _| 10f64.powi(-6 + (i as i32 * 17) % 18));
        let b = &q * t * q.transpose();
        let a: Vec<Vec<f64>> = (0..n)
            .map(|i| (0..n).map(|j| d[i] * b[(i, j)] / d[j]).collect())
            .collect();
        let modes = eigenvalues(&a);
        assert!(modes.iter().all(|m| m.re < 0.0), "{modes:?}");
        let mut want: Vec<(f64, f64)> = pairs
            .iter()
            .flat_map(|&(a, b)| [(a, -b), (a, b)])
            .chain(reals.iter().map(|&l| (l, 0.0)))
            .collect();
        want.sort_by(|p, q| {
            p.0.hypot(p.1)
                .total_cmp(&q.0.hypot(q.1))
                .then(p.1.total_cmp(&q.1))
        });
        let largest = 2.8e4_f64.hypot(3.9e4);
        for (m, w) in modes.iter().zip(&want) {
            let err = (m.re - w.0).hypot(m.im - w.1);
            assert!(err < 1e-9 * largest, "{m:?} vs {w:?}");
        }
    }
}
