//! The joint-space control law (`controller.md`, "Control law"; `stewart.md`, "Law"; paper
//! section III, eqs. (9)–(15), and section IV.D, eqs. (20)–(21)), written once for any number
//! N of actuators: the 1-dof servo is its N = 1 case, the Stewart platform its N = 6 case.
//!
//! Force demand (eq. 15/21, vectors over the actuators), from the controller's own model of
//! the plant: `F = M(q)·(a_ref + K_v·ė + K_p·e) + V(q, q̇) + G(q) + F_fr(q̇)`, and each
//! actuator's current by the four-quadrant inversion of its valve.
//!
//! Four-quadrant inversion of the valve's steady-state flow model (eqs. 11–14, 20). For
//! `v_f ≥ 0` (extending, P→A and B→T open, conductance K_1·i) the orifice law gives
//! `p_1 = p_s − A_1²v_f²/(K_1 i)²`, `p_2 = p_T + A_2²v_f²/(K_1 i)²` (eq. 11), so
//! `A_1 p_1 − A_2 p_2 = p_s A_1 − p_T A_2 − S_3·v_f²/(K_1 i)²` with `S_3 = A_1³ + A_2³` (eq. 12);
//! for `v_f < 0` (P→B, A→T) likewise `A_1 p_1 − A_2 p_2 = p_T A_1 − p_s A_2 + S_3·v_f²/(K_1 i)²`.
//! Solving for i with `D` the force margin of the quadrant:
//!
//! ```text
//! v_f ≥ 0:  D = p_s·A_1 − p_T·A_2 − F          v_f < 0:  D = F + p_s·A_2 − p_T·A_1
//! i_v = [ v_f·√(S_3/D) − sign(v_f)·K_0·λ ] / K_1          (sign(0) = +1, λ = leakage_compensation)
//! ```

use crate::actuator::friction::friction_force;
use crate::actuator::params::ActuatorParams;
use crate::mechanism::{JointTrajectory, Mechanism};
use nalgebra::{SMatrix, SVector};

/// `D_min = D_MIN_FRACTION·p_s·A_1`: the smallest force margin the inversion uses.
pub const D_MIN_FRACTION: f64 = 1e-3;

/// Which velocity the valve inversion asks the valve to deliver (`flow_velocity`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FlowVelocity {
    /// `v_f = v_p`: eq. (14)/(20) literally (no current at standstill).
    Measured,
    /// `v_f = v_ref + K_v·e + K_p·z`, `z = ∫e dt`: yields the error dynamics of eq. (9).
    Corrected,
}

/// The feedback gains of eq. (10).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gains {
    /// Position gain K_p, 1/s².
    pub k_p: f64,
    /// Velocity gain K_v, 1/s.
    pub k_v: f64,
}

impl Gains {
    /// Eq. (10): `K_p = ω²`, `K_v = 2ζω` from the closed-loop natural frequency ω (rad/s) and
    /// damping ratio ζ.
    pub fn new(omega: f64, zeta: f64) -> Self {
        Gains {
            k_p: omega * omega,
            k_v: 2.0 * zeta * omega,
        }
    }
}

/// The result of the valve inversion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inversion {
    /// The valve current, A (not clamped).
    pub i_v: f64,
    /// `D ≤ D_min`: the force is beyond what the actuator can make; D_min was used.
    pub force_saturated: bool,
    /// `D − D_min` (N): its sign change is where force saturation begins or ends.
    pub margin: f64,
}

/// Inverts the valve's steady-state model (eqs. 11–14, 20, four quadrants): the current at
/// which the valve makes the piston force `force` (N) while delivering the flow velocity `v_f`
/// (m/s). `k_1` is the valve gain K_1; `leakage_compensation` is λ = 1 (the paper's −K_0/K_1
/// offset) or λ = 0.
pub fn valve_current(
    p: &ActuatorParams,
    k_1: f64,
    force: f64,
    v_f: f64,
    leakage_compensation: bool,
) -> Inversion {
    let s_3 = p.A_1 * p.A_1 * p.A_1 + p.A_2 * p.A_2 * p.A_2;
    let (d, sign) = if v_f >= 0.0 {
        (p.p_s * p.A_1 - p.p_T * p.A_2 - force, 1.0)
    } else {
        (force + p.p_s * p.A_2 - p.p_T * p.A_1, -1.0)
    };
    let d_min = D_MIN_FRACTION * p.p_s * p.A_1;
    let force_saturated = d.is_nan() || d <= d_min;
    let margin = d - d_min;
    let d = if force_saturated { d_min } else { d };
    let lambda = if leakage_compensation { 1.0 } else { 0.0 };
    Inversion {
        i_v: (v_f * (s_3 / d).sqrt() - sign * p.K_0 * lambda) / k_1,
        force_saturated,
        margin,
    }
}

