//! Mechanisms driven by hydraulic actuators: what the joint-space law needs of them (paper
//! section III: the joint-space model `M(q)·q̈ + V(q, q̇) + G(q)` in the actuator
//! coordinates q), and their two implementations, the 1-dof beam of the paper's section IV
//! and the 6-dof Stewart–Gough platform of its application.

pub mod beam;
pub mod stewart;

use nalgebra::{SMatrix, SVector};

/// The joint-space model of an N-actuator mechanism at one state (q, q̇): the force vector
/// the actuators must make for a joint acceleration q̈ is `M·q̈ + V + G + damping∘q̇`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointSpace<const N: usize> {
    /// Mass matrix M(q), symmetric positive definite (kg; kg·m² per m² of joint travel).
    pub m: SMatrix<f64, N, N>,
    /// Velocity (centrifugal and Coriolis) terms V(q, q̇), N.
    pub v: SVector<f64, N>,
    /// Gravity terms G(q), N.
    pub g: SVector<f64, N>,
    /// The mechanism's own viscous joint friction reflected to each actuator, N·s/m (the
    /// beam's pin friction `b_pin·φ′²`; 0 for the platform's spherical joints).
    pub damping: SVector<f64, N>,
}

/// A desired joint trajectory at one instant: displacements, velocities, accelerations of
/// the N actuators (m, m/s, m/s²).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointTrajectory<const N: usize> {
    pub x: SVector<f64, N>,
    pub v: SVector<f64, N>,
    pub a: SVector<f64, N>,
}

/// A mechanism of N hydraulic actuators, as the joint-space law sees it.
pub trait Mechanism<const N: usize> {
    /// What an evaluation keeps for the next (the platform's forward-kinematics warm start).
    type Data;

    /// The joint-space model at the measured actuator displacements `q` (m) and velocities
    /// `q̇` (m/s). `Err` (with the reason) where the mechanism cannot be evaluated there.
    fn joint_space(
        &self,
        data: &mut Self::Data,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Result<JointSpace<N>, String>;
}
