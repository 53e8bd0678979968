//! The two Stewart platform FMUs (`dist/StewartPlatform.fmu`, `dist/StewartController.fmu`)
//! as wholes, through the C API, against `stewart.md`: the statics at home and a hold that
//! keeps the pose, the workspace rules (an initial pose, a generated reference and an external
//! reference out of reach are refused, naming the leg or the workspace), leg displacements
//! that no pose has, the controller's direct feedthrough, cavitation per leg, and FMU states of
//! a closed loop mid-run. The geometry below is written from `stewart.md` (not from the
//! implementation) to check poses against leg displacements. The generic FMI rules for these
//! FMUs are in the other test binaries (`Which::ALL`).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use common::*;

// ---- the geometry of stewart.md with its defaults -------------------------------------------

const R_A: f64 = 0.80;
const R_B: f64 = 0.50;
const H_C: f64 = 0.10;
const L_0: f64 = 1.00;
const STROKE: f64 = 0.30;

type V3 = [f64; 3];

fn deg(x: f64) -> f64 {
    x.to_radians()
}

/// Base joint `a_k` and platform joint `b_k` (platform frame) of leg k = 0…5.
fn joints(k: usize) -> (V3, V3) {
    let beta = deg(12.0);
    let a = [
        -beta,
        beta,
        deg(120.0) - beta,
        deg(120.0) + beta,
        deg(240.0) - beta,
        deg(240.0) + beta,
    ][k];
    let b = [
        deg(300.0) + beta,
        deg(60.0) - beta,
        deg(60.0) + beta,
        deg(180.0) - beta,
        deg(180.0) + beta,
        deg(300.0) - beta,
    ][k];
    (
        [R_A * a.cos(), R_A * a.sin(), 0.0],
        [R_B * b.cos(), R_B * b.sin(), -H_C],
    )
}

/// `R = Rz(yaw)·Ry(pitch)·Rx(roll)` applied to `v`.
fn rotate(roll: f64, pitch: f64, yaw: f64, v: V3) -> V3 {
    let (sx, cx) = roll.sin_cos();
    let (sy, cy) = pitch.sin_cos();
    let (sz, cz) = yaw.sin_cos();
    let v = [v[0], cx * v[1] - sx * v[2], sx * v[1] + cx * v[2]];
    let v = [cy * v[0] + sy * v[2], v[1], -sy * v[0] + cy * v[2]];
    [cz * v[0] - sz * v[1], sz * v[0] + cz * v[1], v[2]]
}

/// The home height of the centre of mass: every leg at mid-stroke, R = I.
fn z_home() -> f64 {
    let (a, b) = joints(0);
    let span = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
    let l_mid = L_0 + 0.5 * STROKE;
    H_C + (l_mid * l_mid - span * span).sqrt()
}

/// The piston displacements `x_k = |p + R·b_k − a_k| − l_0` of the pose `d` (displacement
/// from home: x, y, z, roll, pitch, yaw).
fn leg_displacements(d: &[f64]) -> [f64; 6] {
    let p = [d[0], d[1], z_home() + d[2]];
    std::array::from_fn(|k| {
        let (a, b) = joints(k);
        let rb = rotate(d[3], d[4], d[5], b);
        let l: f64 = (0..3)
            .map(|i| (p[i] + rb[i] - a[i]).powi(2))
            .sum::<f64>()
            .sqrt();
        l - L_0
    })
}

// ---- helpers --------------------------------------------------------------------------------

/// Value references of `name[1]` … `name[6]`.
fn legs(fmu: &Fmu, name: &str) -> Vec<u32> {
    (1..=6).map(|k| vr(fmu, &format!("{name}[{k}]"))).collect()
}

/// Value references of the named variables.
fn vrs(fmu: &Fmu, names: &[&str]) -> Vec<u32> {
    names.iter().map(|n| vr(fmu, n)).collect()
}

const POSE: [&str; 6] = ["x", "y", "z", "roll", "pitch", "yaw"];
const ESTIMATE: [&str; 6] = [
    "x_est",
    "y_est",
    "z_est",
    "roll_est",
    "pitch_est",
    "yaw_est",
];

fn set_all(inst: &Instance, vrs: &[u32], values: &[f64]) -> Status {
    inst.set_real(vrs, values).unwrap()
}

fn set_integer(inst: &Instance, fmu: &Fmu, name: &str, value: i32) {
    assert_eq!(
        inst.set_integer(&[vr(fmu, name)], &[value]).unwrap(),
        Status::Ok,
        "{name} = {value}: {:?}",
        inst.log()
    );
}

/// TaskReference items (stewart.md: external, hold, quintic, sine).
const EXTERNAL: i32 = 1;
const HOLD: i32 = 2;
const SINE: i32 = 4;

