//! The built-in reference generator (`controller.md`, "Reference"): hold, step, quintic
//! minimum-jerk and sine profiles with their exact first and second time derivatives.
//!
//! The numbers are in whatever space `reference_space` names (joint, beam or tip); mapping them
//! to the joint space is [`super::kinematics::to_joint`]'s job.

/// The generator's profile (`reference` minus `external`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Profile {
    /// Constant `x_start`.
    Hold,
    /// `x_start` before `t_start`, `x_end` from `t_start` on.
    Step,
    /// Minimum-jerk point-to-point motion from `x_start` to `x_end` over `duration`.
    Quintic,
    /// `x_start` before `t_start`, then `x_start + amplitude·sin(2π·frequency·(t − t_start))`.
    Sine,
}

/// The generator's parameters (controller.md names and defaults).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferenceParams {
    /// Start time of the step, quintic or sine, s.
    pub t_start: f64,
    /// Duration of the quintic, s.
    pub duration: f64,
    /// Initial (and hold) value.
    pub x_start: f64,
    /// Final value of the step and the quintic.
    pub x_end: f64,
    /// Amplitude of the sine.
    pub amplitude: f64,
    /// Frequency of the sine, Hz.
    pub frequency: f64,
}

impl Default for ReferenceParams {
    fn default() -> Self {
        ReferenceParams {
            t_start: 0.1,
            duration: 0.5,
            x_start: 0.10,
            x_end: 0.20,
            amplitude: 0.05,
            frequency: 1.0,
        }
    }
}

impl ReferenceParams {
    /// Checks the parameters: all finite, `duration > 0`, `frequency ≥ 0`.
    /// On failure returns the offending parameter's name and a message.
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        let all = [
            ("t_start", self.t_start),
            ("duration", self.duration),
            ("x_start", self.x_start),
            ("x_end", self.x_end),
            ("amplitude", self.amplitude),
            ("frequency", self.frequency),
        ];
        for (name, value) in all {
            if !value.is_finite() {
                return Err((name, format!("{name} must be finite, got {value}")));
            }
        }
        if self.duration <= 0.0 {
            return Err((
                "duration",
                format!("duration must be > 0, got {}", self.duration),
            ));
        }
        if self.frequency < 0.0 {
            return Err((
                "frequency",
                format!("frequency must be >= 0, got {}", self.frequency),
            ));
        }
        Ok(())
    }
}

/// A desired trajectory sample: position, velocity, acceleration (x_ref, v_ref, a_ref).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Trajectory {
    /// Position.
    pub x: f64,
    /// Its first time derivative.
    pub v: f64,
    /// Its second time derivative.
    pub a: f64,
}

impl Trajectory {
    /// A constant position (v = a = 0).
    pub fn at_rest(x: f64) -> Self {
        Trajectory { x, v: 0.0, a: 0.0 }
    }

    /// All three components finite.
    pub fn is_finite(&self) -> bool {
        self.x.is_finite() && self.v.is_finite() && self.a.is_finite()
    }
}

/// Evaluates `profile` at time `t` (controller.md's table).
///
/// Quintic: `s = (t − t_start)/duration`, `x = x_start + Δ·(10s³ − 15s⁴ + 6s⁵)`,
/// `v = Δ·(30s² − 60s³ + 30s⁴)/duration`, `a = Δ·(60s − 180s² + 120s³)/duration²`,
/// constant (x_start or x_end, v = a = 0) outside `0 ≤ s ≤ 1`. A non-positive duration (which
/// [`ReferenceParams::validate`] rejects) degrades to the step, so the result stays finite.
pub fn evaluate(profile: Profile, p: &ReferenceParams, t: f64) -> Trajectory {
    let tau = t - p.t_start;
    match profile {
        Profile::Hold => Trajectory::at_rest(p.x_start),
        Profile::Step => step(p, tau),
        Profile::Quintic => {
            if p.duration.is_nan() || p.duration <= 0.0 {
                return step(p, tau);
            }
            let s = tau / p.duration;
            if s <= 0.0 {
                Trajectory::at_rest(p.x_start)
            } else if s >= 1.0 {
                Trajectory::at_rest(p.x_end)
            } else {
                let dx = p.x_end - p.x_start;
                let s2 = s * s;
                let s3 = s2 * s;
                Trajectory {
                    x: p.x_start + dx * s3 * (10.0 + s * (-15.0 + 6.0 * s)),
                    v: dx * s2 * (30.0 + s * (-60.0 + 30.0 * s)) / p.duration,
                    a: dx * s * (60.0 + s * (-180.0 + 120.0 * s)) / (p.duration * p.duration),
                }
            }
        }
        Profile::Sine => {
            if tau < 0.0 {
                Trajectory::at_rest(p.x_start)
            } else {
                let w = 2.0 * std::f64::consts::PI * p.frequency;
                let (sin, cos) = (w * tau).sin_cos();
                Trajectory {
                    x: p.x_start + p.amplitude * sin,
                    v: p.amplitude * w * cos,
                    a: -p.amplitude * w * w * sin,
                }
            }
        }
    }
}

/// The times where the reference or one of its first two derivatives jumps (the time events
/// of Model Exchange): the step's and the sine's start, the quintic's start and end (where
/// its jerk jumps). Hold has none.
pub fn corners(profile: Profile, p: &ReferenceParams) -> [Option<f64>; 2] {
    match profile {
        Profile::Hold => [None, None],
        Profile::Step | Profile::Sine => [Some(p.t_start), None],
        Profile::Quintic => [Some(p.t_start), Some(p.t_start + p.duration)],
    }
}

/// The first corner ([`corners`]) strictly after `t`.
pub fn next_corner(profile: Profile, p: &ReferenceParams, t: f64) -> Option<f64> {
    corners(profile, p)
        .into_iter()
        .flatten()
        .filter(|&c| c > t)
        .reduce(f64::min)
}

/// `x_start` before the start time, `x_end` from it on.
fn step(p: &ReferenceParams, tau: f64) -> Trajectory {
    Trajectory::at_rest(if tau < 0.0 { p.x_start } else { p.x_end })
}
