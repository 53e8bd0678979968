//! The reference-shaped C test FMUs (`tests/c/reference/`, after the Modelica Association's
//! Reference FMUs) through the `Instance` API: BouncingBall loads despite its parameter
//! listed as a dependency and bounces (a state reset inside fmi2DoStep); Feedthrough passes
//! Real, Integer, Boolean, String and Enumeration values through and counts seconds.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use common::{build_reference_fmu, write_zip, Entry, TempDir};
use fmi_import::{Fmu, Instance, Severity, Status};

fn reference_fmu(model: &str) -> (TempDir, Fmu) {
    let tmp = TempDir::new(&format!("reference-{model}"));
    build_reference_fmu(tmp.path(), model);
    let fmu = Fmu::from_dir(tmp.path()).unwrap_or_else(|e| panic!("{model}: {e}"));
    (tmp, fmu)
}

fn vr(fmu: &Fmu, name: &str) -> u32 {
    fmu.value_reference(name).unwrap().0
}

fn initialize(inst: &Instance, stop: f64) {
    assert_eq!(inst.setup_experiment(None, 0.0, Some(stop)), Status::Ok);
    assert_eq!(inst.enter_initialization_mode(), Status::Ok);
    assert_eq!(inst.exit_initialization_mode(), Status::Ok);
}

fn real(inst: &Instance, vr: u32) -> f64 {
    let mut x = [f64::NAN];
    assert_eq!(inst.get_real(&[vr], &mut x).unwrap(), Status::Ok);
    x[0]
}

fn log_text(inst: &Instance) -> String {
    inst.log()
        .iter()
        .map(|r| r.message.clone())
        .collect::<Vec<_>>()
        .join("\n")
}

/// The ball's height and velocity at `t`, in closed form: flight k starts at the bounce time
/// t_k with the speed e^k·sqrt(2·|g|·h0) (k ≥ 1); it rests once a bounce leaves slower than
/// v_min.
fn ball(t: f64, h0: f64, g: f64, e: f64, v_min: f64) -> (f64, f64) {
    let fall = (2.0 * h0 / -g).sqrt();
    if t <= fall {
        return (h0 + 0.5 * g * t * t, g * t);
    }
    let (mut start, mut speed) = (fall, e * -g * fall);
    loop {
        if speed < v_min {
            return (0.0, 0.0);
        }
        let flight = 2.0 * speed / -g;
        if t <= start + flight {
            let s = t - start;
            return (speed * s + 0.5 * g * s * s, speed + g * s);
        }
        start += flight;
        speed *= e;
    }
}

