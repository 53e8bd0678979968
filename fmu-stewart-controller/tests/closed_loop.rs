//! `StewartController` in an in-process closed loop with `StewartPlatform` (both as
//! `Instance`s, coupled as a master couples them): no heap allocation in either's cycle once
//! running, the pose estimate is the plant's pose, the integrals are the sums of the errors,
//! an FMU state restores the controller bit for bit, and the controller's outputs read after
//! its step are those at the step's end.
#![allow(clippy::unwrap_used)]

use fmi_export::ffi::fmi2Status;
use fmi_export::instance::Instance;
use fmi_export::logger::Logger;
use stewart_controller::variables as cv;
use stewart_controller::StewartController;
use stewart_platform::variables as pv;
use stewart_platform::StewartPlatform;

test_support::install_counting_allocator!();
use test_support::allocations_in;

const H: f64 = 1e-3;

fn arr<A: Copy>(f: impl Fn(A, usize) -> usize, a: A) -> [u32; 6] {
    std::array::from_fn(|k| f(a, k) as u32)
}

struct Loop {
    plant: Instance<StewartPlatform>,
    ctrl: Instance<StewartController>,
    x_p: [u32; 6],
    v_p: [u32; 6],
    i_plant: [u32; 6],
    c_x_p: [u32; 6],
    c_v_p: [u32; 6],
    i_ctrl: [u32; 6],
    /// The controller's leg errors at the last cycle's communication point (before its step).
    e: [f64; 6],
}

/// Plant at home, controller on the combined quintic of stewart.md (x 0.05 m, z 0.10 m,
/// pitch 5°).
fn combined() -> Loop {
    let mut plant =
        Instance::<StewartPlatform>::new(Logger::new(None, std::ptr::null_mut(), "plant", false));
    let mut ctrl = Instance::<StewartController>::new(Logger::new(
        None,
        std::ptr::null_mut(),
        "controller",
        false,
    ));
    let set = [
        (cv::V::X_END, 0.05),
        (cv::V::Z_END, 0.10),
        (cv::V::PITCH_END, 5f64.to_radians()),
    ];
    for (v, x) in set {
        assert_eq!(ctrl.set_real(&[v as u32], &[x]), fmi2Status::OK);
    }
    for inst in [&mut plant as &mut dyn Start, &mut ctrl] {
        inst.start();
    }
    Loop {
        plant,
        ctrl,
        x_p: arr(pv::vr, pv::Array::XP),
        v_p: arr(pv::vr, pv::Array::VP),
        i_plant: arr(pv::vr, pv::Array::IV),
        c_x_p: arr(cv::vr, cv::Array::XP),
        c_v_p: arr(cv::vr, cv::Array::VP),
        i_ctrl: arr(cv::vr, cv::Array::IV),
        e: [0.0; 6],
    }
}

trait Start {
    fn start(&mut self);
}

impl<M: fmi_export::Model> Start for Instance<M> {
    fn start(&mut self) {
        assert_eq!(self.setup_experiment(None, 0.0, None), fmi2Status::OK);
        assert_eq!(self.enter_initialization_mode(), fmi2Status::OK);
        assert_eq!(self.exit_initialization_mode(), fmi2Status::OK);
    }
}

impl Loop {
    /// One communication point as the master does it: legs to the controller, its currents
    /// to the plant, then both step. False if a call did not return OK.
    fn cycle(&mut self, n: usize) -> bool {
        let t = n as f64 * H;
        let (mut x, mut v, mut i) = ([0.0; 6], [0.0; 6], [0.0; 6]);
        let mut ok = self.plant.get_real(&self.x_p, &mut x) == fmi2Status::OK;
        ok &= self.plant.get_real(&self.v_p, &mut v) == fmi2Status::OK;
        ok &= self.ctrl.set_real(&self.c_x_p, &x) == fmi2Status::OK;
        ok &= self.ctrl.set_real(&self.c_v_p, &v) == fmi2Status::OK;
        ok &= self.ctrl.get_real(&self.i_ctrl, &mut i) == fmi2Status::OK;
        ok &= self.plant.set_real(&self.i_plant, &i) == fmi2Status::OK;
        ok &= self.ctrl.get_real(&arr(cv::vr, cv::Array::E), &mut self.e) == fmi2Status::OK;
        ok &= self.plant.do_step(t, H) == fmi2Status::OK;
        ok &= self.ctrl.do_step(t, H) == fmi2Status::OK;
        ok
    }

    fn controller(&mut self, vrs: &[u32]) -> Vec<f64> {
        let mut y = vec![0.0; vrs.len()];
        assert_eq!(self.ctrl.get_real(vrs, &mut y), fmi2Status::OK);
        y
    }

