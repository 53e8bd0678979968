//! The one-dof beam mechanism of Fig. 3 as reconstructed in `plant.md` ("The one-dof
//! mechanism", paper eq. 16): its parameters, kinematics φ(x_p), θ(x_p) with analytic
//! derivatives, and the joint-space terms M, V, G.
//!
//! # Derivation (′ = d/dx_p, L = L_0 + x_p)
//!
//! Law of cosines: `cos α = u = (|b|² + |c|² − L²) / (2|b||c|)`, `φ = γ_b − γ_c + α`.
//! With `z = |b||c|·sin α` (= `b × C`, the cross product `b_x C_y − b_y C_x`):
//!
//! * `u′ = −L/(|b||c|)`, so `φ′ = α′ = −u′/sin α = L/z`;
//! * `z′ = |b||c|·cos α·φ′`, so `φ″ = (z − L·z′)/z² = 1/z − φ′²·cot α`.
//!
//! Rod eye `C = R(φ)c`, cylinder axis `d = C − b`, `θ = atan2(d_y, d_x)`. Since
//! `C′ = φ′·(−C_y, C_x)`, with `w = d·C = |c|² − b·C`:
//!
//! * `θ′ = (d_x d_y′ − d_y d_x′)/|d|² = φ′·w/|d|²`;
//! * `w′ = φ′·z`, `(|d|²)′ = 2φ′·z`, so `θ″ = (φ″·w + φ′²·z)/|d|² − 2φ′²·w·z/|d|⁴`.
//!
//! cos φ and sin φ come from `cos α = u`, `sin α = √(1 − u²)` and the precomputed angle
//! `γ_b − γ_c` (no trigonometric call); only φ and θ themselves need `acos`/`atan2`.
//! Outside the assemblable range (`|u| > 1`, far beyond the end stops) u is clamped,
//! `sin α` floored at [`SIN_ALPHA_MIN`] and L bounded to `[0, 2(|b| + |c|)]`, so every result
//! stays finite for any finite x_p (and is meaningless there).

use super::{JointSpace, Mechanism};
use crate::param_table::{refuse, ParamError};
use nalgebra::{SMatrix, SVector};

/// The beam mechanism's parameters (`plant.md` "Parameters"), SI units.
#[allow(non_snake_case)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BeamParams {
    /// Hinge A to rod eye C, along the beam, m.
    pub r_1: f64,
    /// Rod eye C below the beam axis, m.
    pub r_2: f64,
    /// Hinge A to the load, m.
    pub r_3: f64,
    /// Cylinder pin-to-pin length at x_p = 0, m.
    pub L_0: f64,
    /// Beam inertia about A (I_b + m_b·a_b²), kg·m².
    pub J_beam: f64,
    /// Cylinder inertia about B, kg·m².
    pub J_cyl: f64,
    /// Load mass at r_3, kg.
    pub m_load: f64,
    /// Piston mass, kg.
    pub m_p: f64,
    /// Beam first mass moment about A (m_b·a_b), kg·m.
    pub beam_moment: f64,
    /// Cylinder first mass moment about B, kg·m.
    pub cyl_moment: f64,
    /// Viscous friction of the pin joints, N·m·s.
    pub b_pin: f64,
    /// Gravity, m/s².
    pub g: f64,
}

impl Default for BeamParams {
    fn default() -> Self {
        BeamParams {
            r_1: 1.04,
            r_2: 0.08,
            r_3: 1.64,
            L_0: 0.55,
            J_beam: 11.93,
            J_cyl: 61.15,
            m_load: 60.0,
            m_p: 5.0,
            beam_moment: 10.91,
            cyl_moment: 0.0,
            b_pin: 1.44e-7,
            g: 9.81,
        }
    }
}

crate::param_fields! {
    /// Every beam parameter, in `plant.md`'s order.
    pub const BEAM_FIELDS: BeamParams {
        r_1: "m", Some("mm"), "Hinge A to rod eye C, along the beam";
        r_2: "m", Some("mm"), "Rod eye C below the beam axis";
        r_3: "m", Some("mm"), "Hinge A to the load";
        L_0: "m", Some("mm"), "Cylinder pin-to-pin length at x_p = 0";
        J_beam: "kg.m2", None, "Beam inertia about A";
        J_cyl: "kg.m2", None, "Cylinder inertia about B";
        m_load: "kg", None, "Load mass at r_3";
        m_p: "kg", None, "Piston mass";
        beam_moment: "kg.m", None, "First mass moment of the beam about A";
        cyl_moment: "kg.m", None, "First mass moment of the cylinder about B";
        b_pin: "N.m.s", None, "Viscous friction of the pin joints";
        g: "m/s2", None, "Gravity";
    }
}

