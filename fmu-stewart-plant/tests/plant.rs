//! `StewartPlatform` through `Instance<StewartPlatform>` as a master drives it: no heap
//! allocation in fmi2DoStep nor in a master's set/doStep/get cycle once running (a counting
//! allocator on the thread under test), the power balance of the rigid body along a run
//! (the energy gained equals the work of the leg forces), and the integrator's accuracy
//! against a tight-tolerance run (`stewart.md` "Plant": legs within 1 µm and 0.01 bar, pose
//! within 1 µm and 1 µrad).
#![allow(clippy::unwrap_used)]

use fmi_export::ffi::fmi2Status;
use fmi_export::instance::Instance;
use fmi_export::logger::Logger;
use nalgebra::{Matrix3, Vector3};
use servo_physics::mechanism::stewart::rotation_zyx;
use servo_physics::StewartParams;
use stewart_platform::variables::{vr, Array, V};
use stewart_platform::StewartPlatform;

test_support::install_counting_allocator!();
use test_support::allocations_in;

fn running(tolerance: Option<f64>) -> Instance<StewartPlatform> {
    let mut inst =
        Instance::<StewartPlatform>::new(Logger::new(None, std::ptr::null_mut(), "test", false));
    if let Some(tol) = tolerance {
        assert_eq!(
            inst.set_real(&[V::TOLERANCE as u32], &[tol]),
            fmi2Status::OK
        );
    }
    assert_eq!(inst.setup_experiment(None, 0.0, None), fmi2Status::OK);
    assert_eq!(inst.enter_initialization_mode(), fmi2Status::OK);
    assert_eq!(inst.exit_initialization_mode(), fmi2Status::OK);
    inst
}

fn get(inst: &mut Instance<StewartPlatform>, vrs: &[u32]) -> Vec<f64> {
    let mut y = vec![0.0; vrs.len()];
    assert_eq!(inst.get_real(vrs, &mut y), fmi2Status::OK);
    y
}

fn array(a: Array) -> [u32; 6] {
    std::array::from_fn(|k| vr(a, k) as u32)
}

/// Each leg's hold current plus 2 mA·sin(2π·1.5 Hz·t + 2πk/6) (every leg both ways).
fn currents(i_hold: &[f64], t: f64) -> [f64; 6] {
    std::array::from_fn(|k| {
        i_hold[k] + 2e-3 * (2.0 * std::f64::consts::PI * (1.5 * t + k as f64 / 6.0)).sin()
    })
}

#[test]
fn a_master_cycle_does_not_allocate() {
    let mut inst = running(None);
    let i_hold = get(&mut inst, &array(Array::IHold));
    let (inputs, legs) = (array(Array::IV), array(Array::XP));
    let pose = [V::X, V::Y, V::Z, V::ROLL, V::PITCH, V::YAW].map(|v| v as u32);
    let h = 1e-3;
    let (mut y, mut p) = ([0.0; 6], [0.0; 6]);
    let mut ok = true;
    let mut cycle = |inst: &mut Instance<StewartPlatform>, k: usize| {
        let t = k as f64 * h;
        ok &= inst.set_real(&inputs, &currents(&i_hold, t)) == fmi2Status::OK;
        ok &= inst.do_step(t, h) == fmi2Status::OK;
        ok &= inst.get_real(&legs, &mut y) == fmi2Status::OK;
        ok &= inst.get_real(&pose, &mut p) == fmi2Status::OK;
    };
    for k in 0..20 {
        cycle(&mut inst, k);
    }
    let n = allocations_in(|| {
        for k in 20..120 {
            cycle(&mut inst, k);
        }
    });
    assert!(ok, "a call failed");
    assert!(y.iter().chain(&p).all(|v| v.is_finite()));
    assert_eq!(n, 0, "{n} allocations in 100 set/doStep/get cycles");
    // And doStep alone, the currents held.
    let n = allocations_in(|| {
        for k in 120..170 {
            ok &= inst.do_step(k as f64 * h, h) == fmi2Status::OK;
        }
    });
    assert!(ok);
    assert_eq!(n, 0, "{n} allocations in 50 doStep calls");
}