/// Setup and fmi2EnterInitializationMode (both must be OK); returns the status of
/// fmi2ExitInitializationMode.
fn try_initialize(inst: &Instance) -> Status {
    assert_eq!(inst.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(
        inst.enter_initialization_mode(),
        Status::Ok,
        "{:?}",
        inst.log()
    );
    inst.exit_initialization_mode()
}

/// The records of `log` that are not call traces.
fn messages(log: &[LogRecord]) -> Vec<&LogRecord> {
    log.iter().filter(|r| r.category != "logCalls").collect()
}

// ---- (1) statics at home and a hold ---------------------------------------------------------

#[test]
fn the_platform_starts_at_home_in_equilibrium_and_the_hold_currents_keep_it_there() {
    let fmu = open(Which::StewartPlant, "home");
    let inst = initialized(&fmu, "home");
    let g = |name: &str| get(&inst, vr(&fmu, name));

    // stewart.md "Reference values" to 5 significant digits: z_home = 1.139093 m, every leg
    // force 452.378 N, p_1 = 36.722 bar, p_2 = 74.278 bar, i_hold = -0.02798 mA.
    let digits5 = |what: &str, got: f64, want: f64| {
        assert!(
            (got - want).abs() <= 5e-5 * want.abs(),
            "{what} = {got}, stewart.md {want}"
        );
    };
    let z = g("z_home");
    digits5("z_home", z, 1.139093);
    assert!(
        (z - z_home()).abs() < 1e-12,
        "z_home = {z}, from the geometry {}",
        z_home()
    );
    for k in 1..=6 {
        let leg = |name: &str| g(&format!("{name}[{k}]"));
        digits5(&format!("i_hold[{k}] (mA)"), leg("i_hold") * 1e3, -0.02798);
        digits5(&format!("F_leg[{k}]"), leg("F_leg"), 452.378);
        digits5(&format!("p_1[{k}] (bar)"), leg("p_1") * 1e-5, 36.722);
        digits5(&format!("p_2[{k}] (bar)"), leg("p_2") * 1e-5, 74.278);
        assert!(
            (leg("x_p") - 0.15).abs() < 1e-12,
            "x_p[{k}] = {}: mid-stroke at home",
            leg("x_p")
        );
        assert_eq!(leg("v_p"), 0.0, "v_p[{k}]");
    }
    let pose = get_all(&inst, &vrs(&fmu, &POSE));
    assert!(
        pose.iter().all(|p| p.abs() < 1e-12),
        "home is all zeros: {pose:?}"
    );
    let twist = get_all(
        &inst,
        &vrs(
            &fmu,
            &["v_x", "v_y", "v_z", "omega_x", "omega_y", "omega_z"],
        ),
    );
    assert!(twist.iter().all(|v| *v == 0.0), "at rest: {twist:?}");
    let k_1 = g("K_1");
    assert!((k_1 - g("Q_N") / (g("i_N") * g("dp_N").sqrt())).abs() <= 1e-12 * k_1);

    // Holding i_v[k] = i_hold[k] for 0.5 s keeps the pose within 1 µm and 1 µrad of home.
    let i_hold = get_all(&inst, &legs(&fmu, "i_hold"));
    assert_eq!(set_all(&inst, &legs(&fmu, "i_v"), &i_hold), Status::Ok);
    let pose_vrs = vrs(&fmu, &POSE);
    let mut t = 0.0;
    let mut worst = [0.0f64; 6];
    for _ in 0..500 {
        t = steps(&inst, t, 1e-3, 1);
        for (w, p) in worst.iter_mut().zip(get_all(&inst, &pose_vrs)) {
            *w = w.max(p.abs());
        }
    }
    assert!((t - 0.5).abs() < 1e-9);
    assert!(
        worst[..3].iter().all(|d| *d < 1e-6),
        "position drifted: {worst:?} m"
    );
    assert!(
        worst[3..].iter().all(|a| *a < 1e-6),
        "attitude drifted: {worst:?} rad"
    );
    let x_p = get_all(&inst, &legs(&fmu, "x_p"));
    assert!(x_p.iter().all(|x| (x - 0.15).abs() < 1e-6), "{x_p:?}");
    assert!(
        messages(&inst.log()).iter().all(|r| r.status == Status::Ok),
        "{:?}",
        inst.log()
    );
}

#[test]
fn the_platform_outputs_a_pose_whose_legs_are_its_piston_displacements() {
    // Off home (x_0 … yaw_0) and after a run with different currents per leg.
    let fmu = open(Which::StewartPlant, "kinematics");
    let inst = fmu.instantiate("kinematics", false, true).unwrap();
    let d_0 = [0.02, -0.01, 0.05, deg(2.0), deg(-3.0), deg(4.0)];
    let names = ["x_0", "y_0", "z_0", "roll_0", "pitch_0", "yaw_0"];
    assert_eq!(set_all(&inst, &vrs(&fmu, &names), &d_0), Status::Ok);
    start(&inst);
    let (pose_vrs, x_p) = (vrs(&fmu, &POSE), legs(&fmu, "x_p"));
    let pose = get_all(&inst, &pose_vrs);
    for (p, d) in pose.iter().zip(d_0) {
        assert!(
            (p - d).abs() < 1e-12,
            "the initial pose {pose:?} is not {d_0:?}"
        );
    }
    let check = |when: &str| {
        let pose = get_all(&inst, &pose_vrs);
        let legs = get_all(&inst, &x_p);
        for (k, (x, want)) in legs.iter().zip(leg_displacements(&pose)).enumerate() {
            assert!(
                (x - want).abs() < 1e-9,
                "{when}: x_p[{}] = {x}, the pose {pose:?} has {want}",
                k + 1
            );
        }
    };
    check("at initialisation");
    let (t, _) = run_signals(Which::StewartPlant, &fmu, &inst, 0.0, 1e-3, 200);
    check(&format!("at t = {t}"));
    let moved = get_all(&inst, &pose_vrs);
    assert!(
        moved.iter().zip(d_0).any(|(p, d)| (p - d).abs() > 1e-4),
        "the platform moved: {moved:?}"
    );
}

// ---- (2) an initial pose outside the workspace ----------------------------------------------

#[test]
fn an_initial_pose_outside_the_workspace_is_refused_at_initialization_naming_the_leg() {
    let fmu = open(Which::StewartPlant, "workspace");
    let inst = fmu.instantiate("workspace", false, true).unwrap();
    // z_0 = 0.3 m lifts every leg beyond its stroke; roll_0 = 80° retracts leg 1 below 0.
    for (name, value) in [("z_0", 0.3), ("roll_0", deg(80.0)), ("x_0", -0.5)] {
        // Accepted when set: the pose is checked against the workspace at initialization.
        set_ok(&inst, vr(&fmu, name), value);
        let s = try_initialize(&inst);
        let log = inst.take_log();
        assert_eq!(s, Status::Error, "{name} = {value}: {log:#?}");
        let refusal = log.iter().find(|r| {
            r.status == Status::Error && r.message.contains("fmi2ExitInitializationMode")
        });
        let refusal =
            refusal.unwrap_or_else(|| panic!("{name} = {value}: no error logged: {log:#?}"));
        let m = &refusal.message;
        assert!(m.contains("initial pose") && m.contains(name), "{m}");
        let leg = (1..=6).find(|k| m.contains(&format!("leg {k}")));
        assert!(
            leg.is_some() && m.contains("stroke"),
            "the message must name the leg: {m}"
        );
        assert_error_state(&inst, vr(&fmu, "i_v[1]"), vr(&fmu, "x_p[1]"));
        assert_eq!(inst.reset(), Status::Ok);
    }
    // Just inside: accepted.
    set_ok(&inst, vr(&fmu, "z_0"), 0.12);
    assert_eq!(try_initialize(&inst), Status::Ok, "{:?}", inst.log());
    let x_p = get_all(&inst, &legs(&fmu, "x_p"));
    assert!(x_p.iter().all(|x| *x > 0.25 && *x < STROKE), "{x_p:?}");
}

// ---- (3) a generated reference outside the workspace ----------------------------------------

#[test]
fn the_controller_refuses_a_generated_reference_that_leaves_the_workspace_at_initialization() {
    let fmu = open(Which::StewartController, "reference");
    let inst = fmu.instantiate("reference", false, true).unwrap();
    let cases: [(i32, &[(&str, f64)]); 4] = [
        // The default quintic (item 3) from home to z = 0.4 m.
        (3, &[("z_end", 0.4)]),
        (3, &[("x_end", 0.1), ("yaw_end", deg(50.0))]),
        (SINE, &[("amplitude_roll", deg(40.0))]),
        (HOLD, &[("z_start", -0.4)]),
    ];
    for (reference, settings) in cases {
        set_integer(&inst, &fmu, "reference", reference);
        for (name, value) in settings {
            set_ok(&inst, vr(&fmu, name), *value);
        }
        let s = try_initialize(&inst);
        let log = inst.take_log();
        assert_eq!(s, Status::Error, "{settings:?}: {log:#?}");
        expect_logged(
            &log,
            Status::Error,
            "fmi2ExitInitializationMode",
            &["workspace", "leg ", "stroke"],
        );
        assert_error_state(&inst, vr(&fmu, "x_p[1]"), vr(&fmu, "i_v[1]"));
        assert_eq!(inst.reset(), Status::Ok);
    }
    // stewart.md claim 2's quintic (x = +0.05 m, z = +0.10 m, pitch = +5°) is in reach.
    for (name, value) in [("x_end", 0.05), ("z_end", 0.10), ("pitch_end", deg(5.0))] {
        set_ok(&inst, vr(&fmu, name), value);
    }
    assert_eq!(try_initialize(&inst), Status::Ok, "{:?}", inst.log());
}

/// A quintic whose duration is below the resolution of t_start (1e-18 s at 0.02 s) is a jump
/// to its end pose: the initialization check must see that end pose (z = 0.4 m, out of
/// reach), not only samples that all round to t_start.
#[test]
fn a_quintic_shorter_than_the_time_resolution_is_checked_at_initialization_too() {
    let fmu = open(Which::StewartController, "short-quintic");
    let inst = fmu.instantiate("short-quintic", false, true).unwrap();
    for (name, value) in [("z_end", 0.4), ("t_start", 0.02), ("duration", 1e-18)] {
        set_ok(&inst, vr(&fmu, name), value);
    }
    let s = try_initialize(&inst);
    let log = inst.take_log();
    if s == Status::Ok {
        let mut t = 0.0;
        let statuses: Vec<Status> = (0..3)
            .map(|_| {
                let s = inst.do_step(t, 0.01, true);
                t += 0.01;
                s
            })
            .collect();
        panic!(
            "the out-of-reach quintic was accepted at initialization; steps: {statuses:?}; {:#?}",
            messages(&inst.log())
        );
    }
    expect_logged(
        &log,
        Status::Error,
        "fmi2ExitInitializationMode",
        &["workspace"],
    );
}

// ---- (4) an external reference out of reach -------------------------------------------------

#[test]
fn an_unreachable_external_reference_is_refused_when_set_and_the_previous_value_kept() {
    let fmu = open(Which::StewartController, "external");
    let inst = fmu.instantiate("external", false, true).unwrap();
    set_integer(&inst, &fmu, "reference", EXTERNAL);
    start(&inst);
    let (x_des, z_des, roll_des) = (vr(&fmu, "x_des"), vr(&fmu, "z_des"), vr(&fmu, "roll_des"));
    let x_p = legs(&fmu, "x_p");
    assert_eq!(set_all(&inst, &x_p, &[0.15; 6]), Status::Ok);
    set_ok(&inst, x_des, 0.01);
    let t = steps(&inst, 0.0, 1e-3, 5);
    let outputs = real_outputs(&fmu);
    let x_ref = legs(&fmu, "x_ref");
    // x_ref is the inverse kinematics of the external pose.
    let mut pose = [0.0; 6];
    pose[0] = 0.01;
    for (x, want) in get_all(&inst, &x_ref).iter().zip(leg_displacements(&pose)) {
        assert!(
            (x - want).abs() < 1e-9,
            "x_ref = {x}, stewart.md geometry {want}"
        );
    }
    let good = inst.get_fmu_state().unwrap();
    for (input, value, name) in [
        (x_des, 1.0, "x_des"),
        (z_des, 0.4, "z_des"),
        (roll_des, deg(60.0), "roll_des"),
    ] {
        let before_input = get(&inst, input);
        let before = bits(&get_all(&inst, &outputs));
        let s = set(&inst, input, value);
        expect_error(
            &inst,
            s,
            "fmi2SetReal",
            &[&format!("{name} = {value}"), "out of reach", "leg "],
        );
        assert_eq!(
            get(&inst, input).to_bits(),
            before_input.to_bits(),
            "{name}: the refused value must not be stored"
        );
        assert_eq!(
            bits(&get_all(&inst, &outputs)),
            before,
            "{name}: the outputs changed"
        );
        assert_error_state(&inst, x_p[0], outputs[0]);
        // The state from before the refusal restores the run, which continues.
        assert_eq!(inst.set_fmu_state(&good).unwrap(), Status::Ok);
        assert_eq!(get_real_time(&inst), t);
        set_ok(
            &inst,
            input,
            if name == "roll_des" { deg(2.0) } else { 0.02 },
        );
        steps(&inst, t, 1e-3, 1);
        assert_eq!(inst.set_fmu_state(&good).unwrap(), Status::Ok);
    }
    drop(good);
    // Set before initialization, it is refused at initialization.
    assert_eq!(inst.reset(), Status::Ok);
    set_integer(&inst, &fmu, "reference", EXTERNAL);
    set_ok(&inst, z_des, 0.4);
    let s = try_initialize(&inst);
    expect_error(
        &inst,
        s,
        "fmi2ExitInitializationMode",
        &["out of reach", "leg "],
    );
}

// ---- (5) leg displacements that no pose has -------------------------------------------------

#[test]
fn leg_displacements_without_a_pose_are_discarded_never_answered_with_nan() {
    let fmu = open(Which::StewartController, "no-pose");
    let inst = initialized(&fmu, "no-pose");
    let x_p = legs(&fmu, "x_p");
    let outputs = real_outputs(&fmu);
    let estimate = vrs(&fmu, &ESTIMATE);

    // Displacements a pose has, even far from home (leg 1 at 0.29 m, the others at 0): the
    // estimate's legs are the measured ones.
    for q in [
        [0.15; 6],
        [0.29, 0.0, 0.0, 0.0, 0.0, 0.0],
        [0.3, 0.0, 0.3, 0.0, 0.3, 0.0],
    ] {
        assert_eq!(
            set_all(&inst, &x_p, &q),
            Status::Ok,
            "{q:?}: {:?}",
            inst.log()
        );
        let pose = get_all(&inst, &estimate);
        for (k, (x, want)) in q.iter().zip(leg_displacements(&pose)).enumerate() {
            assert!(
                (x - want).abs() < 1e-9,
                "{q:?}: the estimate {pose:?} has x_p[{}] = {want}",
                k + 1
            );
        }
        assert!(get_all(&inst, &outputs).iter().all(|v| v.is_finite()));
        steps(&inst, get_real_time(&inst), 1e-3, 1);
    }

    // No pose: leg 1 longer than leg 2 by more than |a_1 a_2| + |b_1 b_2| (1.08 m); all legs
    // at 0.1 m; alternating ±5 m.
    let no_pose: [[f64; 6]; 3] = [
        [2.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [-0.9; 6],
        [5.0, -5.0, 5.0, -5.0, 5.0, -5.0],
    ];
    for q in no_pose {
        reset_and_start(&inst);
        assert_eq!(set_all(&inst, &x_p, &[0.15; 6]), Status::Ok);
        let t = steps(&inst, 0.0, 1e-3, 2);
        let before = bits(&get_all(&inst, &outputs));
        let before_x_p = bits(&get_all(&inst, &x_p));
        let s = set_all(&inst, &x_p, &q);
        let log = inst.take_log();
        // stewart.md: a forward kinematics that fails is a logged discard. The values are not
        // taken, the outputs stay, and the instance goes on from where it was.
        assert_eq!(s, Status::Discard, "{q:?}: {log:#?}");
        expect_logged(
            &log,
            Status::Discard,
            "fmi2SetReal",
            &["x_p[1]", "forward kinematics"],
        );
        assert_eq!(
            bits(&get_all(&inst, &x_p)),
            before_x_p,
            "{q:?}: the discarded values were stored"
        );
        assert_eq!(
            bits(&get_all(&inst, &outputs)),
            before,
            "{q:?}: the outputs changed"
        );
        assert_eq!(
            inst.do_step(t, 1e-3, true),
            Status::Ok,
            "{q:?}: {:?}",
            inst.take_log()
        );
    }
    // The same displacements before initialization: refused at initialization.
    for q in no_pose {
        assert_eq!(inst.reset(), Status::Ok);
        assert_eq!(set_all(&inst, &x_p, &q), Status::Ok);
        let s = try_initialize(&inst);
        expect_error(
            &inst,
            s,
            "fmi2ExitInitializationMode",
            &["forward kinematics"],
        );
    }
}

fn get_real_time(inst: &Instance) -> f64 {
    let (s, t) = inst.get_real_status(StatusKind::LastSuccessfulTime);
    assert_eq!(s, Status::Ok);
    t
}

// ---- the controller's feedthrough -----------------------------------------------------------

#[test]
fn the_controller_feeds_the_measured_legs_through_and_takes_its_gains_at_once() {
    let fmu = open(Which::StewartController, "feedthrough");
    let inst = fmu.instantiate("feedthrough", false, true).unwrap();
    set_integer(&inst, &fmu, "reference", HOLD);
    start(&inst);
    let (x_p, v_p, i_v, e) = (
        legs(&fmu, "x_p"),
        legs(&fmu, "v_p"),
        legs(&fmu, "i_v"),
        legs(&fmu, "e"),
    );
    let x_ref = legs(&fmu, "x_ref");
    let current = |q: [f64; 6], qd: [f64; 6]| {
        assert_eq!(set_all(&inst, &x_p, &q), Status::Ok, "{:?}", inst.log());
        assert_eq!(set_all(&inst, &v_p, &qd), Status::Ok, "{:?}", inst.log());
        get_all(&inst, &i_v)
    };
    // The hold reference is home: every leg at mid-stroke.
    for x in get_all(&inst, &x_ref) {
        assert!((x - 0.15).abs() < 1e-12, "x_ref = {x}");
    }
    let at_home = current([0.15; 6], [0.0; 6]);
    assert!(
        at_home.iter().all(|i| i.abs() < 1e-9),
        "no error, no flow: {at_home:?}"
    );
    let mut q = [0.15; 6];
    q[0] = 0.149;
    let one_mm = current(q, [0.0; 6]);
    let errors = get_all(&inst, &e);
    assert!(
        (errors[0] - 0.001).abs() < 1e-12 && errors[1..].iter().all(|e| e.abs() < 1e-12),
        "e = x_ref - x_p: {errors:?}"
    );
    assert!(one_mm[0] > 0.0, "leg 1 behind extends: {one_mm:?}");
    q[0] = 0.148;
    let two_mm = current(q, [0.0; 6]);
    let ratio = two_mm[0] / one_mm[0];
    assert!(
        (1.7..2.3).contains(&ratio),
        "about proportional to the error: {ratio}"
    );
    q[0] = 0.151;
    assert!(current(q, [0.0; 6])[0] < 0.0, "leg 1 ahead retracts");
    q[0] = 0.148;
    let mut qd = [0.0; 6];
    qd[0] = -0.01;
    assert_ne!(current(q, qd)[0], two_mm[0], "v_p feeds through too");
    assert_eq!(get_real_time(&inst), 0.0, "no step was made");
    // omega is tunable: half the frequency, about half the current at zero integral.
    set_ok(&inst, vr(&fmu, "omega"), 5.0 * std::f64::consts::PI);
    let slower = current(q, [0.0; 6]);
    let ratio = slower[0] / two_mm[0];
    assert!((0.4..0.6).contains(&ratio), "omega halved: {ratio}");
    steps(&inst, 0.0, 1e-3, 2);
    let s = set(&inst, vr(&fmu, "m_pl"), 300.0);
    expect_error(&inst, s, "fmi2SetReal", &["m_pl", "cannot be set"]);
}

// ---- cavitation per leg ---------------------------------------------------------------------

#[test]
fn cavitating_follows_every_legs_chambers_and_warns_naming_the_leg() {
    let fmu = open(Which::StewartPlant, "cavitation");
    let inst = initialized(&fmu, "cavitation");
    // Full retraction on legs 1 and 2 only (30 ms): their rod side is fed, their cap side
    // drains.
    let mut i = [STEWART_I_HOLD; 6];
    i[0] = -0.015;
    i[1] = -0.015;
    assert_eq!(set_all(&inst, &legs(&fmu, "i_v"), &i), Status::Ok);
    let (p_1, p_2) = (legs(&fmu, "p_1"), legs(&fmu, "p_2"));
    let cavitating = vr(&fmu, "cavitating");
    let mut t = 0.0;
    let mut raised = 0;
    for _ in 0..30 {
        t = steps(&inst, t, 1e-3, 1);
        let mut flag = [false];
        assert_eq!(
            inst.get_boolean(&[cavitating], &mut flag).unwrap(),
            Status::Ok
        );
        let lowest = get_all(&inst, &p_1)
            .into_iter()
            .chain(get_all(&inst, &p_2))
            .fold(f64::INFINITY, f64::min);
        assert_eq!(
            flag[0],
            lowest < 0.3e5,
            "t = {t}: lowest chamber {lowest} Pa"
        );
        assert!(
            lowest > 0.0,
            "entrained air keeps the pressures positive: {lowest}"
        );
        raised += usize::from(flag[0]);
    }
    assert!(raised > 0, "no leg cavitated");
    let log = inst.take_log();
    let warned: Vec<&LogRecord> = log
        .iter()
        .filter(|r| r.status == Status::Warning && r.message.contains("cavitation at t = "))
        .collect();
    assert!(!warned.is_empty(), "{:#?}", messages(&log));
    for r in &warned {
        assert!(
            r.message.contains(" in leg 1") || r.message.contains(" in leg 2"),
            "only legs 1 and 2 are driven: {}",
            r.message
        );
        assert_eq!(r.category, "logStatusWarning");
    }
}

// ---- (6) FMU states of a closed loop mid-run ------------------------------------------------

/// A closed loop of the two Stewart FMUs: plant x_p[k], v_p[k] → controller, controller
/// i_v[k] → plant, at 1 ms.
struct Loop<'a> {
    plant: &'a Loaded,
    controller: &'a Loaded,
    p: Instance,
    c: Instance,
    /// The time (a cell: FMU states borrow the instances).
    t: std::cell::Cell<f64>,
}

impl<'a> Loop<'a> {
    /// Both instances made; the controller's reference is stewart.md claim 2's quintic, moved to
    /// t_start = 0.05 s over 0.3 s, so the platform moves between 0.1 s and 0.2 s.
    fn new(plant: &'a Loaded, controller: &'a Loaded, name: &str) -> Loop<'a> {
        let p = plant
            .instantiate(&format!("{name}-plant"), false, true)
            .unwrap();
        let c = controller
            .instantiate(&format!("{name}-controller"), false, true)
            .unwrap();
        for (n, v) in [
            ("x_end", 0.05),
            ("z_end", 0.10),
            ("pitch_end", deg(5.0)),
            ("t_start", 0.05),
            ("duration", 0.3),
        ] {
            set_ok(&c, vr(controller, n), v);
        }
        Loop {
            plant,
            controller,
            p,
            c,
            t: std::cell::Cell::new(0.0),
        }
    }

    /// The plant initialised, then the controller initialised on the plant's legs.
    fn start(&mut self) {
        start(&self.p);
        assert_eq!(self.c.setup_experiment(None, 0.0, None), Status::Ok);
        assert_eq!(self.c.enter_initialization_mode(), Status::Ok);
        self.feed_back();
        assert_eq!(
            self.c.exit_initialization_mode(),
            Status::Ok,
            "{:?}",
            self.c.log()
        );
        self.command();
    }

    fn feed_back(&self) {
        for name in ["x_p", "v_p"] {
            let values = get_all(&self.p, &legs(self.plant, name));
            assert_eq!(
                set_all(&self.c, &legs(self.controller, name), &values),
                Status::Ok,
                "{:?}",
                self.c.log()
            );
        }
    }

    fn command(&self) {
        let i_v = get_all(&self.c, &legs(self.controller, "i_v"));
        assert_eq!(
            set_all(&self.p, &legs(self.plant, "i_v"), &i_v),
            Status::Ok,
            "{:?}",
            self.p.log()
        );
    }

    /// `n` steps of 1 ms; the bits of every Real output of both after each.
    fn run(&self, n: usize) -> Vec<u64> {
        let (po, co) = (real_outputs(self.plant), real_outputs(self.controller));
        let mut out = Vec::with_capacity(n * (po.len() + co.len()));
        for _ in 0..n {
            let t = self.t.get();
            for inst in [&self.p, &self.c] {
                assert_eq!(
                    inst.do_step(t, 1e-3, true),
                    Status::Ok,
                    "t = {t}: {:?}",
                    inst.log()
                );
            }
            self.t.set(t + 1e-3);
            self.feed_back();
            self.command();
            out.extend(bits(&get_all(&self.p, &po)));
            out.extend(bits(&get_all(&self.c, &co)));
        }
        out
    }
}

