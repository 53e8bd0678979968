//! Entrained air at the edges (`plant.md` "Entrained air and cavitation"): a saturated
//! retracting current and a 50 Hz bang-bang current, which pull a chamber to a large negative
//! absolute pressure without air, keep p_1 and p_2 above zero with the default air fraction,
//! at every communication point (through the FMU instance) and at every accepted step of its
//! integrator (the FMU's own `Step` and `Solver`, checked to reproduce the instance bit for
//! bit).
#![allow(clippy::unwrap_used)]

use fmi_export::ffi::fmi2Status;
use fmi_export::instance::Instance;
use hydraulic_servo::variables::{PARAM_BASE, V};
use hydraulic_servo::{solver, tolerances, HydraulicServo, Step};
use nalgebra::SMatrix;
use ode::System;
use servo_physics::plant::{Plant, State, N_STATES, P_1, P_2};
use servo_physics::{ActuatorParams, ParamSet, PlantParams};

mod support;

const H: f64 = 1e-3;
const N: usize = 1000;

/// Value reference of the plant parameter `name`.
fn param_vr(name: &str) -> u32 {
    (PARAM_BASE + PlantParams::index_of(name).unwrap()) as u32
}

/// −20 mA from the equilibrium at 0.10 m (the valve clamps it at −i_N).
fn saturated_retract(_t: f64) -> f64 {
    -20e-3
}

/// ±15 mA square wave at 50 Hz, starting positive.
fn bang_bang(t: f64) -> f64 {
    if ((t / 0.01).floor() as i64) % 2 == 0 {
        15e-3
    } else {
        -15e-3
    }
}

/// p_1, p_2 at every communication point of 1 s through the FMU instance, and x_p.
fn through_instance(alpha: f64, current: fn(f64) -> f64) -> (Vec<[f64; 2]>, Vec<f64>) {
    let mut inst: Instance<HydraulicServo> =
        support::initialised(None, None, &[(param_vr("air_fraction"), alpha)]);
    let out = [V::P_1 as u32, V::P_2 as u32, V::X_P as u32];
    let mut y = [0.0; 3];
    let (mut p, mut x) = (Vec::new(), Vec::new());
    assert_eq!(inst.get_real(&out, &mut y), fmi2Status::OK);
    p.push([y[0], y[1]]);
    x.push(y[2]);
    for k in 0..N {
        let t = k as f64 * H;
        assert_eq!(
            inst.set_real(&[V::I_V as u32], &[current(t)]),
            fmi2Status::OK
        );
        let status = inst.do_step(t, H);
        assert!(
            matches!(status, fmi2Status::OK | fmi2Status::Warning),
            "doStep at {t}: {status:?}"
        );
        assert_eq!(inst.get_real(&out, &mut y), fmi2Status::OK);
        p.push([y[0], y[1]]);
        x.push(y[2]);
    }
    (p, x)
}

/// The FMU's step, recording the lowest chamber pressure of every accepted step.
struct Watched<'a> {
    step: Step<'a>,
    lowest: f64,
    accepted: usize,
}

impl System<N_STATES> for Watched<'_> {
    fn rhs(&mut self, t: f64, x: &State) -> State {
        self.step.rhs(t, x)
    }
    fn jacobian(&mut self, t: f64, x: &State, j: &mut SMatrix<f64, N_STATES, N_STATES>) -> bool {
        self.step.jacobian(t, x, j)
    }
    fn autonomous(&self) -> bool {
        self.step.autonomous()
    }
    fn accepted(&mut self, _t: f64, x: &State) {
        self.lowest = self.lowest.min(x[P_1]).min(x[P_2]);
        self.accepted += 1;
    }
}

/// The lowest chamber pressure over every accepted integrator step of 1 s, the number of
/// accepted steps, and x_p at the communication points.
fn through_integrator(alpha: f64, current: fn(f64) -> f64) -> (f64, usize, Vec<f64>) {
    let plant = Plant::new(PlantParams {
        actuator: ActuatorParams {
            air_fraction: alpha,
            ..Default::default()
        },
        ..PlantParams::default()
    });
    let eq = plant.equilibrium(0.10).unwrap();
    let mut solver = solver(tolerances(1e-6, &plant.params.actuator));
    let (mut x, mut ports) = (eq.state, eq.ports);
    let (mut lowest, mut accepted, mut x_p) = (f64::INFINITY, 0, vec![x[7]]);
    for k in 0..N {
        let mut t = k as f64 * H;
        let step = Step {
            plant: &plant,
            ports,
            i_0: current(t),
            slope: 0.0,
            t_0: t,
        };
        let mut sys = Watched {
            step,
            lowest,
            accepted,
        };
        solver
            .advance(&mut sys, &mut t, &mut x, k as f64 * H + H)
            .unwrap();
        (lowest, accepted, ports) = (sys.lowest, sys.accepted, sys.step.ports);
        x_p.push(x[7]);
    }
    (lowest, accepted, x_p)
}

fn lowest(p: &[[f64; 2]]) -> f64 {
    p.iter().flatten().copied().fold(f64::INFINITY, f64::min)
}

#[test]
fn the_default_air_fraction_keeps_both_chambers_above_zero_pressure() {
    for (name, current) in [
        ("saturated retract", saturated_retract as fn(f64) -> f64),
        ("50 Hz bang-bang", bang_bang),
    ] {
        let alpha = PlantParams::default().actuator.air_fraction;
        let (p, x_fmu) = through_instance(alpha, current);
        let at_points = lowest(&p);
        let (in_steps, accepted, x_mirror) = through_integrator(alpha, current);
        eprintln!("{name}: lowest p over 1001 points {at_points:.4e} Pa, over {accepted} accepted steps {in_steps:.4e} Pa");
        let first = x_mirror
            .iter()
            .zip(&x_fmu)
            .position(|(a, b)| a.to_bits() != b.to_bits());
        assert_eq!(
            first,
            None,
            "{name}: the mirror is not the FMU ({:?} vs {:?})",
            first.map(|k| x_mirror[k]),
            first.map(|k| x_fmu[k])
        );
        assert!(
            at_points > 0.0,
            "{name}: a communication point at {at_points} Pa"
        );
        assert!(in_steps > 0.0, "{name}: an accepted step at {in_steps} Pa");
        // The chamber does drain to the air's edge (well below p_cavitation): the case is the
        // one that cavitates without air.
        assert!(at_points < 1e3, "{name}: lowest {at_points} Pa");
    }
}

#[test]
fn without_air_the_same_currents_pull_a_tension_no_oil_carries() {
    for (name, current, below) in [
        (
            "saturated retract",
            saturated_retract as fn(f64) -> f64,
            -200e5,
        ),
        ("50 Hz bang-bang", bang_bang, -100e5),
    ] {
        let (p, _) = through_instance(0.0, current);
        let (in_steps, _, _) = through_integrator(0.0, current);
        eprintln!(
            "{name}, air_fraction = 0: lowest p {:.1} bar, in steps {:.1} bar",
            lowest(&p) * 1e-5,
            in_steps * 1e-5
        );
        assert!(lowest(&p) < below, "{name}: {}", lowest(&p));
        assert!(in_steps <= lowest(&p));
    }
}
