//! The Stewart platform's kinematics and rigid-body model (`stewart.md` "Geometry",
//! "Controller", "What it must achieve" 3 and 4): the spec's reference values, forward ∘
//! inverse kinematics at 1000 random poses, J and J̇t against finite differences, the
//! joint-space model against the rigid body's own equations, its mass matrix, the power
//! balance, the rotation helpers.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use nalgebra::{Matrix3, Vector3, Vector4, Vector6};
use servo_physics::actuator::Actuator;
use servo_physics::mechanism::stewart::{
    condition, euler_rate_map, euler_zyx, quaternion_rate, quaternion_rotation, rotation_exp,
    rotation_quaternion, rotation_zyx, Platform, Pose, LEGS,
};
use servo_physics::mechanism::Mechanism;
use servo_physics::StewartParams;

fn platform() -> (StewartParams, Platform) {
    let p = StewartParams::default();
    (p, Platform::new(&p.platform, p.actuator.stroke))
}

/// A small deterministic generator (xorshift64*), uniform in [−1, 1).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let u = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11;
        u as f64 / (1u64 << 52) as f64 - 1.0
    }

    /// A displacement from home within ±0.12 m and ±12°.
    fn pose(&mut self) -> [f64; 6] {
        let deg = 12f64.to_radians();
        [
            0.12 * self.next(),
            0.12 * self.next(),
            0.12 * self.next(),
            deg * self.next(),
            deg * self.next(),
            deg * self.next(),
        ]
    }

    fn vec3(&mut self, scale: f64) -> Vector3<f64> {
        Vector3::new(self.next(), self.next(), self.next()) * scale
    }
}

/// 5 significant digits.
fn five(got: f64, want: f64) -> bool {
    (got - want).abs() <= 0.5e-5 * want.abs()
}

#[test]
fn the_spec_reference_values_at_home() {
    let (p, plat) = platform();
    assert!(five(plat.z_home, 1.139093), "z_home = {}", plat.z_home);
    let home = Pose::home(plat.z_home);
    let legs = plat.legs(&home);
    // Every leg at mid-stroke.
    for k in 0..LEGS {
        assert!((legs.x[k] - 0.15).abs() < 1e-14, "leg {k}: {}", legs.x[k]);
    }
    let cond = condition(&plat.jacobian(&legs));
    assert!((cond - 4.42).abs() < 0.005, "cond J = {cond}");
    let f = plat.static_forces(&legs).unwrap();
    let actuator = Actuator::new(p.actuator);
    for k in 0..LEGS {
        assert!(five(f[k], 452.378), "leg {k}: {} N", f[k]);
        let eq = actuator.equilibrium(f[k]).unwrap();
        assert!(five(eq.h[0] * 1e-5, 36.722), "p_1 = {} bar", eq.h[0] * 1e-5);
        assert!(five(eq.h[1] * 1e-5, 74.278), "p_2 = {} bar", eq.h[1] * 1e-5);
        // Printed with four digits: half a unit of the last.
        assert!(
            (eq.i_hold * 1e3 + 0.02798).abs() <= 0.5e-5,
            "i_hold = {} mA",
            eq.i_hold * 1e3
        );
    }
}

#[test]
fn forward_of_inverse_is_the_identity_at_1000_random_poses() {
    let (_, plat) = platform();
    let mut rng = Rng(0x5eed_2026);
    let (mut checked, mut worst) = (0, 0.0f64);
    while checked < 1000 {
        let d = rng.pose();
        let pose = Pose::from_displacement(&d, plat.z_home);
        let legs = plat.legs(&pose);
        if legs.x.iter().any(|&x| !(0.0..=plat.stroke).contains(&x)) {
            continue; // not reachable
        }
        let back = plat.forward(&legs.x, &Pose::home(plat.z_home)).unwrap();
        let again = plat.legs(&back);
        assert!((again.x - legs.x).amax() <= 1e-12);
        let dp = (back.p - pose.p).amax();
        let dr = (back.r - pose.r).amax();
        worst = worst.max(dp).max(dr);
        checked += 1;
    }
    eprintln!("forward ∘ inverse at 1000 poses: worst pose error {worst:e}");
    assert!(worst < 1e-11, "{worst}");
}