#[test]
fn bouncing_ball_loads_with_its_dependency_warning_and_bounces() {
    let (_tmp, fmu) = reference_fmu("BouncingBall");
    // The one breach: der(v) lists the parameter g as a dependency.
    let warnings = fmu.warnings();
    assert_eq!(warnings.len(), 1, "{warnings:#?}");
    let w = &warnings[0];
    assert_eq!((w.severity, w.section), (Severity::Warn, "2.2.8"));
    assert!(
        w.message.contains("Derivatives: Unknown variable \"der(v)\" (index 5): dependency variable \"g\" (index 6) is not a Known"),
        "{w}"
    );

    let (h, v, der_h, der_v, e) = (
        vr(&fmu, "h"),
        vr(&fmu, "v"),
        vr(&fmu, "der(h)"),
        vr(&fmu, "der(v)"),
        vr(&fmu, "e"),
    );
    let time = vr(&fmu, "time");
    let inst = fmu.instantiate("ball", false, true).unwrap();
    // A tunable parameter set before initialization.
    assert_eq!(inst.set_real(&[e], &[0.5]).unwrap(), Status::Ok);
    initialize(&inst, 3.0);
    let step = 0.01;
    let (mut bounces, mut last_v) = (0, 0.0);
    for n in 0..300 {
        let t = f64::from(n) * step;
        assert_eq!(
            inst.do_step(t, step, true),
            Status::Ok,
            "t = {t}: {}",
            log_text(&inst)
        );
        let t = f64::from(n + 1) * step;
        let (h_ref, v_ref) = ball(t, 1.0, -9.81, 0.5, 0.1);
        let (h_t, v_t) = (real(&inst, h), real(&inst, v));
        assert!(
            (h_t - h_ref).abs() < 1e-9 && (v_t - v_ref).abs() < 1e-9,
            "t = {t}: h = {h_t} (ref {h_ref}), v = {v_t} (ref {v_ref})"
        );
        assert!(h_t >= -1e-12, "t = {t}: below the ground, h = {h_t}");
        assert!((real(&inst, time) - t).abs() < 1e-12, "t = {t}");
        assert_eq!(real(&inst, der_h), v_t);
        if last_v < 0.0 && v_t > 0.0 {
            bounces += 1;
        }
        last_v = v_t;
    }
    // Rebounds at 0.452, 0.903, 1.129, 1.242, 1.298 s; the sixth impact, at 1.326 s, would
    // rebound at 0.069 m/s, below v_min: the ball rests.
    assert_eq!(bounces, 5, "bounces");
    assert_eq!(
        (real(&inst, h), real(&inst, v), real(&inst, der_v)),
        (0.0, 0.0, 0.0)
    );
    // e is tunable: it may change while stepping; g is fixed: it may not.
    assert_eq!(inst.set_real(&[e], &[0.9]).unwrap(), Status::Ok);
    assert_eq!(inst.terminate(), Status::Ok);
    assert_eq!(inst.do_step(3.0, step, true), Status::Error);
    assert!(
        log_text(&inst).contains("fmi2DoStep: illegal call sequence (state terminated)"),
        "{}",
        log_text(&inst)
    );

    let fixed = fmu.instantiate("fixed", false, false).unwrap();
    initialize(&fixed, 1.0);
    assert_eq!(
        fixed.set_real(&[vr(&fmu, "g")], &[-1.0]).unwrap(),
        Status::Error
    );
    assert!(
        log_text(&fixed)
            .contains("fmi2SetReal: value reference 5 cannot be set in state stepComplete"),
        "{}",
        log_text(&fixed)
    );
    let range = fmu.instantiate("range", false, false).unwrap();
    assert_eq!(range.set_real(&[e], &[1.5]).unwrap(), Status::Error);
    assert!(
        log_text(&range).contains("value reference 6 is out of range"),
        "{}",
        log_text(&range)
    );
}