#[test]
fn fmu_states_of_a_closed_loop_mid_run_continue_bit_for_bit_restored_and_deserialized() {
    let (plant, controller) = (
        open(Which::StewartPlant, "loop"),
        open(Which::StewartController, "loop"),
    );
    let mut run = Loop::new(&plant, &controller, "loop");
    run.start();
    run.run(100);
    let t = run.t.get();
    assert!((t - 0.1).abs() < 1e-9);
    let (sp, sc) = (
        run.p.get_fmu_state().unwrap(),
        run.c.get_fmu_state().unwrap(),
    );
    let (bp, bc) = (
        run.p.serialize_fmu_state(&sp).unwrap(),
        run.c.serialize_fmu_state(&sc).unwrap(),
    );
    let first = run.run(100);
    // The loop moved the platform and tracks the quintic (stewart.md claim 2: < 0.25 mm).
    let z = get(&run.p, vr(&plant, "z"));
    assert!(z > 0.01, "the platform rose: z = {z}");
    let e = get_all(&run.c, &legs(&controller, "e"));
    assert!(e.iter().all(|e| e.abs() < 0.25e-3), "leg errors {e:?}");

    // Restored in the same instances: bit for bit, twice.
    for again in 0..2 {
        assert_eq!(run.p.set_fmu_state(&sp).unwrap(), Status::Ok);
        assert_eq!(run.c.set_fmu_state(&sc).unwrap(), Status::Ok);
        run.t.set(t);
        assert_eq!(get_real_time(&run.p), t);
        assert_eq!(get_real_time(&run.c), t);
        assert!(
            run.run(100) == first,
            "restore {again}: the closed loop continues differently"
        );
    }

    // Serialized, deserialized into fresh instances of other copies of the libraries.
    let (plant_2, controller_2) = (
        open(Which::StewartPlant, "loop-copy"),
        open(Which::StewartController, "loop-copy"),
    );
    let other = Loop::new(&plant_2, &controller_2, "other");
    let (dp, dc) = (
        other.p.deserialize_fmu_state(&bp).unwrap(),
        other.c.deserialize_fmu_state(&bc).unwrap(),
    );
    assert_eq!(
        other.p.serialize_fmu_state(&dp).unwrap(),
        bp,
        "plant: serialize ∘ deserialize"
    );
    assert_eq!(
        other.c.serialize_fmu_state(&dc).unwrap(),
        bc,
        "controller: serialize ∘ deserialize"
    );
    assert_eq!(
        other.p.set_fmu_state(&dp).unwrap(),
        Status::Ok,
        "{:?}",
        other.p.log()
    );
    assert_eq!(
        other.c.set_fmu_state(&dc).unwrap(),
        Status::Ok,
        "{:?}",
        other.c.log()
    );
    other.t.set(t);
    assert!(
        other.run(100) == first,
        "deserialized in other instances: the closed loop continues differently"
    );
    for inst in [&run.p, &run.c, &other.p, &other.c] {
        assert!(
            inst.log().iter().all(|r| r.status != Status::Error),
            "{:?}",
            inst.log()
        );
    }
}