/// One step of the integral state of the corrected flow velocity, `z ← z + e·h` (forward
/// Euler on the communication grid, controller.md "Flow velocity").
pub fn advance_integral<const N: usize>(
    z: &SVector<f64, N>,
    e: &SVector<f64, N>,
    h: f64,
) -> SVector<f64, N> {
    SVector::from_fn(|k, _| z[k] + e[k] * h)
}

/// The law's settings (`omega`, `zeta`, `flow_velocity`, `leakage_compensation`, `i_max`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LawSettings {
    /// K_p, K_v of eq. (10).
    pub gains: Gains,
    /// The velocity of the valve inversion.
    pub flow: FlowVelocity,
    /// λ = 1: the paper's −K_0/K_1 offset.
    pub leakage_compensation: bool,
    /// Current limit, A.
    pub i_max: f64,
}

/// What the law computes at one instant, per actuator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LawOutput<const N: usize> {
    /// Valve currents, clamped to ±i_max, A.
    pub i_v: SVector<f64, N>,
    /// The force demand F of eq. (15)/(21), N (output `F_cmd`).
    pub force: SVector<f64, N>,
    /// Position errors `e = x_ref − q`, m.
    pub e: SVector<f64, N>,
    /// Velocity errors `ė = v_ref − q̇`, m/s.
    pub e_dot: SVector<f64, N>,
    /// The flow velocities the inversion used, m/s.
    pub v_f: SVector<f64, N>,
    /// An actuator's force demand was beyond what it can make (D ≤ D_min).
    pub force_saturated: bool,
    /// An actuator's current was clamped to ±i_max.
    pub current_saturated: bool,
    /// The currents before the clamp, A.
    pub i_unclamped: SVector<f64, N>,
    /// Each inversion's `D − D_min` ([`Inversion::margin`]), N.
    pub margins: SVector<f64, N>,
}

impl<const N: usize> LawOutput<N> {
    /// The `saturated` output: force or current saturation of any actuator.
    pub fn saturated(&self) -> bool {
        self.force_saturated || self.current_saturated
    }

    /// The law's switching functions, three per actuator (the event indicators of Model
    /// Exchange): the flow velocity v_f (the inversion's quadrant), `D − D_min` (force
    /// saturation) and `i_max − |i|` before the clamp (current saturation), actuator by
    /// actuator. `z` holds `3·N` values.
    pub fn switching(&self, i_max: f64, z: &mut [f64]) {
        for (k, chunk) in z.chunks_exact_mut(3).take(N).enumerate() {
            chunk[0] = self.v_f[k];
            chunk[1] = self.margins[k];
            chunk[2] = i_max.abs() - self.i_unclamped[k].abs();
        }
    }
}

/// The model-based joint-space law for a mechanism of N identical actuators, built from the
/// controller's own copy of the parameters (which may differ from the plant's true values).
#[derive(Clone, Debug)]
pub struct JointSpaceLaw<const N: usize, M> {
    /// The controller's model of each actuator. K_1 is cached from it: after changing it,
    /// rebuild with [`JointSpaceLaw::new`].
    pub actuator: ActuatorParams,
    /// The controller's model of the mechanism.
    pub mechanism: M,
    k_1: f64,
}

impl<const N: usize, M: Mechanism<N>> JointSpaceLaw<N, M> {
    /// The law for the actuator model `actuator` driving `mechanism`.
    pub fn new(actuator: ActuatorParams, mechanism: M) -> Self {
        JointSpaceLaw {
            k_1: actuator.k_1(),
            actuator,
            mechanism,
        }
    }

    /// The valve gain K_1 of the model.
    pub fn k_1(&self) -> f64 {
        self.k_1
    }