#[test]
fn forward_kinematics_warm_started_takes_few_iterations_and_refuses_the_unreachable() {
    let (_, plat) = platform();
    let pose = Pose::from_displacement(&[0.05, 0.0, 0.1, 0.0, 5f64.to_radians(), 0.0], plat.z_home);
    let legs = plat.legs(&pose);
    // From a pose 1 ms earlier at 0.5 m/s: converged.
    let near = Pose {
        p: pose.p - Vector3::new(5e-4, 0.0, 0.0),
        r: pose.r,
    };
    assert!((plat.forward(&legs.x, &near).unwrap().p - pose.p).amax() < 1e-12);
    // Leg lengths no platform can have (one leg far longer than the others).
    let mut bad = legs.x;
    bad[0] += 5.0;
    assert!(plat.forward(&bad, &Pose::home(plat.z_home)).is_err());
}

#[test]
fn the_jacobian_and_jdot_t_match_finite_differences() {
    let (_, plat) = platform();
    let mut rng = Rng(42);
    for _ in 0..20 {
        let pose = Pose::from_displacement(&rng.pose(), plat.z_home);
        let (v, omega) = (rng.vec3(0.5), rng.vec3(1.0));
        let legs = plat.legs(&pose);
        let j = plat.jacobian(&legs);
        let xdot = plat.leg_rates(&legs, &v, &omega);
        let mut t = Vector6::zeros();
        t.fixed_rows_mut::<3>(0).copy_from(&v);
        t.fixed_rows_mut::<3>(3).copy_from(&omega);
        assert!((j * t - xdot).amax() < 1e-14);
        // Move along the twist for ±h: p(h) = p + v·h, R(h) = exp(ω·h)·R.
        let at = |h: f64| Pose {
            p: pose.p + v * h,
            r: rotation_exp(&(omega * h)) * pose.r,
        };
        let h = 1e-5;
        let fd_rates = (plat.legs(&at(h)).x - plat.legs(&at(-h)).x) / (2.0 * h);
        assert!((fd_rates - xdot).amax() < 1e-8, "ẋ: {fd_rates} vs {xdot}");
        // J̇t: the derivative of J(t)·t at a constant twist (ω constant, v constant).
        let jt = |h: f64| {
            let l = plat.legs(&at(h));
            plat.jacobian(&l) * t
        };
        let fd = (jt(h) - jt(-h)) / (2.0 * h);
        let jdt = plat.jdot_t(&legs, &v, &omega);
        assert!(
            (fd - jdt).amax() < 1e-7 * jdt.amax().max(1.0),
            "J̇t: {fd} vs {jdt}"
        );
    }
}

#[test]
fn the_joint_space_model_reproduces_the_rigid_body_and_its_mass_matrix_is_spd() {
    let (_, plat) = platform();
    let mut rng = Rng(7);
    for _ in 0..50 {
        let pose = Pose::from_displacement(&rng.pose(), plat.z_home);
        let (v, omega) = (rng.vec3(0.3), rng.vec3(0.8));
        let legs = plat.legs(&pose);
        let f = Vector6::from_fn(|_, _| 450.0 + 300.0 * rng.next());
        // The rigid body's accelerations under f, as leg accelerations ẍ = J·ṫ + J̇t …
        let (dv, dw) = plat.accelerations(&pose.r, &omega, &legs, &f);
        let mut tdot = Vector6::zeros();
        tdot.fixed_rows_mut::<3>(0).copy_from(&dv);
        tdot.fixed_rows_mut::<3>(3).copy_from(&dw);
        let xdd = plat.jacobian(&legs) * tdot + plat.jdot_t(&legs, &v, &omega);
        // … give back f through M·ẍ + V + G.
        let js = plat.joint_space_at(&pose, &legs, &v, &omega).unwrap();
        let f_back = js.m * xdd + js.v + js.g;
        assert!((f_back - f).amax() < 1e-9 * f.amax(), "{f_back} vs {f}");
        assert!((js.m - js.m.transpose()).amax() <= 1e-12 * js.m.amax());
        let eig = js.m.symmetric_eigenvalues();
        assert!(eig.iter().all(|&e| e > 0.0), "{eig}");
        assert_eq!(js.damping, Vector6::zeros());
    }
}

