//! The 6-6 Stewart–Gough platform (`stewart.md` "Geometry", "Plant", "Controller"): its
//! parameters, inverse kinematics, leg Jacobian and `J̇t`, forward kinematics by Newton, the
//! rigid body's equations of motion and its joint-space model.
//!
//! # Frames and conventions
//!
//! Base frame z up, gravity −g·ẑ, base joints `a_k` at z = 0. The platform frame's origin is
//! the centre of mass; its joints `b_k` lie at z = −h_c. `R` maps platform to base
//! coordinates; the reported orientation is `R = Rz(yaw)·Ry(pitch)·Rx(roll)`. A pose as the
//! FMUs take and give it is the displacement from home: x, y, z of the centre of mass from
//! `(0, 0, z_home)` and roll, pitch, yaw. The twist `t = (v, ω)` has ω in the base frame.
//!
//! # Leg kinematics
//!
//! `d_k = p + R·b_k − a_k`, `l_k = |d_k|`, `n_k = d_k/l_k`, `x_k = l_k − l_0`;
//! `ẋ = J·t` with row k of J `[n_kᵀ, ((R·b_k) × n_k)ᵀ]`;
//! `(J̇t)_k = n_k·(ω × (ω × R·b_k)) + (|v_bk|² − (n_k·v_bk)²)/l_k`, `v_bk = v + ω × R·b_k`.
//!
//! # Joint-space model (paper section III)
//!
//! With `M_x = diag(m·I₃, I_w)`, `I_w = R·I_b·Rᵀ`, `c = (0, ω × I_w·ω)`,
//! `g_x = (0, 0, m·g, 0, 0, 0)`: `M_x·ṫ + c + g_x = Jᵀ·f` for the leg forces f, and with
//! `ṫ = J⁻¹(ẍ − J̇t)`: `M(q) = J⁻ᵀM_xJ⁻¹`, `V = J⁻ᵀ(c − M_xJ⁻¹J̇t)`, `G = J⁻ᵀg_x`.

use super::{JointSpace, JointTrajectory, Mechanism};
use crate::param_table::{refuse, ParamError};
use nalgebra::{Matrix3, Matrix6, SMatrix, SVector, Vector3, Vector4, Vector6};

/// Number of legs.
pub const LEGS: usize = 6;

/// The platform's parameters (`stewart.md` "Plant"), SI units, angles in rad.
#[allow(non_snake_case)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlatformParams {
    /// Base joint circle radius, m.
    pub r_a: f64,
    /// Platform joint circle radius, m.
    pub r_b: f64,
    /// Half-separation of each base joint pair, rad.
    pub beta_a: f64,
    /// Half-separation of each platform joint pair, rad.
    pub beta_b: f64,
    /// Centre of mass above the platform joint plane, m.
    pub h_c: f64,
    /// Leg length (joint to joint) at x_k = 0, m.
    pub l_0: f64,
    /// Platform mass with payload and rods, kg.
    pub m_pl: f64,
    /// Principal inertia about the centre of mass, platform x axis, kg·m².
    pub I_xx: f64,
    /// Principal inertia, platform y axis, kg·m².
    pub I_yy: f64,
    /// Principal inertia, platform z axis, kg·m².
    pub I_zz: f64,
    /// Gravity, m/s².
    pub g: f64,
}

impl Default for PlatformParams {
    fn default() -> Self {
        PlatformParams {
            r_a: 0.80,
            r_b: 0.50,
            beta_a: 12f64.to_radians(),
            beta_b: 12f64.to_radians(),
            h_c: 0.10,
            l_0: 1.00,
            m_pl: 250.0,
            I_xx: 25.0,
            I_yy: 25.0,
            I_zz: 40.0,
            g: 9.81,
        }
    }
}