impl BeamParams {
    /// Parameters that must be strictly positive: the lengths r_1 and L_0 and the piston mass
    /// (keeps M > 0).
    pub const POSITIVE: [&'static str; 3] = ["r_1", "L_0", "m_p"];

    /// Parameters that must not be negative: inertias and masses, the load lever r_3, the pin
    /// friction.
    pub const NON_NEGATIVE: [&'static str; 5] = ["b_pin", "J_beam", "J_cyl", "m_load", "r_3"];

    /// Checks the parameters for a cylinder of stroke `stroke`: everything finite;
    /// [`Self::POSITIVE`] > 0; [`Self::NON_NEGATIVE`] ≥ 0; and the mechanism assemblable over
    /// the whole stroke (`|cos α| < 1` at x_p = 0 and at x_p = stroke in the law of cosines of
    /// `plant.md`; cos α is monotone in x_p; it always assembles at mid-stroke, so a failure is
    /// reported against `stroke`). r_2, beam_moment, cyl_moment and g may have either sign.
    pub fn validate(&self, stroke: f64) -> Result<(), ParamError> {
        crate::param_table::check_ranges(self, BEAM_FIELDS, &Self::POSITIVE, &Self::NON_NEGATIVE)?;
        // Law of cosines of plant.md with b = (r_1, −r_2 − (L_0 + stroke/2)), c = (r_1, −r_2).
        let b_y = -self.r_2 - (self.L_0 + 0.5 * stroke);
        let bb = self.r_1 * self.r_1 + b_y * b_y;
        let cc = self.r_1 * self.r_1 + self.r_2 * self.r_2;
        let two_bc = 2.0 * (bb * cc).sqrt();
        let lim = 1.0 - 1e-9;
        for (end, l) in [("x_p = 0", self.L_0), ("x_p = stroke", self.L_0 + stroke)] {
            let u = (bb + cc - l * l) / two_bc;
            if u.abs() >= lim {
                return refuse(
                    "stroke",
                    format!(
                        "the mechanism cannot be assembled at {end}: pin-to-pin length {l} m \
                         outside (|b| - |c|, |b| + |c|) = ({}, {}) m (stroke too long for \
                         r_1, r_2, L_0)",
                        bb.sqrt() - cc.sqrt(),
                        bb.sqrt() + cc.sqrt()
                    ),
                );
            }
        }
        Ok(())
    }
}

/// Floor of `sin α` (the mechanism is singular where the triangle A-B-C is flat).
pub const SIN_ALPHA_MIN: f64 = 1e-9;

/// φ, θ and their first two derivatives with respect to x_p (rad, rad/m, rad/m²).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Kinematics {
    /// Beam angle φ, from the horizontal, counter-clockwise, rad.
    pub phi: f64,
    /// φ′ = dφ/dx_p, rad/m.
    pub dphi: f64,
    /// φ″ = d²φ/dx_p², rad/m².
    pub ddphi: f64,
    /// Cylinder axis angle θ (B→C), rad.
    pub theta: f64,
    /// θ′, rad/m.
    pub dtheta: f64,
    /// θ″, rad/m².
    pub ddtheta: f64,
}

/// The terms of eq. (16) at one x_p: `M(x_p)·a + v_coeff·v_p² + G(x_p) + F_fr = F_p`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dynamics {
    /// Kinematics at this x_p.
    pub kin: Kinematics,
    /// Apparent mass `M = J_A·φ′² + J_cyl·θ′² + m_p`, kg.
    pub m: f64,
    /// `V/v_p² = J_A·φ′·φ″ + J_cyl·θ′·θ″` (= ½·M′), kg/m.
    pub v_coeff: f64,
    /// Gravity term `G = g·[(beam_moment + m_load·r_3)·cos φ·φ′ + cyl_moment·cos θ·θ′]`, N.
    pub g: f64,
}

/// The lean subset of [`Dynamics`] that the equations of motion need (no acos/atan2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MassTerms {
    /// M(x_p), kg.
    pub m: f64,
    /// V/v_p², kg/m.
    pub v_coeff: f64,
    /// G(x_p), N.
    pub g: f64,
    /// φ′, rad/m (for the pin friction `b_pin·φ′²·v_p`).
    pub dphi: f64,
}