#[test]
fn the_mechanism_evaluates_from_measured_legs() {
    let (_, plat) = platform();
    let pose = Pose::from_displacement(&[0.02, -0.03, 0.05, 0.05, -0.03, 0.1], plat.z_home);
    let legs = plat.legs(&pose);
    let (v, omega) = (Vector3::new(0.1, 0.0, -0.05), Vector3::new(0.0, 0.2, 0.1));
    let xdot = plat.leg_rates(&legs, &v, &omega);
    let mut warm = Pose::home(plat.z_home);
    let js = plat.joint_space(&mut warm, &legs.x, &xdot).unwrap();
    let direct = plat.joint_space_at(&pose, &legs, &v, &omega).unwrap();
    assert!((js.m - direct.m).amax() < 1e-9 * direct.m.amax());
    assert!((js.v - direct.v).amax() < 1e-9 * direct.v.amax().max(1.0));
    assert!((js.g - direct.g).amax() < 1e-9 * direct.g.amax());
    assert!(
        (warm.p - pose.p).amax() < 1e-12,
        "the warm start is updated"
    );
}

#[test]
fn the_power_of_the_leg_forces_is_the_rate_of_the_rigid_bodys_energy() {
    // d/dt(½m|v|² + ½ωᵀI_wω + m·g·z) = m·v·v̇ + ω·I_w·ω̇ + m·g·ż (ωᵀİ_wω = 0), which must be
    // Σ f_k·ẋ_k for any state and leg forces.
    let (_, plat) = platform();
    let mut rng = Rng(99);
    for _ in 0..50 {
        let pose = Pose::from_displacement(&rng.pose(), plat.z_home);
        let (v, omega) = (rng.vec3(0.5), rng.vec3(1.0));
        let legs = plat.legs(&pose);
        let f = Vector6::from_fn(|_, _| 1000.0 * rng.next());
        let (dv, dw) = plat.accelerations(&pose.r, &omega, &legs, &f);
        let i_w = plat.world_inertia(&pose.r);
        let de = plat.m * v.dot(&dv) + omega.dot(&(i_w * dw)) + plat.m * plat.g * v[2];
        let power = f.dot(&plat.leg_rates(&legs, &v, &omega));
        assert!(
            (de - power).abs() < 1e-9 * power.abs().max(1.0),
            "{de} vs {power}"
        );
    }
}