crate::param_fields! {
    /// Every platform parameter, in `stewart.md`'s order.
    pub const PLATFORM_FIELDS: PlatformParams {
        r_a: "m", Some("mm"), "Base joint circle radius";
        r_b: "m", Some("mm"), "Platform joint circle radius";
        beta_a: "rad", Some("deg"), "Half-separation of each base joint pair";
        beta_b: "rad", Some("deg"), "Half-separation of each platform joint pair";
        h_c: "m", Some("mm"), "Centre of mass above the platform joint plane";
        l_0: "m", Some("mm"), "Leg length (joint to joint) at x_k = 0";
        m_pl: "kg", None, "Platform mass with payload and rods";
        I_xx: "kg.m2", None, "Principal inertia about the centre of mass, platform x axis";
        I_yy: "kg.m2", None, "Principal inertia about the centre of mass, platform y axis";
        I_zz: "kg.m2", None, "Principal inertia about the centre of mass, platform z axis";
        g: "m/s2", None, "Gravity";
    }
}

/// Largest condition number (2-norm, SI) of J at which a pose counts as inside the
/// workspace; beyond it the platform is near a singularity.
pub const COND_MAX: f64 = 1e6;

impl PlatformParams {
    /// Checks the parameters for legs of stroke `stroke`: everything finite; r_a, r_b, l_0,
    /// m_pl and the inertias > 0; each joint pair's half-separation within (0°, 60°) (the
    /// pairs neither coincide nor overlap their neighbours); the home pose exists (a
    /// mid-stroke leg outreaches the joints' horizontal span) and is not singular.
    pub fn validate(&self, stroke: f64) -> Result<(), ParamError> {
        crate::param_table::check_ranges(
            self,
            PLATFORM_FIELDS,
            &["r_a", "r_b", "l_0", "m_pl", "I_xx", "I_yy", "I_zz"],
            &[],
        )?;
        let sixty = std::f64::consts::FRAC_PI_3;
        for (name, v) in [("beta_a", self.beta_a), ("beta_b", self.beta_b)] {
            if !(v > 0.0 && v < sixty) {
                return refuse(
                    name,
                    format!("must lie in (0, 60) deg, is {} deg", v.to_degrees()),
                );
            }
        }
        let platform = Platform::new(self, stroke);
        let span = platform.home_span();
        let l_mid = self.l_0 + 0.5 * stroke;
        if l_mid <= span {
            return refuse(
                "l_0",
                format!("a mid-stroke leg (l_0 + stroke/2 = {l_mid} m) does not reach across the joints' horizontal span {span} m"),
            );
        }
        if !platform.z_home.is_finite() {
            return refuse(
                "l_0",
                format!(
                    "the home height is not finite (l_0 = {} m, stroke = {stroke} m)",
                    self.l_0
                ),
            );
        }
        let legs = platform.legs(&Pose::home(platform.z_home));
        let cond = condition(&platform.jacobian(&legs));
        if cond.is_nan() || cond >= COND_MAX {
            return refuse(
                "r_b",
                format!("the home pose is singular (cond J = {cond:e})"),
            );
        }
        Ok(())
    }
}

/// The 2-norm condition number of a 6×6 matrix (∞ when singular, NaN when an entry is not
/// finite: nalgebra's SVD does not terminate on such a matrix, so it is never called there).
pub fn condition(j: &Matrix6<f64>) -> f64 {
    if !j.iter().all(|v| v.is_finite()) {
        return f64::NAN;
    }
    let s = j.singular_values();
    let (lo, hi) = s.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &v| {
        (lo.min(v), hi.max(v))
    });
    if lo > 0.0 {
        hi / lo
    } else {
        f64::INFINITY
    }
}

/// A pose: the centre of mass in the base frame (absolute, m) and the orientation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// Centre of mass, base frame, m.
    pub p: Vector3<f64>,
    /// Platform-to-base rotation.
    pub r: Matrix3<f64>,
}

/// `Rz(yaw)·Ry(pitch)·Rx(roll)`.
pub fn rotation_zyx(roll: f64, pitch: f64, yaw: f64) -> Matrix3<f64> {
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let (sy, cy) = yaw.sin_cos();
    Matrix3::new(
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
        -sp,
        cp * sr,
        cp * cr,
    )
}

