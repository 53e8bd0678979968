//! The electrohydraulic Stewart–Gough platform (`stewart.md` "Plant"): six [`Actuator`]s,
//! one per leg, driving the rigid platform of [`Platform`]. The legs' hydraulic states come
//! first (six per leg, leg by leg, in the actuator's order), then the rigid body's: position
//! of the centre of mass, attitude quaternion, velocity and angular velocity (base frame).
//!
//! The legs act on the platform only through their forces along `n_k`,
//! `f_k = A_1·p_1 − A_2·p_2 − F_fr(ẋ_k) + F_stop(x_k, ẋ_k)`; the platform acts on the legs
//! only through their displacements and velocities `x_k`, `ẋ_k`. The quaternion is normalised wherever it is
//! used, so its norm is neither a physical quantity nor constrained.

pub mod jacobian;

use crate::actuator::equilibrium::ActuatorEquilibrium;
use crate::actuator::{Actuator, Hydraulics, PortPressures, N_HYDRAULIC, P_1, P_2};
use crate::mechanism::stewart::{
    condition, quaternion_rate, quaternion_rotation, rotation_quaternion, Legs, Platform, Pose,
    COND_MAX, LEGS,
};
use crate::params::{ParamError, StewartParams};
use nalgebra::{Matrix4, SVector, Vector3, Vector4, Vector6};

/// Number of states: 6 × 6 hydraulic, 3 position, 4 quaternion, 3 velocity, 3 angular velocity.
pub const N_STATES: usize = LEGS * N_HYDRAULIC + 13;
/// The state vector.
pub type State = SVector<f64, N_STATES>;
/// The rigid body's 13 states.
pub type Body = SVector<f64, 13>;

/// γ of [`PlatformPlant::quaternion_restoring_rate`], 1/s: the norm's drift decays at 2γ,
/// well below the oil columns' real poles (1e4–1e5 1/s) so that it adds no stiffness beyond
/// the model's own.
pub const QUATERNION_RESTORE: f64 = 1e3;

/// First index of the rigid body's states.
pub const BODY: usize = LEGS * N_HYDRAULIC;
/// Index of the centre of mass position (3, base frame, absolute, m).
pub const POS: usize = BODY;
/// Index of the attitude quaternion (w, x, y, z).
pub const QUAT: usize = BODY + 3;
/// Index of the centre of mass velocity (3, base frame, m/s).
pub const VEL: usize = BODY + 7;
/// Index of the angular velocity (3, base frame, rad/s).
pub const OMEGA: usize = BODY + 10;

/// First index of leg `k`'s hydraulic states (k = 0…5).
#[inline]
pub const fn leg(k: usize) -> usize {
    k * N_HYDRAULIC
}

/// The port pressures of the six valves (warm starts).
pub type LegPorts = [PortPressures; LEGS];

/// The hydraulic states of leg `k`.
#[inline]
pub fn hydraulics(x: &State, k: usize) -> Hydraulics {
    x.fixed_rows::<N_HYDRAULIC>(leg(k)).into_owned()
}

/// The rigid body's states.
#[inline]
pub fn body(x: &State) -> Body {
    x.fixed_rows::<13>(BODY).into_owned()
}

/// The pose of the rigid-body states `b` (the quaternion normalised).
#[inline]
pub fn pose_of(b: &Body) -> Pose {
    let q = Vector4::new(b[3], b[4], b[5], b[6]);
    Pose {
        p: Vector3::new(b[0], b[1], b[2]),
        r: quaternion_rotation(&q),
    }
}

/// The velocity and angular velocity of the rigid-body states `b`.
#[inline]
pub fn twist_of(b: &Body) -> (Vector3<f64>, Vector3<f64>) {
    (
        Vector3::new(b[7], b[8], b[9]),
        Vector3::new(b[10], b[11], b[12]),
    )
}

/// The static equilibrium of `stewart.md` "Plant" ("Initialisation").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlatformEquilibrium {
    /// The state at rest.
    pub state: State,
    /// The hold current of each leg, A.
    pub i_hold: Vector6<f64>,
    /// The leg forces, N.
    pub forces: Vector6<f64>,
    /// Port pressures at the state.
    pub ports: LegPorts,
}

