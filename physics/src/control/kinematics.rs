//! Inverse kinematics of the one-dof mechanism (`controller.md`, "Reference"; `plant.md`, "The
//! one-dof mechanism"): maps a desired trajectory in the beam angle φ or the tip height
//! `y = r_3·sin φ` to the piston displacement x_p (the paper's "desired Cartesian trajectories
//! yield desired actuator trajectories", section III).
//!
//! With the rod eye `C(φ) = R(φ)·c`, `d = C − b` and the pin-to-pin length `L = |d|`:
//!
//! ```text
//! x_p(φ)   = L − L_0
//! L·L'     = −b·C'  = b_x·C_y − b_y·C_x           (C' = (−C_y, C_x), since |C|² is constant)
//! L'² + L·L'' = −b·C'' = b·C                        (C'' = −C)
//! ⇒ dx_p/dφ = (b_x·C_y − b_y·C_x)/L,   d²x_p/dφ² = (b·C − (dx_p/dφ)²)/L
//! φ(y) = asin(y/r_3),  dφ/dy = (r_3² − y²)^(−1/2),  d²φ/dy² = y·(r_3² − y²)^(−3/2)
//! ```
//!
//! and time derivatives by the chain rule: `v_out = f'·v_in`, `a_out = f''·v_in² + f'·a_in`.
//!
//! The forward kinematics of plant.md (`φ = γ_b − γ_c + acos(…)`) is the branch on which C lies
//! counter-clockwise of b, i.e. `b_x·C_y − b_y·C_x ≥ 0`, i.e. `dx_p/dφ ≥ 0`; a beam angle with
//! `dx_p/dφ ≤ 0` is outside the mechanism's working range and is rejected.

use super::reference::Trajectory;
use crate::mechanism::beam::Beam;

/// The coordinates a reference is given in (`reference_space`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Space {
    /// Piston displacement x_p, m.
    Joint,
    /// Beam angle φ, rad.
    Beam,
    /// Load (tip) height y = r_3·sin φ, m.
    Tip,
}

/// A scalar map and its first two derivatives at one point: `(f, f', f'')`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MapJet {
    /// The value f.
    pub f: f64,
    /// The first derivative f'.
    pub df: f64,
    /// The second derivative f''.
    pub ddf: f64,
}

impl MapJet {
    /// Chain rule: the trajectory of `f(u(t))` from that of `u(t)`.
    pub fn compose(&self, u: Trajectory) -> Trajectory {
        Trajectory {
            x: self.f,
            v: self.df * u.v,
            a: self.ddf * u.v * u.v + self.df * u.a,
        }
    }
}

/// `x_p(φ) = |R(φ)·c − b| − l_0` with its first and second derivatives in φ, for base eye `b`
/// and rod eye `c` (beam coordinates) of plant.md. Returns `None` if `L` vanishes or the
/// result is not finite.
pub fn joint_map(b: [f64; 2], c: [f64; 2], l_0: f64, phi: f64) -> Option<MapJet> {
    let (sin, cos) = phi.sin_cos();
    let cx = cos * c[0] - sin * c[1];
    let cy = sin * c[0] + cos * c[1];
    let l = (cx - b[0]).hypot(cy - b[1]);
    if l.is_nan() || l <= 0.0 {
        return None;
    }
    let df = (b[0] * cy - b[1] * cx) / l;
    let ddf = (b[0] * cx + b[1] * cy - df * df) / l;
    let jet = MapJet {
        f: l - l_0,
        df,
        ddf,
    };
    (jet.f.is_finite() && df.is_finite() && ddf.is_finite()).then_some(jet)
}

/// `φ(y) = asin(y/r_3)` with its first and second derivatives in y; `None` unless `|y| < r_3`.
pub fn beam_angle_map(r_3: f64, y: f64) -> Option<MapJet> {
    if !(r_3 > 0.0 && r_3.is_finite() && y.is_finite() && y.abs() < r_3) {
        return None;
    }
    let q = r_3 * r_3 - y * y;
    if q.is_nan() || q <= 0.0 {
        return None;
    }
    let df = 1.0 / q.sqrt();
    Some(MapJet {
        f: (y / r_3).asin(),
        df,
        ddf: y * df * df * df,
    })
}

/// The pin-to-pin length at x_p = 0 from the mechanism's own law of cosines,
/// `L_0² = |b|² + |c|² − 2|b||c|·cos α(0)`, so that the inverse is exactly its inverse.
fn pin_length_at_zero(mech: &Beam) -> f64 {
    let (b, c) = (mech.base_eye(), mech.rod_eye());
    let (b_norm, c_norm) = (b[0].hypot(b[1]), c[0].hypot(c[1]));
    (b_norm * b_norm + c_norm * c_norm - 2.0 * b_norm * c_norm * mech.cos_alpha(0.0))
        .max(0.0)
        .sqrt()
}

/// The piston displacement for beam angle φ, `x_p = |R(φ)·c − b| − L_0` (NaN only for a
/// degenerate geometry or a non-finite φ).
pub fn joint_from_beam_angle(mech: &Beam, phi: f64) -> f64 {
    joint_map(
        mech.base_eye(),
        mech.rod_eye(),
        pin_length_at_zero(mech),
        phi,
    )
    .map_or(f64::NAN, |jet| jet.f)
}

/// Maps a task-space trajectory (in `space`) to the joint space (x_p, v_p, a_p).
///
/// Errors: a non-finite input, `|y| ≥ r_3` in `Tip`, or a beam angle outside the working
/// branch of the mechanism (`dx_p/dφ ≤ 0`, where the forward kinematics is singular or does
/// not reach). Never returns NaN.
pub fn to_joint(
    mech: &Beam,
    r_3: f64,
    space: Space,
    task: Trajectory,
) -> Result<Trajectory, String> {
    if !task.is_finite() {
        return Err(format!("reference is not finite: {task:?}"));
    }
    let beam = match space {
        Space::Joint => return Ok(task),
        Space::Beam => task,
        Space::Tip => beam_angle_map(r_3, task.x)
            .ok_or_else(|| {
                format!(
                    "tip height {} m is out of reach of the beam (|y| must be < r_3 = {} m)",
                    task.x, r_3
                )
            })?
            .compose(task),
    };
    let jet = joint_map(
        mech.base_eye(),
        mech.rod_eye(),
        pin_length_at_zero(mech),
        beam.x,
    )
    .ok_or_else(|| format!("beam angle {} rad has no piston displacement", beam.x))?;
    if jet.df.is_nan() || jet.df <= 0.0 {
        return Err(format!(
            "beam angle {} rad is outside the mechanism's working range (dx_p/dphi = {})",
            beam.x, jet.df
        ));
    }
    let joint = jet.compose(beam);
    if joint.is_finite() {
        Ok(joint)
    } else {
        Err(format!(
            "the joint-space reference is not finite for {task:?} in {space:?}"
        ))
    }
}