/// Roll, pitch, yaw of `R = Rz(yaw)·Ry(pitch)·Rx(roll)` (pitch in [−90°, 90°]).
pub fn euler_zyx(r: &Matrix3<f64>) -> [f64; 3] {
    let pitch = (-r[(2, 0)]).clamp(-1.0, 1.0).asin();
    [
        r[(2, 1)].atan2(r[(2, 2)]),
        pitch,
        r[(1, 0)].atan2(r[(0, 0)]),
    ]
}

/// `E(η)`: ω = E·η̇ for the Euler angles η = (roll, pitch, yaw) of [`rotation_zyx`] (ω in the
/// base frame), and `Ė·η̇` for the rates η̇ (the term of ω̇ = E·η̈ + Ė·η̇).
pub fn euler_rate_map(eta: [f64; 3], eta_dot: [f64; 3]) -> (Matrix3<f64>, Vector3<f64>) {
    let [_, pitch, yaw] = eta;
    let [_, dp, dy] = eta_dot;
    let (sp, cp) = pitch.sin_cos();
    let (sy, cy) = yaw.sin_cos();
    // Columns: Rz·Ry·x̂ (roll), Rz·ŷ (pitch), ẑ (yaw).
    let e = Matrix3::new(cy * cp, -sy, 0.0, sy * cp, cy, 0.0, -sp, 0.0, 1.0);
    let d_roll = Vector3::new(
        -sy * cp * dy - cy * sp * dp,
        cy * cp * dy - sy * sp * dp,
        -cp * dp,
    );
    let d_pitch = Vector3::new(-cy * dy, -sy * dy, 0.0);
    (e, d_roll * eta_dot[0] + d_pitch * dp)
}

/// `exp([w]×)`: the rotation by the vector `w` (axis·angle, rad), Rodrigues' formula.
pub fn rotation_exp(w: &Vector3<f64>) -> Matrix3<f64> {
    let theta2 = w.norm_squared();
    let k = w.cross_matrix();
    let (a, b) = if theta2 < 1e-12 {
        (1.0 - theta2 / 6.0, 0.5 - theta2 / 24.0)
    } else {
        let theta = theta2.sqrt();
        (theta.sin() / theta, (1.0 - theta.cos()) / theta2)
    };
    Matrix3::identity() + k * a + k * k * b
}

/// The rotation of a quaternion `(w, x, y, z)` (Hamilton), normalised first.
pub fn quaternion_rotation(q: &Vector4<f64>) -> Matrix3<f64> {
    let q = q / q.norm();
    let (w, x, y, z) = (q[0], q[1], q[2], q[3]);
    Matrix3::new(
        1.0 - 2.0 * (y * y + z * z),
        2.0 * (x * y - w * z),
        2.0 * (x * z + w * y),
        2.0 * (x * y + w * z),
        1.0 - 2.0 * (x * x + z * z),
        2.0 * (y * z - w * x),
        2.0 * (x * z - w * y),
        2.0 * (y * z + w * x),
        1.0 - 2.0 * (x * x + y * y),
    )
}

/// The unit quaternion `(w, x, y, z)` of a rotation matrix (Shepperd's method, w ≥ 0).
pub fn rotation_quaternion(r: &Matrix3<f64>) -> Vector4<f64> {
    let t = r.trace();
    let q = if t > r[(0, 0)].max(r[(1, 1)]).max(r[(2, 2)]) {
        let s = (1.0 + t).sqrt() * 2.0;
        Vector4::new(
            0.25 * s,
            (r[(2, 1)] - r[(1, 2)]) / s,
            (r[(0, 2)] - r[(2, 0)]) / s,
            (r[(1, 0)] - r[(0, 1)]) / s,
        )
    } else if r[(0, 0)] >= r[(1, 1)] && r[(0, 0)] >= r[(2, 2)] {
        let s = (1.0 + r[(0, 0)] - r[(1, 1)] - r[(2, 2)]).sqrt() * 2.0;
        Vector4::new(
            (r[(2, 1)] - r[(1, 2)]) / s,
            0.25 * s,
            (r[(0, 1)] + r[(1, 0)]) / s,
            (r[(0, 2)] + r[(2, 0)]) / s,
        )
    } else if r[(1, 1)] >= r[(2, 2)] {
        let s = (1.0 + r[(1, 1)] - r[(0, 0)] - r[(2, 2)]).sqrt() * 2.0;
        Vector4::new(
            (r[(0, 2)] - r[(2, 0)]) / s,
            (r[(0, 1)] + r[(1, 0)]) / s,
            0.25 * s,
            (r[(1, 2)] + r[(2, 1)]) / s,
        )
    } else {
        let s = (1.0 + r[(2, 2)] - r[(0, 0)] - r[(1, 1)]).sqrt() * 2.0;
        Vector4::new(
            (r[(1, 0)] - r[(0, 1)]) / s,
            (r[(0, 2)] + r[(2, 0)]) / s,
            (r[(1, 2)] + r[(2, 1)]) / s,
            0.25 * s,
        )
    };
    if q[0] < 0.0 {
        -q
    } else {
        q
    }
}

