//! The FMI side of the joint-space law (`controller.md` "Control law", "Flow velocity";
//! `stewart.md` "Law") that `JointSpaceController.fmu` and `StewartController.fmu` share: the
//! declarations of its tunable variables, the settings read from a store, the rules for
//! them, and the saturation warning.

use fmi_export::{
    Causality::*, Context, EnumerationType, StepFailure, Store, Variability::*, Variable,
};
use servo_physics::control::{FlowVelocity, Gains, LawSettings};
use servo_physics::ParamSet;
use std::f64::consts::PI;

/// `FlowVelocity`: which velocity the valve inversion uses (items 1, 2).
pub const FLOW_VELOCITY: EnumerationType = EnumerationType {
    name: "FlowVelocity",
    description: "Velocity in the flow term of the valve inversion",
    items: &[
        (
            "measured",
            "v_f = v_p: the paper's eq. (14)/(20) literally; does not start from rest",
        ),
        (
            "corrected",
            "v_f = v_ref + K_v·e + K_p·∫e dt: yields the error dynamics of eq. (9)",
        ),
    ],
};

const fn tunable(name: &'static str, start: f64, description: &'static str) -> Variable {
    Variable::real(name, Parameter, Tunable)
        .start(start)
        .describe(description)
}

/// `omega`, the closed-loop natural frequency (eq. 10).
pub const fn omega() -> Variable {
    tunable("omega", 10.0 * PI, "Closed-loop natural frequency (eq. 10)")
        .unit("rad/s")
        .min(0.0)
}

/// `zeta`, the closed-loop damping ratio (eq. 10).
pub const fn zeta() -> Variable {
    tunable("zeta", 1.0, "Closed-loop damping ratio (eq. 10)").min(0.0)
}

/// `i_max`, the current limit.
pub const fn i_max() -> Variable {
    tunable("i_max", 0.015, "Current limit")
        .unit("A")
        .display_unit("mA")
        .min(0.0)
}

/// `flow_velocity`, an enumeration of [`FLOW_VELOCITY`] (default corrected).
pub const fn flow_velocity() -> Variable {
    Variable::enumeration("flow_velocity", "FlowVelocity", Parameter, Tunable)
        .start_int(2)
        .describe("Velocity in the valve inversion: measured (paper) or corrected (default)")
}

/// `leakage_compensation` (default false).
pub const fn leakage_compensation() -> Variable {
    Variable::boolean("leakage_compensation", Parameter, Tunable)
        .start_bool(false)
        .describe("Subtract the paper's −K_0/K_1 leakage offset (eq. 14)")
}

/// The value references of the law's variables in one FMU's table, of its reference
/// generator's `duration`, and of the first parameter of its model of the plant.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LawVariables {
    pub omega: usize,
    pub zeta: usize,
    pub i_max: usize,
    pub flow_velocity: usize,
    pub leakage_compensation: usize,
    pub duration: usize,
    pub model: usize,
}

/// The [`LawVariables`] of a table declared with `fmi_export::variables!` whose enum `$v` names
/// the law's rows `OMEGA`, `ZETA`, `I_MAX`, `FLOW`, `LEAKAGE` and `DURATION`; `$model` is the
/// value reference of the first parameter of the plant model.
#[macro_export]
macro_rules! law_variables {
    ($v:ident, $model:expr) => {
        $crate::LawVariables {
            omega: $v::OMEGA as usize,
            zeta: $v::ZETA as usize,
            i_max: $v::I_MAX as usize,
            flow_velocity: $v::FLOW as usize,
            leakage_compensation: $v::LEAKAGE as usize,
            duration: $v::DURATION as usize,
            model: $model,
        }
    };
}

impl LawVariables {
    /// The law's settings held in `store`.
    pub fn settings(&self, store: &Store) -> LawSettings {
        LawSettings {
            gains: Gains::new(store.real(self.omega), store.real(self.zeta)),
            flow: if store.integer(self.flow_velocity) == 1 {
                FlowVelocity::Measured
            } else {
                FlowVelocity::Corrected
            },
            leakage_compensation: store.boolean(self.leakage_compensation),
            i_max: store.real(self.i_max),
        }
    }

    /// Refuses `omega`, `i_max` and `duration` that are not positive, naming them.
    pub fn check(&self, vr: usize, value: f64) -> Result<(), String> {
        let rule = match vr {
            x if x == self.omega && value <= 0.0 => "omega must be positive",
            x if x == self.i_max && value <= 0.0 => "i_max must be positive",
            x if x == self.duration && value <= 0.0 => "duration must be positive",
            _ => return Ok(()),
        };
        Err(format!("{rule} (got {value})"))
    }

    /// The controller's model of the plant, a parameter set `P` held in `store` from
    /// [`LawVariables::model`] on.
    pub fn model<P: ParamSet>(&self, store: &Store) -> P {
        P::from_values(|i| store.real(self.model + i))
    }

    /// A controller FMU's rule for a Real about to be set: [`LawVariables::check`], and for a
    /// parameter of its model of the plant `P` the model's own rules (naming the parameter).
    pub fn check_real<P: ParamSet>(
        &self,
        store: &Store,
        vr: usize,
        value: f64,
    ) -> Result<(), String> {
        self.check(vr, value)?;
        match vr.checked_sub(self.model) {
            Some(index) => self.model::<P>(store).check(index, value),
            None => Ok(()),
        }
    }
}

/// What a controller's `do_step` checks when its outputs at the step's end follow on demand
/// (`Model::outputs_on_demand`): the reference at `t + h` exists (`finite` is not the reason it
/// has none) and is finite; otherwise the step fails at `t`, naming why.
pub fn reference_at_step_end(
    t: f64,
    h: f64,
    finite: Result<bool, String>,
) -> Result<(), StepFailure> {
    let why = match finite {
        Ok(true) => return Ok(()),
        Ok(false) => format!("the reference at t = {} s is not finite", t + h),
        Err(why) => why,
    };
    Err(StepFailure {
        t_reached: t,
        message: format!("the step to {} has no outputs at its end: {why}", t + h),
    })
}

/// Logs a warning at the start of each saturation episode (`controller.md` "Control law":
/// once per episode); `saturated` is the law's state now, `episode` whether an episode is
/// under way, updated.
pub fn warn_saturation(
    ctx: &Context,
    episode: &mut bool,
    saturated: bool,
    t: f64,
    detail: std::fmt::Arguments<'_>,
) {
    if saturated && !*episode {
        ctx.warning(format_args!("saturation at t = {t} s: {detail}"));
    }
    *episode = saturated;
}