#[test]
fn the_state_of_a_platform_driven_by_currents_continues_bit_for_bit_in_another_instance() {
    let fmu = open(Which::StewartPlant, "driven");
    let inst = initialized(&fmu, "driven");
    let (t, _) = run_signals(Which::StewartPlant, &fmu, &inst, 0.0, 1e-3, 100);
    let state = inst.get_fmu_state().unwrap();
    let bytes = inst.serialize_fmu_state(&state).unwrap();
    let (_, first) = run_signals(Which::StewartPlant, &fmu, &inst, t, 1e-3, 100);
    assert_eq!(inst.set_fmu_state(&state).unwrap(), Status::Ok);
    let (_, again) = run_signals(Which::StewartPlant, &fmu, &inst, t, 1e-3, 100);
    assert!(again == first, "restored: continues differently");
    let copy = open(Which::StewartPlant, "driven-copy");
    let other = copy.instantiate("other", false, true).unwrap();
    let restored = other.deserialize_fmu_state(&bytes).unwrap();
    assert_eq!(other.set_fmu_state(&restored).unwrap(), Status::Ok);
    let (_, elsewhere) = run_signals(Which::StewartPlant, &copy, &other, t, 1e-3, 100);
    assert!(
        elsewhere == first,
        "deserialized in another instance: continues differently"
    );
}