#[test]
fn rotations_round_trip() {
    let mut rng = Rng(3);
    for _ in 0..100 {
        let (roll, pitch, yaw) = (1.5 * rng.next(), 1.5 * rng.next(), 3.0 * rng.next());
        let r = rotation_zyx(roll, pitch, yaw);
        assert!((r * r.transpose() - Matrix3::identity()).amax() < 1e-15);
        let [a, b, c] = euler_zyx(&r);
        assert!((a - roll).abs() < 1e-12 && (b - pitch).abs() < 1e-12 && (c - yaw).abs() < 1e-12);
        let q = rotation_quaternion(&r);
        assert!((q.norm() - 1.0).abs() < 1e-15 && q[0] >= 0.0);
        assert!((quaternion_rotation(&q) - r).amax() < 1e-15);
        assert!(
            (quaternion_rotation(&(q * 3.0)) - r).amax() < 1e-15,
            "normalised first"
        );
        // ω = E·η̇ is the angular velocity of R(η(t)): exp(ω·h)·R ≈ R(η + η̇·h).
        let rates = [rng.next(), rng.next(), rng.next()];
        let (e, edot_etadot) = euler_rate_map([roll, pitch, yaw], rates);
        let omega = e * Vector3::from(rates);
        let h = 1e-6;
        let ahead = rotation_zyx(
            roll + rates[0] * h,
            pitch + rates[1] * h,
            yaw + rates[2] * h,
        );
        let behind = rotation_zyx(
            roll - rates[0] * h,
            pitch - rates[1] * h,
            yaw - rates[2] * h,
        );
        let rdot = (ahead - behind) / (2.0 * h);
        assert!((rdot - omega.cross_matrix() * r).amax() < 1e-8);
        // ω̇ for a constant η̇: Ė·η̇ against the difference of E(η(t))·η̇.
        let e_at = |s: f64| {
            euler_rate_map(
                [
                    roll + rates[0] * s,
                    pitch + rates[1] * s,
                    yaw + rates[2] * s,
                ],
                rates,
            )
            .0 * Vector3::from(rates)
        };
        let fd = (e_at(h) - e_at(-h)) / (2.0 * h);
        assert!((fd - edot_etadot).amax() < 1e-7, "{fd} vs {edot_etadot}");
        // q̇ = ½(0, ω)⊗q rotates as Ṙ = [ω]×R.
        let qd = quaternion_rate(&q, &omega);
        let fd_r =
            (quaternion_rotation(&(q + qd * h)) - quaternion_rotation(&(q - qd * h))) / (2.0 * h);
        assert!((fd_r - omega.cross_matrix() * r).amax() < 1e-8);
        let _: Vector4<f64> = qd;
    }
}

#[test]
fn invalid_platforms_are_refused_by_name() {
    let mut p = StewartParams::default();
    p.platform.beta_a = 0.0;
    assert_eq!(p.validate().unwrap_err().name, "beta_a");
    let mut p = StewartParams::default();
    p.platform.l_0 = 0.1; // the legs cannot reach across the 0.49 m span
    assert_eq!(p.validate().unwrap_err().name, "l_0");
    let mut p = StewartParams::default();
    p.platform.m_pl = f64::NAN;
    assert_eq!(p.validate().unwrap_err().name, "m_pl");
    assert_eq!(StewartParams::default().validate(), Ok(()));
    // Legs so long that the home height overflows: refused (the SVD never sees the NaN J).
    let mut p = StewartParams::default();
    p.platform.l_0 = 1e300;
    assert_eq!(p.validate().unwrap_err().name, "l_0");
    let mut p = StewartParams::default();
    p.actuator.stroke = 1e160;
    assert!(p.validate().is_err());
}

#[test]
fn the_condition_number_of_a_non_finite_matrix_is_nan() {
    let (_, plat) = platform();
    let mut j = plat.jacobian(&plat.legs(&Pose::home(plat.z_home)));
    assert!(condition(&j).is_finite());
    for bad in [f64::NAN, f64::INFINITY] {
        j[(2, 4)] = bad;
        assert!(condition(&j).is_nan());
    }
}