    /// Evaluates the law at one instant from the measured actuator displacements `q` and
    /// velocities `qd`, the joint reference and the error integrals `z`: force demand
    /// (eq. 15/21) from the mechanism's joint-space model, flow velocities, valve inversion
    /// (eq. 14/20, four quadrants), clamp to ±i_max. No allocation. `Err` where the
    /// mechanism cannot be evaluated (the platform's forward kinematics). For finite inputs
    /// and a sane model the result is finite; should a current not be, it is 0 and
    /// `saturated`.
    pub fn evaluate(
        &self,
        data: &mut M::Data,
        settings: &LawSettings,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        reference: &JointTrajectory<N>,
        z: &SVector<f64, N>,
    ) -> Result<LawOutput<N>, String> {
        let Gains { k_p, k_v } = settings.gains;
        let e = reference.x - q;
        let e_dot = reference.v - qd;
        let js = self.mechanism.joint_space(data, q, qd)?;
        let accel = demanded_acceleration(&settings.gains, reference, &e, &e_dot);
        let i_max = settings.i_max.abs();
        let mut out = LawOutput {
            i_v: SVector::zeros(),
            force: SVector::zeros(),
            e,
            e_dot,
            v_f: SVector::zeros(),
            force_saturated: false,
            current_saturated: false,
            i_unclamped: SVector::zeros(),
            margins: SVector::zeros(),
        };
        for k in 0..N {
            // M·accel, row k, summed from its first term (no 0 + …: bit for bit the scalar law).
            let inertial = (1..N).fold(js.m[(k, 0)] * accel[0], |s, j| s + js.m[(k, j)] * accel[j]);
            let force =
                inertial + js.v[k] + js.g[k] + friction_force(&self.actuator, qd[k], js.damping[k]);
            let v_f = match settings.flow {
                FlowVelocity::Measured => qd[k],
                FlowVelocity::Corrected => reference.v[k] + k_v * e[k] + k_p * z[k],
            };
            let inversion = valve_current(
                &self.actuator,
                self.k_1,
                force,
                v_f,
                settings.leakage_compensation,
            );
            let (i_v, clamped) = if !inversion.i_v.is_finite() {
                (0.0, true)
            } else if inversion.i_v.abs() > i_max {
                (i_max.copysign(inversion.i_v), true)
            } else {
                (inversion.i_v, false)
            };
            out.i_v[k] = i_v;
            out.force[k] = force;
            out.v_f[k] = v_f;
            out.force_saturated |= inversion.force_saturated;
            out.current_saturated |= clamped;
            out.i_unclamped[k] = inversion.i_v;
            out.margins[k] = inversion.margin;
        }
        Ok(out)
    }
}

/// The joint acceleration the force demand asks for (eq. 9): `a_ref + K_v·ė + K_p·e`.
fn demanded_acceleration<const N: usize>(
    gains: &Gains,
    reference: &JointTrajectory<N>,
    e: &SVector<f64, N>,
    e_dot: &SVector<f64, N>,
) -> SVector<f64, N> {
    SVector::from_fn(|k, _| reference.a[k] + gains.k_v * e_dot[k] + gains.k_p * e[k])
}

/// The law's partial derivatives at one point ([`JointSpaceLaw::partials`]): each block is
/// `∂(per-actuator quantity)/∂(per-actuator known)`, N × N, row = quantity's actuator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LawPartials<const N: usize> {
    /// ∂i_v/∂q, ∂i_v/∂q̇, ∂i_v/∂z, ∂i_v/∂x_ref, ∂i_v/∂v_ref, ∂i_v/∂a_ref (zero rows where a
    /// current is clamped).
    pub di: [SMatrix<f64, N, N>; 6],
    /// The same of the force demand F (∂F/∂z = 0).
    pub df: [SMatrix<f64, N, N>; 6],
}

/// The blocks of [`LawPartials`]: with respect to q, q̇, z, x_ref, v_ref, a_ref.
pub const WRT_Q: usize = 0;
pub const WRT_QD: usize = 1;
pub const WRT_Z: usize = 2;
pub const WRT_X_REF: usize = 3;
pub const WRT_V_REF: usize = 4;
pub const WRT_A_REF: usize = 5;

use crate::CBRT_EPS;