// ---- the error state and degenerate parameters ------------------------------------------------

/// In an error state entered before initialization (an fmi2DoStep in state instantiated),
/// fmi2GetReal, which FMI 2.0 §4.2.4 allows in the error state, answers OK with a finite value
/// (the platform's state before initialization has a unit quaternion).
#[test]
fn platform_reads_in_an_error_state_entered_before_initialization() {
    let fmu = open(Which::StewartPlant, "error-read");
    let inst = fmu.instantiate("error-read", false, true).unwrap();
    let s = inst.do_step(0.0, 1e-3, true);
    expect_error(&inst, s, "fmi2DoStep", &["illegal call sequence"]);
    let mut v = [f64::NAN];
    let s = inst.get_real(&[vr(&fmu, "x_p[1]")], &mut v).unwrap();
    assert_eq!(s, Status::Ok, "{:?}", inst.take_log());
    assert!(v[0].is_finite());
}

/// The same rule after fmi2ExitInitializationMode refused a hold reference out of reach
/// (z_start = -0.4 m): the read returns the values held and recomputes nothing (the model
/// could not).
#[test]
fn controller_reads_in_the_error_state_of_a_failed_initialization() {
    let fmu = open(Which::StewartController, "error-read");
    let inst = fmu.instantiate("error-read", false, true).unwrap();
    set_integer(&inst, &fmu, "reference", HOLD);
    set_ok(&inst, vr(&fmu, "z_start"), -0.4);
    let s = try_initialize(&inst);
    expect_error(&inst, s, "fmi2ExitInitializationMode", &["workspace"]);
    let mut v = [f64::NAN];
    let s = inst.get_real(&[vr(&fmu, "i_v[1]")], &mut v).unwrap();
    assert_eq!(s, Status::Ok, "{:?}", inst.take_log());
}