/// `q̇ = ½·(0, ω) ⊗ q` for ω in the base frame (Hamilton product).
pub fn quaternion_rate(q: &Vector4<f64>, omega: &Vector3<f64>) -> Vector4<f64> {
    let (w, v) = (q[0], Vector3::new(q[1], q[2], q[3]));
    let dv = omega * w + omega.cross(&v);
    Vector4::new(-omega.dot(&v), dv[0], dv[1], dv[2]) * 0.5
}

impl Pose {
    /// The home pose: R = I, the centre of mass at `(0, 0, z_home)`.
    pub fn home(z_home: f64) -> Self {
        Pose {
            p: Vector3::new(0.0, 0.0, z_home),
            r: Matrix3::identity(),
        }
    }

    /// The pose displaced from home by `[x, y, z, roll, pitch, yaw]` (m, rad).
    pub fn from_displacement(d: &[f64; 6], z_home: f64) -> Self {
        Pose {
            p: Vector3::new(d[0], d[1], z_home + d[2]),
            r: rotation_zyx(d[3], d[4], d[5]),
        }
    }

    /// The displacement from home `[x, y, z, roll, pitch, yaw]`.
    pub fn displacement(&self, z_home: f64) -> [f64; 6] {
        let [roll, pitch, yaw] = euler_zyx(&self.r);
        [self.p[0], self.p[1], self.p[2] - z_home, roll, pitch, yaw]
    }
}

/// The legs at one pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Legs {
    /// `R·b_k`, the platform joints about the centre of mass in the base frame, m.
    pub rb: [Vector3<f64>; LEGS],
    /// Unit vectors `n_k` from base to platform joint.
    pub n: [Vector3<f64>; LEGS],
    /// Lengths `l_k`, m.
    pub l: [f64; LEGS],
    /// Piston displacements `x_k = l_k − l_0`, m.
    pub x: Vector6<f64>,
}

/// Precomputed geometry and inertia of the platform.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Platform {
    /// Base joints `a_k`, base frame, m.
    pub a: [Vector3<f64>; LEGS],
    /// Platform joints `b_k`, platform frame, m.
    pub b: [Vector3<f64>; LEGS],
    /// Leg length at x_k = 0, m.
    pub l_0: f64,
    /// Leg stroke, m.
    pub stroke: f64,
    /// Platform mass, kg.
    pub m: f64,
    /// Principal inertia `(I_xx, I_yy, I_zz)`, kg·m².
    pub inertia: Vector3<f64>,
    /// Gravity, m/s².
    pub g: f64,
    /// Height of the centre of mass above the base joint plane at home, m.
    pub z_home: f64,
}

/// Why the forward kinematics failed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ForwardError {
    /// J is singular or nearly so at an iterate.
    Singular,
    /// No convergence to the tolerance within the iteration budget; the residual reached.
    NoConvergence(f64),
}

impl std::fmt::Display for ForwardError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ForwardError::Singular => write!(f, "the leg Jacobian is singular"),
            ForwardError::NoConvergence(r) => {
                write!(f, "Newton did not converge (leg residual {r:e} m)")
            }
        }
    }
}

/// Convergence tolerance of the forward kinematics on the leg lengths, m.
pub const FORWARD_TOL: f64 = 1e-12;
/// Iteration budget of the forward kinematics.
const FORWARD_ITER: usize = 30;