    fn plant(&mut self, vrs: &[u32]) -> Vec<f64> {
        let mut y = vec![0.0; vrs.len()];
        assert_eq!(self.plant.get_real(vrs, &mut y), fmi2Status::OK);
        y
    }
}

#[test]
fn the_closed_loop_does_not_allocate() {
    let mut l = combined();
    let mut ok = true;
    for n in 0..150 {
        ok &= l.cycle(n);
    }
    // Inside the move (t = 0.15 … 0.25 s): both FMUs, every call of the cycle.
    let count = allocations_in(|| {
        for n in 150..250 {
            ok &= l.cycle(n);
        }
    });
    assert!(ok, "a call failed");
    assert_eq!(count, 0, "{count} allocations in 100 closed-loop cycles");
}

#[test]
fn the_pose_estimate_is_the_plants_pose_and_the_integrals_sum_the_errors() {
    let mut l = combined();
    let pose_p = [
        pv::V::X,
        pv::V::Y,
        pv::V::Z,
        pv::V::ROLL,
        pv::V::PITCH,
        pv::V::YAW,
    ]
    .map(|v| v as u32);
    let pose_c = cv::ESTIMATE.map(|v| v as u32);
    let (e, z) = (arr(cv::vr, cv::Array::E), arr(cv::vr, cv::Array::Z));
    let mut sum = [0.0; 6];
    let mut worst = 0.0f64;
    for n in 0..400 {
        assert!(l.cycle(n));
        for (s, e) in sum.iter_mut().zip(l.e) {
            *s += e * H;
        }
        // The plant has stepped on: give the controller its legs there and compare the
        // estimate with the plant's pose.
        let x = l.plant(&l.x_p.clone());
        assert_eq!(l.ctrl.set_real(&l.c_x_p.clone(), &x), fmi2Status::OK);
        let (a, b) = (l.plant(&pose_p), l.controller(&pose_c));
        worst = a
            .iter()
            .zip(&b)
            .map(|(a, b)| (a - b).abs())
            .fold(worst, f64::max);
    }
    assert!(worst < 1e-11, "estimate vs plant pose: {worst}");
    let zs = l.controller(&z);
    for k in 0..6 {
        assert!(
            (zs[k] - sum[k]).abs() <= 1e-15 + 1e-12 * sum[k].abs(),
            "z[{k}] {} vs Σe·h {}",
            zs[k],
            sum[k]
        );
    }
    // The loop tracks: the leg errors are small in the move.
    assert!(l.controller(&e).iter().all(|e| e.abs() < 0.25e-3));
}

#[test]
fn an_fmu_state_restores_the_controller_bit_for_bit() {
    let mut l = combined();
    for n in 0..120 {
        assert!(l.cycle(n));
    }
    let (sp, sc) = (l.plant.snapshot(), l.ctrl.snapshot());
    let bytes = l.ctrl.serialize(&sc);
    let run = |l: &mut Loop| -> Vec<f64> {
        let mut out = Vec::new();
        for n in 120..200 {
            assert!(l.cycle(n));
            out.extend(l.controller(&arr(cv::vr, cv::Array::IV)));
        }
        out
    };
    let first = run(&mut l);
    l.plant.restore(&sp);
    l.ctrl.restore(&sc);
    assert_eq!(first, run(&mut l), "restored in place");
    l.plant.restore(&sp);
    let back = l.ctrl.deserialize(&bytes).unwrap();
    l.ctrl.restore(&back);
    assert_eq!(first, run(&mut l), "restored from its bytes");
}

/// After the controller's step its outputs are those at the step's end (computed when read,
/// `Model::outputs_on_demand`): the same bits whether read at once or after the same legs are
/// set again (a set computes them at once), through the move.
#[test]
fn outputs_read_after_a_step_are_those_at_its_end() {
    let mut l = combined();
    let outputs: Vec<u32> = [cv::Array::IV, cv::Array::E, cv::Array::XRef, cv::Array::Z]
        .into_iter()
        .flat_map(|a| arr(cv::vr, a))
        .chain([cv::V::X_EST as u32, cv::V::Z_EST as u32])
        .collect();
    let (c_x_p, c_v_p) = (l.c_x_p, l.c_v_p);
    let x_ref = arr(cv::vr, cv::Array::XRef);
    let start = l.controller(&x_ref);
    for n in 0..300 {
        assert!(l.cycle(n));
        let at_once = l.controller(&outputs);
        let (x, v) = (l.controller(&c_x_p), l.controller(&c_v_p));
        assert_eq!(l.ctrl.set_real(&c_x_p, &x), fmi2Status::OK);
        assert_eq!(l.ctrl.set_real(&c_v_p, &v), fmi2Status::OK);
        let after_set = l.controller(&outputs);
        let bits = |y: &[f64]| y.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&at_once), bits(&after_set), "step {n}");
    }
    assert_ne!(l.controller(&x_ref), start, "the reference did not move");
}