/// Kinetic plus potential energy from the outputs (pose as displacement, v, ω in the base
/// frame) and the leg power Σ F_leg·v_p.
fn energy_and_power(
    inst: &mut Instance<StewartPlatform>,
    p: &StewartParams,
    z_home: f64,
) -> (f64, f64) {
    let pose = get(
        inst,
        &[V::X, V::Y, V::Z, V::ROLL, V::PITCH, V::YAW].map(|v| v as u32),
    );
    let twist = get(
        inst,
        &[V::V_X, V::V_Y, V::V_Z, V::OMEGA_X, V::OMEGA_Y, V::OMEGA_Z].map(|v| v as u32),
    );
    let (f, v_p) = (get(inst, &array(Array::FLeg)), get(inst, &array(Array::VP)));
    let r = rotation_zyx(pose[3], pose[4], pose[5]);
    let i_b = Matrix3::from_diagonal(&Vector3::new(
        p.platform.I_xx,
        p.platform.I_yy,
        p.platform.I_zz,
    ));
    let (v, w) = (
        Vector3::new(twist[0], twist[1], twist[2]),
        Vector3::new(twist[3], twist[4], twist[5]),
    );
    let m = p.platform.m_pl;
    let e = 0.5 * m * v.norm_squared()
        + 0.5 * w.dot(&(r * i_b * r.transpose() * w))
        + m * p.platform.g * (z_home + pose[2]);
    (e, f.iter().zip(&v_p).map(|(f, v)| f * v).sum())
}

#[test]
fn the_leg_forces_do_the_work_the_rigid_body_gains() {
    // 0.3 s of the profile on a 0.1 ms grid: ΔE against the trapezoid of the power.
    let mut inst = running(Some(1e-9));
    let p = StewartParams::default();
    let z_home = get(&mut inst, &[V::Z_HOME as u32])[0];
    let i_hold = get(&mut inst, &array(Array::IHold));
    let h = 1e-4;
    let (e0, mut power) = energy_and_power(&mut inst, &p, z_home);
    let (mut work, mut e) = (0.0, e0);
    let mut largest = 0.0f64;
    for k in 0..3000 {
        let t = k as f64 * h;
        assert_eq!(
            inst.set_real(&array(Array::IV), &currents(&i_hold, t)),
            fmi2Status::OK
        );
        assert_eq!(inst.do_step(t, h), fmi2Status::OK);
        let (e1, p1) = energy_and_power(&mut inst, &p, z_home);
        work += 0.5 * (power + p1) * h;
        largest = largest.max((e1 - e).abs());
        (e, power) = (e1, p1);
    }
    let gained = e - e0;
    eprintln!(
        "ΔE = {gained:.6e} J, ∫Σf·ẋ dt = {work:.6e} J, largest change per step {largest:.3e} J"
    );
    assert!(
        gained.abs() > 1.0,
        "the platform should move: ΔE = {gained} J"
    );
    assert!(
        (gained - work).abs() < 1e-5 * gained.abs().max(largest * 3000.0),
        "ΔE {gained} J vs work {work} J"
    );
}

#[test]
fn the_default_tolerance_meets_the_spec_against_a_tight_run() {
    let run = |tol: f64| {
        let mut inst = running(Some(tol));
        let i_hold = get(&mut inst, &array(Array::IHold));
        let outs: Vec<u32> = array(Array::XP)
            .into_iter()
            .chain(array(Array::P1))
            .chain(array(Array::P2))
            .chain([V::X, V::Y, V::Z, V::ROLL, V::PITCH, V::YAW].map(|v| v as u32))
            .collect();
        let mut rows = Vec::new();
        for k in 0..500 {
            let t = k as f64 * 1e-3;
            assert_eq!(
                inst.set_real(&array(Array::IV), &currents(&i_hold, t)),
                fmi2Status::OK
            );
            assert_eq!(inst.do_step(t, 1e-3), fmi2Status::OK);
            rows.push(get(&mut inst, &outs));
        }
        rows
    };
    let (coarse, fine) = (run(1e-6), run(1e-10));
    let worst = |from: usize, to: usize| {
        coarse
            .iter()
            .zip(&fine)
            .map(|(a, b)| (from..to).map(|i| (a[i] - b[i]).abs()).fold(0.0, f64::max))
            .fold(0.0, f64::max)
    };
    let (legs, pressures, position, angles) =
        (worst(0, 6), worst(6, 18), worst(18, 21), worst(21, 24));
    eprintln!("default vs 1e-10: legs {legs:.2e} m, pressures {pressures:.2e} Pa, position {position:.2e} m, angles {angles:.2e} rad");
    assert!(
        legs < 1e-6 && position < 1e-6,
        "legs {legs} m, position {position} m"
    );
    assert!(pressures < 1e3, "pressures {pressures} Pa");
    assert!(angles < 1e-6, "angles {angles} rad");
}