impl Platform {
    /// Precompute the geometry from the parameters, for legs of stroke `stroke`.
    pub fn new(p: &PlatformParams, stroke: f64) -> Self {
        let deg = std::f64::consts::PI / 180.0;
        let base = [
            -p.beta_a,
            p.beta_a,
            120.0 * deg - p.beta_a,
            120.0 * deg + p.beta_a,
            240.0 * deg - p.beta_a,
            240.0 * deg + p.beta_a,
        ];
        let top = [
            300.0 * deg + p.beta_b,
            60.0 * deg - p.beta_b,
            60.0 * deg + p.beta_b,
            180.0 * deg - p.beta_b,
            180.0 * deg + p.beta_b,
            300.0 * deg - p.beta_b,
        ];
        let a = base.map(|t| Vector3::new(p.r_a * t.cos(), p.r_a * t.sin(), 0.0));
        let b = top.map(|t| Vector3::new(p.r_b * t.cos(), p.r_b * t.sin(), -p.h_c));
        let mut platform = Platform {
            a,
            b,
            l_0: p.l_0,
            stroke,
            m: p.m_pl,
            inertia: Vector3::new(p.I_xx, p.I_yy, p.I_zz),
            g: p.g,
            z_home: 0.0,
        };
        let span = platform.home_span();
        let l_mid = p.l_0 + 0.5 * stroke;
        platform.z_home = p.h_c + (l_mid * l_mid - span * span).max(0.0).sqrt();
        platform
    }

    /// The horizontal distance from base to platform joint of every leg at R = I (the same
    /// for all six by the layout's symmetry), m.
    fn home_span(&self) -> f64 {
        let d = self.b[0] - self.a[0];
        d[0].hypot(d[1])
    }

    /// Inverse kinematics: the legs at `pose`.
    #[inline]
    pub fn legs(&self, pose: &Pose) -> Legs {
        let mut legs = Legs {
            rb: [Vector3::zeros(); LEGS],
            n: [Vector3::zeros(); LEGS],
            l: [0.0; LEGS],
            x: Vector6::zeros(),
        };
        for k in 0..LEGS {
            let rb = pose.r * self.b[k];
            let d = pose.p + rb - self.a[k];
            let l = d.norm();
            legs.rb[k] = rb;
            legs.n[k] = d / l;
            legs.l[k] = l;
            legs.x[k] = l - self.l_0;
        }
        legs
    }

    /// The leg Jacobian J: row k `[n_kᵀ, ((R·b_k) × n_k)ᵀ]`.
    #[inline]
    pub fn jacobian(&self, legs: &Legs) -> Matrix6<f64> {
        let mut j = Matrix6::zeros();
        for k in 0..LEGS {
            let m = legs.rb[k].cross(&legs.n[k]);
            for c in 0..3 {
                j[(k, c)] = legs.n[k][c];
                j[(k, 3 + c)] = m[c];
            }
        }
        j
    }

    /// Leg velocities `ẋ = J·t` for the twist `(v, ω)`.
    #[inline]
    pub fn leg_rates(&self, legs: &Legs, v: &Vector3<f64>, omega: &Vector3<f64>) -> Vector6<f64> {
        Vector6::from_fn(|k, _| legs.n[k].dot(&(v + omega.cross(&legs.rb[k]))))
    }

    /// `J̇·t` for the twist `(v, ω)` (module doc).
    pub fn jdot_t(&self, legs: &Legs, v: &Vector3<f64>, omega: &Vector3<f64>) -> Vector6<f64> {
        Vector6::from_fn(|k, _| {
            let (n, rb) = (&legs.n[k], &legs.rb[k]);
            let v_b = v + omega.cross(rb);
            let along = n.dot(&v_b);
            n.dot(&omega.cross(&omega.cross(rb))) + (v_b.norm_squared() - along * along) / legs.l[k]
        })
    }

