//! A set of i_v in stepComplete computes no outputs (`Model::inputs_on_demand`), yet every
//! output read after it is the one at the current i_v: the port pressures and der(x), which
//! depend on i_v directly, change with it and come back to the step's own values with it.

use fmi_export::ffi::fmi2Status;
use fmi_export::instance::Instance;
use hydraulic_servo::variables::V;
use hydraulic_servo::HydraulicServo;

mod support;

/// A plant at its initial equilibrium, and the current that holds it there.
fn at_rest() -> (Instance<HydraulicServo>, f64) {
    let mut plant = support::initialised(None, None, &[]);
    let mut i_hold = [0.0];
    assert_eq!(
        plant.get_real(&[V::I_HOLD as u32], &mut i_hold),
        fmi2Status::OK
    );
    (plant, i_hold[0])
}

#[test]
fn outputs_read_after_a_set_of_i_v_follow_it() {
    let (mut plant, i_hold) = at_rest();
    let (a, b) = (i_hold + 2e-3, i_hold - 3e-3);
    let i_v = [V::I_V as u32];
    let direct = [
        V::P_P as u32,
        V::P_R as u32,
        V::DER_P_1 as u32,
        V::DER_P_2 as u32,
    ];
    let read = |plant: &mut Instance<HydraulicServo>| {
        let mut y = [0.0; 4];
        assert_eq!(plant.get_real(&direct, &mut y), fmi2Status::OK);
        y.map(f64::to_bits)
    };
    assert_eq!(plant.set_real(&i_v, &[a]), fmi2Status::OK);
    assert_eq!(plant.do_step(0.0, 1e-3), fmi2Status::OK);
    // Computed at the step's end, with i_v = a.
    let at_a = read(&mut plant);
    assert_eq!(plant.set_real(&i_v, &[b]), fmi2Status::OK);
    let at_b = read(&mut plant);
    for (k, (x, y)) in at_a.iter().zip(&at_b).enumerate() {
        assert_ne!(x, y, "output {k} did not follow i_v");
    }
    assert_eq!(plant.set_real(&i_v, &[a]), fmi2Status::OK);
    assert_eq!(read(&mut plant), at_a);
}

/// After a step the states are read without an evaluation of the outputs; they are the
/// step's end all the same: the same bits as when read beside an output that needs one.
#[test]
fn states_read_alone_after_a_step_are_its_end() {
    let (mut plant, i_hold) = at_rest();
    let states = [V::X_P as u32, V::V_P as u32, V::P_1 as u32, V::P_2 as u32];
    let with_output = [states[0], states[1], states[2], states[3], V::F_P as u32];
    let mut moved = false;
    for k in 0..50 {
        let i_v = i_hold + if k % 10 < 5 { 4e-3 } else { -4e-3 };
        assert_eq!(plant.set_real(&[V::I_V as u32], &[i_v]), fmi2Status::OK);
        assert_eq!(plant.do_step(k as f64 * 1e-3, 1e-3), fmi2Status::OK);
        let (mut alone, mut beside) = ([0.0; 4], [0.0; 5]);
        assert_eq!(plant.get_real(&states, &mut alone), fmi2Status::OK);
        assert_eq!(plant.get_real(&with_output, &mut beside), fmi2Status::OK);
        assert_eq!(
            alone.map(f64::to_bits),
            [0, 1, 2, 3].map(|j| beside[j].to_bits()),
            "step {k}"
        );
        moved |= alone[0] != 0.10;
    }
    assert!(moved, "the piston never moved: the test proves nothing");
}