#[test]
fn feedthrough_passes_every_type_through_and_counts_seconds() {
    let (_tmp, fmu) = reference_fmu("Feedthrough");
    assert_eq!(fmu.warnings(), &[], "a valid description");
    let inst = fmu.instantiate("feedthrough", false, true).unwrap();
    let v = |name: &str| vr(&fmu, name);

    // Parameters of every type, before initialization.
    assert_eq!(
        inst.set_real(&[v("Float64_fixed_parameter")], &[2.5])
            .unwrap(),
        Status::Ok
    );
    assert_eq!(
        inst.set_integer(&[v("Int32_parameter"), v("Enumeration_parameter")], &[7, 3])
            .unwrap(),
        Status::Ok
    );
    assert_eq!(
        inst.set_boolean(&[v("Boolean_parameter")], &[true])
            .unwrap(),
        Status::Ok
    );
    let mut text = vec![String::new()];
    assert_eq!(
        inst.get_string(&[v("String_parameter")], &mut text)
            .unwrap(),
        Status::Ok
    );
    assert_eq!(text[0], "Set me!", "the start value");
    assert_eq!(
        inst.set_string(&[v("String_parameter")], &["set, with spaces"])
            .unwrap(),
        Status::Ok
    );
    initialize(&inst, 3.0);

    // Inputs of every type; the outputs follow at once (direct feedthrough).
    let real_in = [v("Float64_continuous_input"), v("Float64_discrete_input")];
    let real_out = [v("Float64_continuous_output"), v("Float64_discrete_output")];
    let int_in = [v("Int32_input"), v("Enumeration_input")];
    let int_out = [v("Int32_output"), v("Enumeration_output"), v("counter")];
    assert_eq!(inst.set_real(&real_in, &[1.25, -3e-7]).unwrap(), Status::Ok);
    assert_eq!(inst.set_integer(&int_in, &[-42, 2]).unwrap(), Status::Ok);
    assert_eq!(
        inst.set_boolean(&[v("Boolean_input")], &[true]).unwrap(),
        Status::Ok
    );
    assert_eq!(
        inst.set_string(&[v("String_input")], &["ünïcødé ✓"])
            .unwrap(),
        Status::Ok
    );
    for n in 0..=12 {
        let t = f64::from(n) * 0.25;
        if n > 0 {
            assert_eq!(
                inst.do_step(t - 0.25, 0.25, true),
                Status::Ok,
                "{}",
                log_text(&inst)
            );
        }
        let mut reals = [0.0; 2];
        assert_eq!(inst.get_real(&real_out, &mut reals).unwrap(), Status::Ok);
        assert_eq!(reals, [1.25, -3e-7], "t = {t}");
        let mut ints = [0; 3];
        assert_eq!(inst.get_integer(&int_out, &mut ints).unwrap(), Status::Ok);
        // Stair: the counter steps at every full second.
        assert_eq!(ints, [-42, 2, 1 + n / 4], "t = {t}");
        let mut b = [false];
        assert_eq!(
            inst.get_boolean(&[v("Boolean_output")], &mut b).unwrap(),
            Status::Ok
        );
        assert!(b[0], "t = {t}");
        let mut s = vec![String::new()];
        assert_eq!(
            inst.get_string(&[v("String_output")], &mut s).unwrap(),
            Status::Ok
        );
        assert_eq!(s[0], "ünïcødé ✓", "t = {t}");
    }
    // The parameters kept their values.
    let mut ints = [0; 2];
    assert_eq!(
        inst.get_integer(
            &[v("Int32_parameter"), v("Enumeration_parameter")],
            &mut ints
        )
        .unwrap(),
        Status::Ok
    );
    assert_eq!(ints, [7, 3]);
    let mut s = vec![String::new()];
    assert_eq!(
        inst.get_string(&[v("String_parameter")], &mut s).unwrap(),
        Status::Ok
    );
    assert_eq!(s[0], "set, with spaces");
    assert_eq!(real(&inst, v("Float64_fixed_parameter")), 2.5);
    // A tunable parameter may change while stepping.
    assert_eq!(
        inst.set_real(&[v("Float64_tunable_parameter")], &[4.0])
            .unwrap(),
        Status::Ok
    );
    assert_eq!(real(&inst, v("Float64_tunable_parameter")), 4.0);
    assert_eq!(inst.terminate(), Status::Ok);

    // Refusals: a fixed String parameter after initialization, an enumeration value that is
    // no item, an output.
    type Call<'a> = &'a dyn Fn(&Instance) -> Status;
    let cases: [(&str, Call, &str); 3] = [
        (
            "String_parameter",
            &|i| i.set_string(&[v("String_parameter")], &["late"]).unwrap(),
            "fmi2SetString: value reference 0 cannot be set",
        ),
        (
            "Enumeration_input",
            &|i| i.set_integer(&[v("Enumeration_input")], &[4]).unwrap(),
            "fmi2SetInteger: the value for value reference 5 is out of range",
        ),
        (
            "String_output",
            &|i| i.set_string(&[v("String_output")], &["x"]).unwrap(),
            "fmi2SetString: value reference 2 cannot be set",
        ),
    ];
    for (name, call, expected) in cases {
        let inst = fmu.instantiate(name, false, false).unwrap();
        initialize(&inst, 1.0);
        assert_eq!(call(&inst), Status::Error, "{name}");
        assert!(
            log_text(&inst).contains(expected),
            "{name}: {}",
            log_text(&inst)
        );
        // The error state allows no more steps.
        assert_eq!(inst.do_step(0.0, 0.25, true), Status::Error, "{name}");
    }
}