/// Precomputed geometry and inertia of the mechanism (`plant.md` "The one-dof mechanism").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Beam {
    /// Base eye B in ground coordinates, `(r_1, −r_2 − (L_0 + stroke/2))`, m.
    b: [f64; 2],
    /// Rod eye C in beam coordinates, `(r_1, −r_2)`, m.
    c: [f64; 2],
    /// |b|, m.
    b_norm: f64,
    /// |c|, m.
    c_norm: f64,
    /// γ_b = atan2(b), rad.
    gamma_b: f64,
    /// γ_c = atan2(c), rad.
    gamma_c: f64,
    /// cos(γ_b − γ_c).
    cos_d: f64,
    /// sin(γ_b − γ_c).
    sin_d: f64,
    /// |b|² + |c|², m².
    bb_cc: f64,
    /// |b|·|c|, m².
    bc: f64,
    /// |c|², m².
    cc: f64,
    /// L_0, m.
    l_0: f64,
    /// Bound of the pin-to-pin length used in the kinematics, 2·(|b| + |c|), m.
    l_max: f64,
    /// J_A = J_beam + m_load·r_3², kg·m².
    j_a: f64,
    /// J_cyl, kg·m².
    j_cyl: f64,
    /// m_p, kg.
    m_p: f64,
    /// g·(beam_moment + m_load·r_3), N·m.
    g_beam: f64,
    /// g·cyl_moment, N·m.
    g_cyl: f64,
    /// b_pin, N·m·s.
    b_pin: f64,
    /// The cylinder's stroke, m.
    stroke: f64,
}

/// Intermediate geometry at one x_p shared by the public evaluators.
struct Core {
    /// cos α = u (clamped).
    u: f64,
    cos_phi: f64,
    sin_phi: f64,
    d_x: f64,
    d_y: f64,
    /// |d|² (= L² where assemblable), floored.
    d2: f64,
    dphi: f64,
    ddphi: f64,
    dtheta: f64,
    ddtheta: f64,
}

impl Beam {
    /// Precompute the geometry from the parameters, for a cylinder of stroke `stroke`.
    pub fn new(p: &BeamParams, stroke: f64) -> Self {
        let b = [p.r_1, -p.r_2 - (p.L_0 + 0.5 * stroke)];
        let c = [p.r_1, -p.r_2];
        let b_norm = b[0].hypot(b[1]);
        let c_norm = c[0].hypot(c[1]);
        let gamma_b = b[1].atan2(b[0]);
        let gamma_c = c[1].atan2(c[0]);
        let (sin_d, cos_d) = (gamma_b - gamma_c).sin_cos();
        Beam {
            b,
            c,
            b_norm,
            c_norm,
            gamma_b,
            gamma_c,
            cos_d,
            sin_d,
            bb_cc: b_norm * b_norm + c_norm * c_norm,
            bc: b_norm * c_norm,
            cc: c_norm * c_norm,
            l_0: p.L_0,
            l_max: 2.0 * (b_norm + c_norm),
            j_a: (p.m_load * (p.r_3 * p.r_3) + p.J_beam),
            j_cyl: p.J_cyl,
            m_p: p.m_p,
            g_beam: p.g * (p.m_load * p.r_3 + p.beam_moment),
            g_cyl: p.g * p.cyl_moment,
            b_pin: p.b_pin,
            stroke,
        }
    }

    /// The pin joints' viscous friction reflected to the piston, `b_pin·φ′²` (N·s/m), at
    /// slope `dphi` = φ′.
    #[inline]
    pub fn pin_damping(&self, dphi: f64) -> f64 {
        self.b_pin * (dphi * dphi)
    }

    /// Base eye B, ground coordinates (origin at the beam hinge A), m.
    pub fn base_eye(&self) -> [f64; 2] {
        self.b
    }

    /// Rod eye C in beam coordinates, m.
    pub fn rod_eye(&self) -> [f64; 2] {
        self.c
    }

    /// `cos α = (|b|² + |c|² − L²)/(2|b||c|)` unclamped: the mechanism can be assembled at
    /// x_p iff it lies in (−1, 1).
    pub fn cos_alpha(&self, x_p: f64) -> f64 {
        let l = self.l_0 + x_p;
        (self.bb_cc - l * l) / (2.0 * self.bc)
    }