impl<const N: usize, M: Mechanism<N>> JointSpaceLaw<N, M> {
    /// The partial derivatives of the currents and force demands of [`JointSpaceLaw::evaluate`]
    /// at the same point, for directional derivatives. Analytic through the law (eqs. 10, 14,
    /// 15/21): `F = M·(a_ref + K_v·ė + K_p·e) + V + G + F_fr`, the flow velocity, the
    /// inversion `i = (v_f·√(S_3/D) − sign·K_0·λ)/K_1` with `∂D/∂F = ∓1` (0 where D_min is
    /// used), the clamp (0 where it acts). The mechanism's own dependence on q and q̇ (M, V,
    /// G, the pin damping, with the acceleration held) is taken by one central difference of
    /// the joint-space model per known, as the plant's Jacobian does. The point's quadrants
    /// (sign of v_f) are those of `out`.
    #[allow(clippy::too_many_arguments)]
    pub fn partials(
        &self,
        data: &mut M::Data,
        settings: &LawSettings,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        reference: &JointTrajectory<N>,
        out: &LawOutput<N>,
    ) -> Result<LawPartials<N>, String> {
        let Gains { k_p, k_v } = settings.gains;
        let accel = demanded_acceleration(&settings.gains, reference, &out.e, &out.e_dot);
        let js = self.mechanism.joint_space(data, q, qd)?;
        // The mechanism's part of F with the acceleration held.
        let mut mech =
            |q: &SVector<f64, N>, qd: &SVector<f64, N>| -> Result<SVector<f64, N>, String> {
                let js = self.mechanism.joint_space(data, q, qd)?;
                Ok(SVector::from_fn(|k, _| {
                    (0..N).map(|j| js.m[(k, j)] * accel[j]).sum::<f64>()
                        + js.v[k]
                        + js.g[k]
                        + friction_force(&self.actuator, qd[k], js.damping[k])
                }))
            };
        let stroke = self.actuator.stroke;
        let mut dmech_dq = SMatrix::<f64, N, N>::zeros();
        let mut dmech_dqd = SMatrix::<f64, N, N>::zeros();
        for j in 0..N {
            let h = CBRT_EPS * q[j].abs().max(0.1 * stroke);
            let (mut qp, mut qm) = (*q, *q);
            qp[j] += h;
            qm[j] -= h;
            let d = (mech(&qp, qd)? - mech(&qm, qd)?) / (qp[j] - qm[j]);
            dmech_dq.set_column(j, &d);
            let h = CBRT_EPS * qd[j].abs().max(1e-3);
            let (mut vp, mut vm) = (*qd, *qd);
            vp[j] += h;
            vm[j] -= h;
            let d = (mech(q, &vp)? - mech(q, &vm)?) / (vp[j] - vm[j]);
            dmech_dqd.set_column(j, &d);
        }
        let zero = SMatrix::<f64, N, N>::zeros();
        let eye = SMatrix::<f64, N, N>::identity();
        // F = M·accel + mech(q, q̇): accel = a_ref + K_v·(v_ref − q̇) + K_p·(x_ref − q).
        let df = [
            dmech_dq - js.m * k_p,
            dmech_dqd - js.m * k_v,
            zero,
            js.m * k_p,
            js.m * k_v,
            js.m,
        ];
        // v_f: measured q̇, or v_ref + K_v·e + K_p·z.
        let dvf = match settings.flow {
            FlowVelocity::Measured => [zero, eye, zero, zero, zero, zero],
            FlowVelocity::Corrected => [-eye * k_v, zero, eye * k_p, eye * k_v, eye, zero],
        };
        let p = &self.actuator;
        let s_3 = p.A_1 * p.A_1 * p.A_1 + p.A_2 * p.A_2 * p.A_2;
        let d_min = D_MIN_FRACTION * p.p_s * p.A_1;
        let mut di = [zero; 6];
        for k in 0..N {
            let clamped =
                !out.i_unclamped[k].is_finite() || out.i_unclamped[k].abs() > settings.i_max.abs();
            if clamped {
                continue;
            }
            let v_f = out.v_f[k];
            let d = out.margins[k] + d_min;
            let force_saturated = d.is_nan() || d <= d_min;
            let d = if force_saturated { d_min } else { d };
            let dd_df = match (force_saturated, v_f >= 0.0) {
                (true, _) => 0.0,
                (false, true) => -1.0,
                (false, false) => 1.0,
            };
            let di_dvf = (s_3 / d).sqrt() / self.k_1;
            let di_dd = -0.5 * v_f * s_3.sqrt() * d.powf(-1.5) / self.k_1;
            for w in 0..6 {
                for j in 0..N {
                    di[w][(k, j)] = di_dvf * dvf[w][(k, j)] + di_dd * dd_df * df[w][(k, j)];
                }
            }
        }
        Ok(LawPartials { di, df })
    }
}