/// Both, packed as `.fmu` archives, open through `Fmu::open`.
#[test]
fn the_reference_fmus_open_from_archives() {
    for model in ["BouncingBall", "Feedthrough"] {
        let src = TempDir::new(&format!("reference-src-{model}"));
        let library = build_reference_fmu(src.path(), model);
        let (platform, extension) = fmi_import::PLATFORM;
        let xml = std::fs::read(src.path().join("modelDescription.xml")).unwrap();
        let so = std::fs::read(&library).unwrap();
        let tmp = TempDir::new(&format!("reference-archive-{model}"));
        let archive = tmp.path().join(format!("{model}.fmu"));
        let entry = format!("binaries/{platform}/{model}.{extension}");
        write_zip(
            &archive,
            &[
                Entry::File("modelDescription.xml", &xml),
                Entry::File(&entry, &so),
            ],
        );
        let fmu = Fmu::open(&archive, &tmp.path().join("unpacked")).unwrap();
        assert_eq!(fmu.model_description().model_name, model);
        let inst = fmu.instantiate(model, false, false).unwrap();
        initialize(&inst, 1.0);
        assert_eq!(inst.do_step(0.0, 0.5, true), Status::Ok);
        assert_eq!(inst.terminate(), Status::Ok);
    }
}

#[test]
fn model_exchange_calls_follow_the_state_machine_and_check_lengths() {
    let (_tmp, fmu) = reference_fmu("BouncingBall");
    assert!(fmu.exchange_functions().is_ok());
    // A co-simulation instance refuses the ME calls by name, without calling the FMU.
    let cs = fmu.instantiate("cs", false, false).unwrap();
    let e = cs.set_time(0.0).unwrap_err().to_string();
    assert!(e.contains("instantiated for co-simulation"), "{e}");

    let me = fmu.instantiate_model_exchange("me", false, false).unwrap();
    assert!(me.is_model_exchange());
    assert_eq!(
        (me.number_of_states(), me.number_of_event_indicators()),
        (2, 1)
    );
    initialize(&me, 3.0);
    // Event mode after initialization: the first event iteration, then continuous time.
    let (status, info) = me.new_discrete_states().unwrap();
    assert_eq!(status, Status::Ok);
    assert!(!info.new_discrete_states_needed && info.next_event_time.is_none());
    // Out of order: states can be set only in continuous-time mode.
    assert_eq!(
        me.set_continuous_states(&[1.0, 0.0]).unwrap(),
        Status::Error
    );
    let me = fmu.instantiate_model_exchange("me2", false, false).unwrap();
    initialize(&me, 3.0);
    me.new_discrete_states().unwrap();
    assert_eq!(me.enter_continuous_time_mode().unwrap(), Status::Ok);
    let mut x = [f64::NAN; 2];
    assert_eq!(me.get_continuous_states(&mut x).unwrap(), Status::Ok);
    assert_eq!(x, [1.0, 0.0]);
    // A wrong length is the importer's error, never a call.
    let e = me.get_derivatives(&mut [0.0; 3]).unwrap_err().to_string();
    assert!(e.contains("fmi2GetDerivatives") && e.contains('3'), "{e}");
    // At h = 0.5 m falling at 2 m/s: der = (v, g), the indicator is h.
    assert_eq!(me.set_time(0.1).unwrap(), Status::Ok);
    assert_eq!(me.set_continuous_states(&[0.5, -2.0]).unwrap(), Status::Ok);
    let (mut dx, mut z) = ([0.0; 2], [0.0; 1]);
    assert_eq!(me.get_derivatives(&mut dx).unwrap(), Status::Ok);
    assert_eq!(dx, [-2.0, -9.81]);
    assert_eq!(me.get_event_indicators(&mut z).unwrap(), Status::Ok);
    assert_eq!(z, [0.5]);
    let end = me.completed_integrator_step(true).unwrap();
    assert_eq!(end.status, Status::Ok);
    assert!(!end.enter_event_mode && !end.terminate_simulation);
    // Below the ground and falling: the event bounces the ball (states changed).
    assert_eq!(
        me.set_continuous_states(&[-1e-9, -2.0]).unwrap(),
        Status::Ok
    );
    assert_eq!(me.enter_event_mode().unwrap(), Status::Ok);
    let (_, info) = me.new_discrete_states().unwrap();
    assert!(info.values_of_continuous_states_changed);
    assert_eq!(me.enter_continuous_time_mode().unwrap(), Status::Ok);
    me.get_continuous_states(&mut x).unwrap();
    assert!(x[0] > 0.0 && (x[1] - 1.4).abs() < 1e-12, "{x:?}");
}