    #[inline]
    fn core(&self, x_p: f64) -> Core {
        // Beyond 0 ≤ L ≤ |b| + |c| the triangle cannot close anyway; bounding L keeps φ′ finite
        // for any finite x_p.
        let l = (self.l_0 + x_p).clamp(0.0, self.l_max);
        let u = ((self.bb_cc - l * l) / (2.0 * self.bc)).clamp(-1.0, 1.0);
        let sin_a = (1.0 - u * u).sqrt().max(SIN_ALPHA_MIN);
        // φ = (γ_b − γ_c) + α
        let cos_phi = self.cos_d * u - self.sin_d * sin_a;
        let sin_phi = self.sin_d * u + self.cos_d * sin_a;
        let [c_x, c_y] = self.c;
        let [b_x, b_y] = self.b;
        let cap_x = cos_phi * c_x - sin_phi * c_y;
        let cap_y = sin_phi * c_x + cos_phi * c_y;
        let d_x = cap_x - b_x;
        let d_y = cap_y - b_y;
        let d2 = (d_x * d_x + d_y * d_y).max(f64::MIN_POSITIVE);
        let z = self.bc * sin_a;
        let dphi = l / z;
        let ddphi = 1.0 / z - dphi * dphi * u / sin_a;
        let w = self.cc - (b_x * cap_x + b_y * cap_y);
        let dtheta = dphi * w / d2;
        let dphi2 = dphi * dphi;
        let ddtheta = (ddphi * w + dphi2 * z) / d2 - 2.0 * dphi2 * w * z / (d2 * d2);
        Core {
            u,
            cos_phi,
            sin_phi,
            d_x,
            d_y,
            d2,
            dphi,
            ddphi,
            dtheta,
            ddtheta,
        }
    }

    /// φ, θ and their derivatives at piston displacement `x_p` (module doc for the formulas).
    pub fn kinematics(&self, x_p: f64) -> Kinematics {
        let k = self.core(x_p);
        kin_of(self, &k)
    }

    /// M, V/v_p², G at `x_p` (`plant.md`), with the kinematics.
    pub fn dynamics(&self, x_p: f64) -> Dynamics {
        let k = self.core(x_p);
        let t = self.terms(&k);
        Dynamics {
            kin: kin_of(self, &k),
            m: t.m,
            v_coeff: t.v_coeff,
            g: t.g,
        }
    }

    /// M, V/v_p², G and φ′ without the inverse trigonometric calls (for the equations of
    /// motion, evaluated at every right-hand-side call).
    #[inline]
    pub fn mass_terms(&self, x_p: f64) -> MassTerms {
        let k = self.core(x_p);
        self.terms(&k)
    }

    /// Beam angle φ(x_p) and its sine (for `y_tip = r_3·sin φ`).
    pub fn phi_sin_phi(&self, x_p: f64) -> (f64, f64) {
        let (phi, sin_phi, _) = self.pose(x_p);
        (phi, sin_phi)
    }

    /// φ(x_p), sin φ and φ′ from one evaluation (the plant's outputs need all three).
    pub fn pose(&self, x_p: f64) -> (f64, f64, f64) {
        let k = self.core(x_p);
        (self.gamma_b - self.gamma_c + k.u.acos(), k.sin_phi, k.dphi)
    }

    #[inline]
    fn terms(&self, k: &Core) -> MassTerms {
        let m = self.j_a * (k.dphi * k.dphi) + (self.j_cyl * (k.dtheta * k.dtheta) + self.m_p);
        let v_coeff = self.j_a * (k.dphi * k.ddphi) + self.j_cyl * k.dtheta * k.ddtheta;
        let cos_theta = k.d_x / k.d2.sqrt();
        let g = self.g_beam * (k.cos_phi * k.dphi) + self.g_cyl * cos_theta * k.dtheta;
        MassTerms {
            m,
            v_coeff,
            g,
            dphi: k.dphi,
        }
    }
}

#[inline]
fn kin_of(m: &Beam, k: &Core) -> Kinematics {
    Kinematics {
        phi: m.gamma_b - m.gamma_c + k.u.acos(),
        dphi: k.dphi,
        ddphi: k.ddphi,
        theta: k.d_y.atan2(k.d_x),
        dtheta: k.dtheta,
        ddtheta: k.ddtheta,
    }
}

/// The beam as the one-actuator mechanism of the joint-space law: q = x_p, evaluated at x_p
/// clamped to `[0, stroke]` (the mechanism is defined only there; beyond it the end stops
/// act).
impl Mechanism<1> for Beam {
    type Data = ();

    fn joint_space(
        &self,
        _data: &mut (),
        q: &SVector<f64, 1>,
        qd: &SVector<f64, 1>,
    ) -> Result<JointSpace<1>, String> {
        let d = self.dynamics(q[0].max(0.0).min(self.stroke));
        let v_p = qd[0];
        Ok(JointSpace {
            m: SMatrix::<f64, 1, 1>::new(d.m),
            v: SVector::<f64, 1>::new(d.v_coeff * v_p * v_p),
            g: SVector::<f64, 1>::new(d.g),
            damping: SVector::<f64, 1>::new(self.pin_damping(d.kin.dphi)),
        })
    }
}