    /// Forward kinematics: the pose whose legs have displacements `x`, by Newton's method on
    /// `x(p, R) = x` from `start` (position by `δp`, orientation by `exp([δω]×)·R`), converged
    /// to [`FORWARD_TOL`] on every leg.
    pub fn forward(&self, x: &Vector6<f64>, start: &Pose) -> Result<Pose, ForwardError> {
        let mut pose = *start;
        let mut residual = f64::INFINITY;
        for _ in 0..FORWARD_ITER {
            let legs = self.legs(&pose);
            let r = x - legs.x;
            residual = r.amax();
            if !residual.is_finite() {
                return Err(ForwardError::NoConvergence(residual));
            }
            if residual <= FORWARD_TOL {
                return Ok(pose);
            }
            let lu = self.jacobian(&legs).lu();
            let delta = lu.solve(&r).ok_or(ForwardError::Singular)?;
            if !delta.iter().all(|d| d.is_finite()) {
                return Err(ForwardError::Singular);
            }
            pose.p += delta.fixed_rows::<3>(0);
            pose.r = rotation_exp(&delta.fixed_rows::<3>(3).into_owned()) * pose.r;
        }
        Err(ForwardError::NoConvergence(residual))
    }

    /// The inertia about the centre of mass in the base frame, `I_w = R·I_b·Rᵀ`.
    #[inline]
    pub fn world_inertia(&self, r: &Matrix3<f64>) -> Matrix3<f64> {
        r * Matrix3::from_diagonal(&self.inertia) * r.transpose()
    }

    /// The rigid body's accelerations `(v̇, ω̇)` under leg forces `f` (N, along `n_k`, pushing
    /// the platform away from the base) and gravity: `m·v̇ = Σ f_k n_k − m·g·ẑ`,
    /// `I_w·ω̇ + ω × I_w·ω = Σ (R·b_k) × f_k n_k`, solved in the platform frame (diagonal
    /// inertia).
    #[inline]
    pub fn accelerations(
        &self,
        r: &Matrix3<f64>,
        omega: &Vector3<f64>,
        legs: &Legs,
        f: &Vector6<f64>,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let mut force = Vector3::new(0.0, 0.0, -self.m * self.g);
        let mut torque = Vector3::zeros();
        for k in 0..LEGS {
            let fk = legs.n[k] * f[k];
            force += fk;
            torque += legs.rb[k].cross(&fk);
        }
        let (w_b, tau_b) = (r.tr_mul(omega), r.tr_mul(&torque));
        let h_b = self.inertia.component_mul(&w_b);
        let dw_b = (tau_b - w_b.cross(&h_b)).component_div(&self.inertia);
        (force / self.m, r * dw_b)
    }

    /// The leg forces that hold the platform at rest at `pose`: `Jᵀ·f = g_x`. `None` where J
    /// is singular.
    pub fn static_forces(&self, legs: &Legs) -> Option<Vector6<f64>> {
        let g_x = Vector6::new(0.0, 0.0, self.m * self.g, 0.0, 0.0, 0.0);
        self.jacobian(legs).transpose().lu().solve(&g_x)
    }

    /// Kinetic plus potential energy of the rigid body, J (for the power balance).
    pub fn energy(&self, pose: &Pose, v: &Vector3<f64>, omega: &Vector3<f64>) -> f64 {
        let i_w = self.world_inertia(&pose.r);
        0.5 * self.m * v.norm_squared()
            + 0.5 * omega.dot(&(i_w * omega))
            + self.m * self.g * pose.p[2]
    }

    /// The joint-space model at a pose and twist (module doc); `None` where J is singular.
    pub fn joint_space_at(
        &self,
        pose: &Pose,
        legs: &Legs,
        v: &Vector3<f64>,
        omega: &Vector3<f64>,
    ) -> Option<JointSpace<LEGS>> {
        let j_inv = self.jacobian(legs).try_inverse()?;
        let i_w = self.world_inertia(&pose.r);
        let mut m_x = Matrix6::zeros();
        m_x.fixed_view_mut::<3, 3>(0, 0).fill_diagonal(self.m);
        m_x.fixed_view_mut::<3, 3>(3, 3).copy_from(&i_w);
        let mut c = Vector6::zeros();
        c.fixed_rows_mut::<3>(3)
            .copy_from(&omega.cross(&(i_w * omega)));
        let g_x = Vector6::new(0.0, 0.0, self.m * self.g, 0.0, 0.0, 0.0);
        let j_inv_t = j_inv.transpose();
        let m = j_inv_t * m_x * j_inv;
        let v_term = j_inv_t * (c - m_x * (j_inv * self.jdot_t(legs, v, omega)));
        Some(JointSpace {
            m,
            v: v_term,
            g: j_inv_t * g_x,
            damping: SVector::zeros(),
        })
    }
}

