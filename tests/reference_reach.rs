//! A change in stepComplete that makes the controller's reference unreachable at once is
//! refused by name, with the outputs left as they were (they used to stay stale under
//! fmi2OK). A reference that leaves reach during a run is discarded at that step
//! (cosim/tests/failures.rs).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use common::*;

/// reference = hold, reference_space = tip (items of controller.md).
const HOLD: i32 = 2;
const TIP: i32 = 3;

fn controller(reference: i32, x_start: f64, amplitude: f64) -> (Loaded, Instance) {
    let c = open(Which::Controller, "reach");
    let inst = c.fmu.instantiate("reach", false, true).unwrap();
    let ints = [vr(&c.fmu, "reference"), vr(&c.fmu, "reference_space")];
    assert_eq!(
        inst.set_integer(&ints, &[reference, TIP]).unwrap(),
        Status::Ok
    );
    set_ok(&inst, vr(&c.fmu, "x_start"), x_start);
    set_ok(&inst, vr(&c.fmu, "amplitude"), amplitude);
    assert_eq!(inst.setup_experiment(None, 0.0, None), Status::Ok);
    (c, inst)
}

#[test]
fn a_set_that_makes_the_reference_unreachable_is_refused_by_name() {
    let (c, inst) = controller(HOLD, 0.10, 0.05);
    assert_eq!(inst.enter_initialization_mode(), Status::Ok);
    assert_eq!(inst.exit_initialization_mode(), Status::Ok);
    steps(&inst, 0.0, 1e-3, 10);
    let x_ref = vr(&c.fmu, "x_ref");
    let before = get(&inst, x_ref);
    let status = set(&inst, vr(&c.fmu, "x_start"), 2.0);
    expect_error(
        &inst,
        status,
        "fmi2SetReal",
        &["x_start = 2", "out of reach"],
    );
    // The error state keeps the values the instance had (§4.2.4 allows reading them).
    assert_eq!(get(&inst, x_ref).to_bits(), before.to_bits());
    assert_eq!(get(&inst, vr(&c.fmu, "x_start")), 0.10);
}