/// The platform's outputs (`stewart.md` "Interface").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlatformOutputs {
    /// x, y, z (m, from home) and roll, pitch, yaw (rad).
    pub pose: [f64; 6],
    /// Centre of mass velocity, m/s.
    pub v: Vector3<f64>,
    /// Angular velocity, base frame, rad/s.
    pub omega: Vector3<f64>,
    /// Piston displacements, m.
    pub x_p: Vector6<f64>,
    /// Piston velocities, m/s.
    pub v_p: Vector6<f64>,
    /// Piston-side chamber pressures, Pa.
    pub p_1: Vector6<f64>,
    /// Rod-side chamber pressures, Pa.
    pub p_2: Vector6<f64>,
    /// Leg forces on the platform, N.
    pub f_leg: Vector6<f64>,
    /// A chamber of a leg is below `p_cavitation`.
    pub cavitating: bool,
}

/// The electrohydraulic platform: parameters, the legs' actuator and the platform geometry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlatformPlant {
    /// The parameters (not re-read after construction).
    pub params: StewartParams,
    /// Each leg's actuator (one parameter set for all six).
    pub actuator: Actuator,
    /// Geometry and inertia.
    pub platform: Platform,
}

impl PlatformPlant {
    /// Build the plant. Does not validate: see [`PlatformPlant::try_new`].
    pub fn new(params: StewartParams) -> Self {
        PlatformPlant {
            params,
            actuator: Actuator::new(params.actuator),
            platform: Platform::new(&params.platform, params.actuator.stroke),
        }
    }

    /// [`PlatformPlant::new`] after [`StewartParams::validate`].
    pub fn try_new(params: StewartParams) -> Result<Self, ParamError> {
        params.validate()?;
        Ok(Self::new(params))
    }

    /// Leg displacements, velocities and forces at state `x` (the pressures of `x`).
    #[inline]
    pub fn leg_state(&self, x: &State) -> (Legs, Vector6<f64>, Vector6<f64>) {
        let b = body(x);
        let (legs, xdot) = self.kinematics(&b);
        let f = Vector6::from_fn(|k, _| {
            self.actuator
                .force(&hydraulics(x, k), legs.x[k], xdot[k], 0.0)
        });
        (legs, xdot, f)
    }

    /// The legs and their velocities at the rigid-body state `b`.
    #[inline]
    pub fn kinematics(&self, b: &Body) -> (Legs, Vector6<f64>) {
        let pose = pose_of(b);
        let (v, omega) = twist_of(b);
        let legs = self.platform.legs(&pose);
        let xdot = self.platform.leg_rates(&legs, &v, &omega);
        (legs, xdot)
    }

    /// The rigid body's time derivatives at `b` under the leg forces `f`.
    #[inline]
    pub fn body_rates(&self, b: &Body, legs: &Legs, f: &Vector6<f64>) -> Body {
        let pose = pose_of(b);
        let (v, omega) = twist_of(b);
        let q = Vector4::new(b[3], b[4], b[5], b[6]);
        let (dv, dw) = self.platform.accelerations(&pose.r, &omega, legs, f);
        let dq = quaternion_rate(&q, &omega);
        Body::from_fn(|i, _| match i {
            0..=2 => v[i],
            3..=6 => dq[i - 3],
            7..=9 => dv[i - 7],
            _ => dw[i - 10],
        })
    }

    /// The 49 equations of motion at state `x` and valve currents `i_v` (A). `ports` is read
    /// as the warm start of the port pressures and overwritten with their solution at `x`.
    pub fn derivatives(&self, x: &State, i_v: &Vector6<f64>, ports: &mut LegPorts) -> State {
        let b = body(x);
        let (legs, xdot) = self.kinematics(&b);
        let mut dx = State::zeros();
        let mut f = Vector6::zeros();
        for k in 0..LEGS {
            let h = hydraulics(x, k);
            let dh = self
                .actuator
                .rates(&h, legs.x[k], xdot[k], i_v[k], &mut ports[k]);
            dx.fixed_rows_mut::<N_HYDRAULIC>(leg(k)).copy_from(&dh);
            f[k] = self.actuator.force(&h, legs.x[k], xdot[k], 0.0);
        }
        dx.fixed_rows_mut::<13>(BODY)
            .copy_from(&self.body_rates(&b, &legs, &f));
        dx
    }

    /// Solves each leg's valve ports at state `x` and currents `i_v` (warm start and result in
    /// `ports`, as in [`PlatformPlant::derivatives`]) without the rates.
    pub fn solve_ports(&self, x: &State, i_v: &Vector6<f64>, ports: &mut LegPorts) {
        for k in 0..LEGS {
            let k_v = self.actuator.conductances(i_v[k]);
            self.actuator
                .solve_ports(&hydraulics(x, k), &k_v, &mut ports[k]);
        }
    }