/// The FMI 3.0 face of Feedthrough (`modelDescription3.xml`, `fmu_base3.c`) through the same
/// `Instance` API: Float32 beside Float64 in one call, the integer types, Binary values as
/// hexadecimal text both ways, and the FMU's own refusals passed on with its message.
#[test]
fn feedthrough_in_fmi3_passes_float32_integers_and_binary_through_the_fmi2_api() {
    let tmp = TempDir::new("reference3-Feedthrough");
    common::build_reference_fmu3(tmp.path(), "Feedthrough");
    let fmu = Fmu::from_dir(tmp.path()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(fmu.fmi_version(), "3.0");
    assert_eq!(fmu.warnings(), &[], "a valid description");
    assert_eq!(
        fmu.omitted_variables(),
        &[] as &[String],
        "nothing left out"
    );
    let v = |name: &str| vr(&fmu, name);
    let inst = fmu.instantiate("feedthrough3", false, true).unwrap();
    initialize(&inst, 1.0);

    // One fmi2SetReal over a Float64 and a Float32 input (each to its own fmi3Set function).
    let inputs = [v("Float64_continuous_input"), v("Float32_continuous_input")];
    assert_eq!(
        inst.set_real(&inputs, &[0.1, 0.1]).unwrap(),
        Status::Ok,
        "{}",
        log_text(&inst)
    );
    let mut out = [0.0; 2];
    let outputs = [
        v("Float64_continuous_output"),
        v("Float32_continuous_output"),
    ];
    assert_eq!(inst.get_real(&outputs, &mut out).unwrap(), Status::Ok);
    assert_eq!(out, [0.1, f64::from(0.1f32)]);

    let ints = [v("UInt8_input"), v("Int16_input"), v("UInt32_input")];
    assert_eq!(
        inst.set_integer(&ints, &[255, -2, 65536]).unwrap(),
        Status::Ok
    );
    let mut got = [0; 3];
    let int_outputs = [v("UInt8_output"), v("Int16_output"), v("UInt32_output")];
    assert_eq!(
        inst.get_integer(&int_outputs, &mut got).unwrap(),
        Status::Ok
    );
    assert_eq!(got, [255, -2, 65536]);

    // Binary: its start value, then a new value, read back as lowercase hexadecimal.
    let (b_in, b_out, size) = (
        v("Binary_input"),
        v("Binary_output"),
        v("Binary_input_size"),
    );
    let mut text = vec![String::new(); 2];
    assert_eq!(
        inst.get_string(&[b_in, b_out], &mut text).unwrap(),
        Status::Ok
    );
    assert_eq!(text, ["ff00a5", "ff00a5"]);
    // A String and a Binary in one fmi2SetString call.
    let string_in = v("String_input");
    assert_eq!(
        inst.set_string(&[string_in, b_in], &["text", "DEADBEEF00"])
            .unwrap(),
        Status::Ok,
        "{}",
        log_text(&inst)
    );
    assert_eq!(
        inst.get_string(&[b_out, v("String_output")], &mut text)
            .unwrap(),
        Status::Ok
    );
    assert_eq!(text, ["deadbeef00", "text"]);
    let mut n = [0];
    assert_eq!(inst.get_integer(&[size], &mut n).unwrap(), Status::Ok);
    assert_eq!(n, [5]);
    // Not hexadecimal: refused by the importer before the FMU sees it, the value kept.
    assert_eq!(inst.set_string(&[b_in], &["abc"]).unwrap(), Status::Error);
    assert!(
        log_text(&inst).contains("Binary variable: its value must be hexadecimal digits"),
        "{}",
        log_text(&inst)
    );
    assert_eq!(inst.get_integer(&[size], &mut n).unwrap(), Status::Ok);
    assert_eq!(n, [5], "the refused value changed nothing");

    // The FMU's own refusal of a fixed parameter in step mode, with its FMI 3.0 message.
    let fixed = fmu.instantiate("fixed3", false, false).unwrap();
    initialize(&fixed, 1.0);
    assert_eq!(
        fixed
            .set_real(&[v("Float64_fixed_parameter")], &[1.0])
            .unwrap(),
        Status::Error
    );
    assert!(
        log_text(&fixed)
            .contains("fmi3SetFloat64: value reference 1 cannot be set in state StepMode"),
        "{}",
        log_text(&fixed)
    );
}