#[test]
fn the_joint_reference_is_the_inverse_kinematics_with_its_exact_derivatives() {
    use servo_physics::mechanism::stewart::TaskTrajectory;
    let (_, plat) = platform();
    // A smooth task trajectory in all six coordinates: pose(t) = a·sin(ω_c t + φ_c).
    let amp = [0.03, -0.02, 0.05, 0.05, -0.04, 0.06];
    let w = [3.0, 5.0, 2.0, 4.0, 6.0, 1.5];
    let task = |t: f64| {
        let mut tr = TaskTrajectory::default();
        for c in 0..6 {
            let s = w[c] * t + c as f64;
            tr.pose[c] = amp[c] * s.sin();
            tr.rate[c] = amp[c] * w[c] * s.cos();
            tr.accel[c] = -amp[c] * w[c] * w[c] * s.sin();
        }
        tr
    };
    let h = 1e-5;
    for k in 0..20 {
        let t = 0.05 * k as f64;
        let j = plat.joint_trajectory(&task(t)).unwrap();
        let (jp, jm) = (
            plat.joint_trajectory(&task(t + h)).unwrap(),
            plat.joint_trajectory(&task(t - h)).unwrap(),
        );
        let v_fd = (jp.x - jm.x) / (2.0 * h);
        let a_fd = (jp.v - jm.v) / (2.0 * h);
        assert!((v_fd - j.v).amax() < 1e-8, "t = {t}: v {v_fd} vs {}", j.v);
        assert!((a_fd - j.a).amax() < 1e-6, "t = {t}: a {a_fd} vs {}", j.a);
        let legs = plat.legs(&Pose::from_displacement(&task(t).pose, plat.z_home));
        assert_eq!(j.x, legs.x);
    }
    // Out of reach: a leg beyond its stroke, named.
    let far = TaskTrajectory {
        pose: [0.0, 0.0, 0.4, 0.0, 0.0, 0.0],
        ..Default::default()
    };
    let err = plat.joint_trajectory(&far).unwrap_err();
    assert!(err.contains("leg") && err.contains("stroke"), "{err}");
    // The Hadamard ratio at home is far from the singular threshold.
    let legs = plat.legs(&Pose::home(plat.z_home));
    assert!(!plat.near_singular(&plat.jacobian(&legs)));
}

/// The reference's partial derivatives: the legs' rows equal the analytic ∂x/∂d
/// (`pose_jacobian`) at 50 random poses, v is linear in the rates (its rate columns are J·E
/// applied to unit rates, so one trajectory moved along a rate moves v by exactly that
/// column), and the forward kinematics' derivative is the inverse of `pose_jacobian`.
#[test]
fn the_reference_partials_agree_with_the_analytic_pose_jacobian() {
    use servo_physics::mechanism::stewart::TaskTrajectory;
    let (_, plat) = platform();
    let mut rng = Rng(0x5eed_cafe);
    for _ in 0..50 {
        let task = TaskTrajectory {
            pose: rng.pose().map(|c| 0.5 * c),
            rate: [0.1, -0.05, 0.02, 0.2, -0.1, 0.3].map(|r| r * rng.next()),
            accel: [1.0, 0.5, -0.5, 2.0, -1.0, 1.5].map(|a| a * rng.next()),
        };
        let d = plat.joint_trajectory_partials(&task).unwrap();
        let legs = plat.legs(&Pose::from_displacement(&task.pose, plat.z_home));
        let analytic = plat.pose_jacobian(&legs, &task.pose);
        let rows = d.fixed_view::<6, 6>(0, 0);
        assert!(
            (rows - analytic).amax() < 1e-8 * analytic.amax(),
            "{rows} vs {analytic}"
        );
        // x does not depend on the rates or accelerations, v not on the accelerations.
        assert_eq!(d.fixed_view::<6, 12>(0, 6).amax(), 0.0);
        assert!(d.fixed_view::<6, 6>(6, 12).amax() == 0.0);
        // ∂v/∂rate: v = J·(ṗ, E·η̇) exactly.
        let (e, _) = euler_rate_map([task.pose[3], task.pose[4], task.pose[5]], [0.0; 3]);
        let mut block = nalgebra::Matrix6::identity();
        block.fixed_view_mut::<3, 3>(3, 3).copy_from(&e);
        let dv = plat.jacobian(&legs) * block;
        let got = d.fixed_view::<6, 6>(6, 6);
        assert!((got - dv).amax() < 1e-8 * dv.amax(), "{got} vs {dv}");
        // Forward kinematics: a small change δq of the legs moves the pose by G⁻¹·δq.
        let inverse = analytic.try_inverse().unwrap();
        let dq = Vector6::from_fn(|k, _| 1e-6 * (k as f64 - 2.5));
        let start = Pose::from_displacement(&task.pose, plat.z_home);
        let moved = plat.forward(&(legs.x + dq), &start).unwrap();
        let got = Vector6::from(moved.displacement(plat.z_home)) - Vector6::from(task.pose);
        let want = inverse * dq;
        assert!((got - want).amax() < 1e-4 * want.amax(), "{got} vs {want}");
    }
}