/// `l_0` or `stroke` = 1e300 on both Stewart FMUs before initialization: the home height
/// (l_0 + stroke/2)² overflows, and a NaN Jacobian must never reach nalgebra's SVD, which does
/// not terminate on it. `l_0` is refused by fmi2SetReal itself; `stroke` is valid for the
/// actuator, and what it breaks is the platform's geometry, a fault of the pair that
/// fmi2ExitInitializationMode reports (a later l_0 could mend it). Each case runs on a thread
/// and is given 10 s.
#[test]
fn a_huge_leg_length_or_stroke_is_refused_instead_of_hanging() {
    for which in Which::STEWART {
        for name in ["l_0", "stroke"] {
            let (done, wait) = std::sync::mpsc::channel();
            std::thread::spawn(move || {
                let fmu = open(which, "huge");
                let inst = fmu.instantiate("huge", false, true).unwrap();
                // If a call never returns, the thread spins until the process ends.
                let set_status = set(&inst, vr(&fmu, name), 1e300);
                let init_status = (set_status == Status::Ok).then(|| try_initialize(&inst));
                let _ = done.send((set_status, init_status, inst.take_log()));
            });
            match wait.recv_timeout(std::time::Duration::from_secs(10)) {
                Ok((set_status, init_status, log)) => match name {
                    "l_0" => {
                        assert_eq!(
                            set_status,
                            Status::Error,
                            "{which:?}: l_0 = 1e300 must be refused"
                        );
                        expect_logged(&log, Status::Error, "fmi2SetReal", &["l_0", "not finite"]);
                    }
                    _ => {
                        assert_eq!(
                            init_status,
                            Some(Status::Error),
                            "{which:?}: stroke = 1e300 must fail initialization: {log:#?}"
                        );
                        expect_logged(
                            &log,
                            Status::Error,
                            "fmi2ExitInitializationMode",
                            &["l_0", "not finite"],
                        );
                    }
                },
                Err(_) => panic!("{which:?}: {name} = 1e300 did not return within 10 s"),
            }
        }
    }
}