    /// The outputs at state `x`.
    pub fn outputs(&self, x: &State) -> PlatformOutputs {
        let b = body(x);
        let pose = pose_of(&b);
        let (v, omega) = twist_of(&b);
        let (legs, xdot, f) = self.leg_state(x);
        let p = |c: usize| Vector6::from_fn(|k, _| x[leg(k) + c]);
        PlatformOutputs {
            pose: pose.displacement(self.platform.z_home),
            v,
            omega,
            x_p: legs.x,
            v_p: xdot,
            p_1: p(P_1),
            p_2: p(P_2),
            f_leg: f,
            cavitating: (0..LEGS).any(|k| self.actuator.cavitating(&hydraulics(x, k))),
        }
    }

    /// Why `pose` is outside the workspace (a leg beyond its stroke, or J near-singular), or
    /// `Ok` with its legs.
    pub fn reach(&self, pose: &Pose) -> Result<Legs, String> {
        let legs = self.platform.legs(pose);
        for k in 0..LEGS {
            let x = legs.x[k];
            if !(x.is_finite() && (0.0..=self.platform.stroke).contains(&x)) {
                return Err(format!(
                    "leg {} would be at x_p = {x} m, outside its stroke [0, {}] m",
                    k + 1,
                    self.platform.stroke
                ));
            }
        }
        let cond = condition(&self.platform.jacobian(&legs));
        if cond.is_nan() || cond >= COND_MAX {
            return Err(format!(
                "the platform is near a singularity there (cond J = {cond:e})"
            ));
        }
        Ok(legs)
    }

    /// Static equilibrium at the pose displaced from home by `d` = (x, y, z, roll, pitch,
    /// yaw): leg forces from `Jᵀ·f = (0, 0, m·g, 0, 0, 0)`, then each leg at rest making its
    /// force ([`Actuator::equilibrium`]). Errors name what is wrong: a pose outside the
    /// workspace, a leg force the valve cannot hold.
    pub fn equilibrium(&self, d: &[f64; 6]) -> Result<PlatformEquilibrium, String> {
        let pose = Pose::from_displacement(d, self.platform.z_home);
        let legs = self.reach(&pose)?;
        let forces = self
            .platform
            .static_forces(&legs)
            .ok_or("the leg Jacobian is singular at the initial pose")?;
        let mut state = State::zeros();
        let mut ports = [PortPressures::default(); LEGS];
        let mut i_hold = Vector6::zeros();
        for k in 0..LEGS {
            let ActuatorEquilibrium {
                h,
                i_hold: i,
                ports: pk,
            } = self
                .actuator
                .equilibrium(forces[k])
                .map_err(|e| format!("leg {}: {e}", k + 1))?;
            state.fixed_rows_mut::<N_HYDRAULIC>(leg(k)).copy_from(&h);
            ports[k] = pk;
            i_hold[k] = i;
        }
        let q = rotation_quaternion(&pose.r);
        state.fixed_rows_mut::<3>(POS).copy_from(&pose.p);
        state.fixed_rows_mut::<4>(QUAT).copy_from(&q);
        Ok(PlatformEquilibrium {
            state,
            i_hold,
            forces,
            ports,
        })
    }

    /// The norm-restoring term `−γ·(|q|² − 1)·q` of the quaternion's rate (γ =
    /// [`QUATERNION_RESTORE`]), for an integrator that is not this crate's: the kinematic rate
    /// `½·q⊗ω` keeps |q| in exact arithmetic only, and the term pulls the drift of a numerical
    /// solution back to |q| = 1 at the rate 2γ, while it is zero on the unit sphere, where
    /// the physics lives. The co-simulation step renormalises at every communication point
    /// instead ([`PlatformPlant::normalise`]).
    pub fn quaternion_restoring_rate(x: &State) -> Vector4<f64> {
        let q = x.fixed_rows::<4>(QUAT).into_owned();
        q * (-QUATERNION_RESTORE * (q.norm_squared() - 1.0))
    }

    /// `∂/∂q` of [`PlatformPlant::quaternion_restoring_rate`]: `−γ·(2·q·qᵀ + (|q|² − 1)·I)`.
    pub fn quaternion_restoring_jacobian(x: &State) -> Matrix4<f64> {
        let q = x.fixed_rows::<4>(QUAT).into_owned();
        (q * q.transpose() * 2.0 + Matrix4::identity() * (q.norm_squared() - 1.0))
            * -QUATERNION_RESTORE
    }

    /// The quaternion of `x` scaled to unit norm (the physics does not change).
    pub fn normalise(x: &mut State) {
        let q = x.fixed_rows::<4>(QUAT).into_owned();
        let n = q.norm();
        if n.is_finite() && n > 0.0 {
            x.fixed_rows_mut::<4>(QUAT).copy_from(&(q / n));
        }
    }
}