/// A desired task-space trajectory at one instant: the pose as displacement from home
/// `(x, y, z, roll, pitch, yaw)` (m, rad), its rates (position and Euler-angle rates) and
/// accelerations.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TaskTrajectory {
    pub pose: [f64; 6],
    pub rate: [f64; 6],
    pub accel: [f64; 6],
}

impl TaskTrajectory {
    /// Coordinate `c` of the 18: the pose (0–5), the rates (6–11), the accelerations (12–17).
    pub fn coordinate(&self, c: usize) -> f64 {
        [&self.pose, &self.rate, &self.accel][c / 6][c % 6]
    }

    /// Coordinate `c`, as [`TaskTrajectory::coordinate`], to change.
    pub fn coordinate_mut(&mut self, c: usize) -> &mut f64 {
        let row = match c / 6 {
            0 => &mut self.pose,
            1 => &mut self.rate,
            _ => &mut self.accel,
        };
        &mut row[c % 6]
    }
}

/// Smallest Hadamard ratio `|det J|/Π|row_k|` (1 for orthogonal rows, 0 when singular) of a
/// pose the controller accepts for a reference; 1e-6 corresponds to a condition number of
/// roughly 1e5–1e6 for this matrix size.
pub const HADAMARD_MIN: f64 = 1e-6;

impl Platform {
    /// Whether J is near-singular: its Hadamard ratio below [`HADAMARD_MIN`] (a cheap test for
    /// every evaluation; [`condition`] is exact and costs a singular value decomposition).
    pub fn near_singular(&self, j: &Matrix6<f64>) -> bool {
        let rows: f64 = (0..LEGS).map(|k| j.row(k).norm()).product();
        let ratio = j.determinant().abs() / rows;
        ratio.is_nan() || ratio < HADAMARD_MIN
    }

    /// The joint trajectory of a task trajectory by inverse kinematics (`stewart.md`
    /// "Reference"): `x_ref = l − l_0`, `v_ref = J·t_ref`, `a_ref = J·ṫ_ref + J̇·t_ref` with the
    /// twist from the pose rates, `t = (ṗ, E(η)·η̇)`, `ṫ = (p̈, E·η̈ + Ė·η̇)`. `Err` naming the
    /// leg when the pose is outside the workspace (a leg beyond its stroke, or J singular).
    pub fn joint_trajectory(&self, task: &TaskTrajectory) -> Result<JointTrajectory<LEGS>, String> {
        let d = &task.pose;
        let pose = Pose::from_displacement(d, self.z_home);
        let legs = self.legs(&pose);
        for k in 0..LEGS {
            let x = legs.x[k];
            if !(x.is_finite() && (0.0..=self.stroke).contains(&x)) {
                return Err(format!(
                    "leg {} would be at x_p = {x} m, outside its stroke [0, {}] m",
                    k + 1,
                    self.stroke
                ));
            }
        }
        let j = self.jacobian(&legs);
        if self.near_singular(&j) {
            return Err("the platform would be at a singularity".into());
        }
        let euler = [d[3], d[4], d[5]];
        let euler_rate = [task.rate[3], task.rate[4], task.rate[5]];
        let (e, edot_rate) = euler_rate_map(euler, euler_rate);
        let v = Vector3::new(task.rate[0], task.rate[1], task.rate[2]);
        let omega = e * Vector3::from(euler_rate);
        let dv = Vector3::new(task.accel[0], task.accel[1], task.accel[2]);
        let domega = e * Vector3::new(task.accel[3], task.accel[4], task.accel[5]) + edot_rate;
        let t = Vector6::new(v[0], v[1], v[2], omega[0], omega[1], omega[2]);
        let tdot = Vector6::new(dv[0], dv[1], dv[2], domega[0], domega[1], domega[2]);
        Ok(JointTrajectory {
            x: legs.x,
            v: j * t,
            a: j * tdot + self.jdot_t(&legs, &v, &omega),
        })
    }

