//! What the plant's tests and benchmarks share (`#[path]`-included by the examples): the
//! test profile and an initialised instance. Each includer uses a part of it.
#![allow(dead_code)]

use fmi_export::ffi::fmi2Status;
use fmi_export::instance::Instance;
use fmi_export::logger::Logger;
use hydraulic_servo::variables::V;
use hydraulic_servo::HydraulicServo;

/// A plant instance out of initialization mode, without logging: the parameter `tolerance`
/// set to `tol` (None: the default), `experiment` given to fmi2SetupExperiment as its
/// tolerance, and the real parameters `params` set before initialization.
pub fn initialised(
    tol: Option<f64>,
    experiment: Option<f64>,
    params: &[(u32, f64)],
) -> Instance<HydraulicServo> {
    let mut inst =
        Instance::<HydraulicServo>::new(Logger::new(None, std::ptr::null_mut(), "test", false));
    if let Some(tol) = tol {
        assert_eq!(
            inst.set_real(&[V::TOLERANCE as u32], &[tol]),
            fmi2Status::OK
        );
    }
    for &(vr, v) in params {
        assert_eq!(
            inst.set_real(&[vr], &[v]),
            fmi2Status::OK,
            "set vr {vr} = {v}"
        );
    }
    assert_eq!(inst.setup_experiment(experiment, 0.0, None), fmi2Status::OK);
    assert_eq!(inst.enter_initialization_mode(), fmi2Status::OK);
    assert_eq!(inst.exit_initialization_mode(), fmi2Status::OK);
    inst
}

/// Knots (s, mA) of the test profile, linear in between; NaN = the hold current. The same
/// knots as `python/servo_reference/profiles.py` (TEST_PROFILE_KNOTS_MA): hold, +4 mA,
/// a +20 mA peak (clamped at i_N = 15 mA), null, −4 mA, a −20 mA peak, null, a ±1 mA sweep
/// through null, hold. x_p stays within about 0.10–0.27 m without cavitation.
pub const HOLD: f64 = f64::NAN;
pub const PROFILE_MA: &[(f64, f64)] = &[
    (0.000, HOLD),
    (0.080, HOLD),
    (0.120, 4.0),
    (0.130, 4.0),
    (0.145, 20.0),
    (0.147, 20.0),
    (0.152, 15.0),
    (0.280, 4.0),
    (0.290, 4.0),
    (0.390, 0.0),
    (0.420, 0.0),
    (0.460, -4.0),
    (0.480, -4.0),
    (0.495, -20.0),
    (0.497, -20.0),
    (0.502, -15.0),
    (0.630, -4.0),
    (0.650, -4.0),
    (0.750, 0.0),
    (0.780, 0.0),
    (0.810, 1.0),
    (0.870, -1.0),
    (0.900, HOLD),
    (1.000, HOLD),
];

/// Piecewise-linear interpolation of `knots` (s, mA; NaN = hold) in A, constant outside.
pub fn interp(knots: &[(f64, f64)], i_hold: f64, t: f64) -> f64 {
    let val = |v: f64| if v.is_nan() { i_hold } else { v * 1e-3 };
    let (t0, v0) = knots[0];
    if t <= t0 {
        return val(v0);
    }
    for w in knots.windows(2) {
        let ((ta, va), (tb, vb)) = (w[0], w[1]);
        if t <= tb {
            let (a, b) = (val(va), val(vb));
            return if tb > ta {
                a + (b - a) * (t - ta) / (tb - ta)
            } else {
                b
            };
        }
    }
    val(knots[knots.len() - 1].1)
}

/// The test profile in A at time `t`, with `i_hold` where it holds (used by the benchmark).
#[allow(dead_code)]
pub fn profile_current(i_hold: f64, t: f64) -> f64 {
    interp(PROFILE_MA, i_hold, t)
}