    /// `∂(x, v, a)/∂(pose, rate, accel)` of [`Platform::joint_trajectory`] at `task`: rows the
    /// legs' x, then v, then a; columns the task's pose, rates, accelerations (six each, as
    /// [`TaskTrajectory::coordinate`] numbers them). One central difference per column
    /// ([`CBRT_EPS`](crate::CBRT_EPS) of the coordinate, at least of 0.1 m or rad, 0.1 per s,
    /// 1 per s²): v is linear in the rates and a in the accelerations, and x is checked against
    /// the analytic [`Platform::pose_jacobian`] in the tests.
    pub fn joint_trajectory_partials(
        &self,
        task: &TaskTrajectory,
    ) -> Result<SMatrix<f64, 18, 18>, String> {
        let stack = |j: &JointTrajectory<LEGS>| {
            SVector::<f64, 18>::from_fn(|i, _| [j.x, j.v, j.a][i / LEGS][i % LEGS])
        };
        let mut d = SMatrix::<f64, 18, 18>::zeros();
        for c in 0..18 {
            let size = [0.1, 0.1, 1.0][c / 6];
            let h = crate::CBRT_EPS * task.coordinate(c).abs().max(size);
            let (mut plus, mut minus) = (*task, *task);
            *plus.coordinate_mut(c) += h;
            *minus.coordinate_mut(c) -= h;
            let span = plus.coordinate(c) - minus.coordinate(c);
            let column = (stack(&self.joint_trajectory(&plus)?)
                - stack(&self.joint_trajectory(&minus)?))
                / span;
            d.set_column(c, &column);
        }
        Ok(d)
    }

    /// `∂x/∂d`: how the legs' displacements move with the pose's displacement from home
    /// `d = (x, y, z, roll, pitch, yaw)` at `d` (legs `legs`), analytic: `J·diag(I, E(η))` with
    /// J the leg Jacobian and E the Euler-rate map of [`euler_rate_map`] (ω = E·η̇). Its
    /// inverse is the derivative of the forward kinematics.
    pub fn pose_jacobian(&self, legs: &Legs, d: &[f64; 6]) -> Matrix6<f64> {
        let (e, _) = euler_rate_map([d[3], d[4], d[5]], [0.0; 3]);
        let mut m = Matrix6::identity();
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&e);
        self.jacobian(legs) * m
    }
}

/// The platform as the six-actuator mechanism of the joint-space law: the pose from the
/// measured leg displacements by forward kinematics (warm-started from `data`, the last
/// pose, which it updates), the twist `t = J⁻¹·ẋ`.
impl Mechanism<LEGS> for Platform {
    type Data = Pose;

    fn joint_space(
        &self,
        data: &mut Pose,
        q: &SVector<f64, LEGS>,
        qd: &SVector<f64, LEGS>,
    ) -> Result<JointSpace<LEGS>, String> {
        let pose = self
            .forward(q, data)
            .map_err(|e| format!("forward kinematics: {e}"))?;
        let legs = self.legs(&pose);
        let j = self.jacobian(&legs);
        let t = j
            .lu()
            .solve(qd)
            .ok_or("forward kinematics: the leg Jacobian is singular")?;
        let (v, omega) = (
            t.fixed_rows::<3>(0).into_owned(),
            t.fixed_rows::<3>(3).into_owned(),
        );
        let js = self
            .joint_space_at(&pose, &legs, &v, &omega)
            .ok_or("the leg Jacobian is singular")?;
        *data = pose;
        Ok(js)
    }
}

/// A 6-vector as the twist's two halves.
#[inline]
pub fn split(t: &Vector6<f64>) -> (Vector3<f64>, Vector3<f64>) {
    (
        t.fixed_rows::<3>(0).into_owned(),
        t.fixed_rows::<3>(3).into_owned(),
    )
}
