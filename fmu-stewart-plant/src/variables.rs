//! The platform's interface (`stewart.md` "Interface"): one declaration per variable, index
//! = value reference. The scalar variables come first, then the six-element arrays (structured
//! names `i_v[1]` … `i_v[6]`), then the physical parameters, declared from
//! [`servo_physics::StewartParams`]'s table (the legs' actuator, then the platform).

use fmi_export::decl::integrator;
use fmi_export::{names6, Causality::*, Variability::*, Variable};
use servo_physics::{ParamSet, StewartParams};
use std::sync::OnceLock;

const fn output(
    name: &'static str,
    unit: &'static str,
    display: &'static str,
    description: &'static str,
) -> Variable {
    Variable::real(name, Output, Continuous)
        .unit(unit)
        .display_unit(display)
        .describe(description)
        .depends_on(&[])
}

/// An output that is also a continuous state (its own Known in Model Exchange), with its
/// nominal size.
const fn state_output(
    name: &'static [&'static str; 1],
    unit: &'static str,
    display: &'static str,
    nominal: f64,
    description: &'static str,
) -> Variable {
    output(name[0], unit, display, description)
        .depends_on(name)
        .nominal(nominal)
}

/// A rigid-body state that is not an output (position, quaternion).
const fn body_state(
    name: &'static str,
    unit: &'static str,
    display: &'static str,
    nominal: f64,
    description: &'static str,
) -> Variable {
    let v = Variable::real(name, Local, Continuous)
        .initial(Some(fmi_export::Initial::Calculated))
        .unit(unit)
        .nominal(nominal)
        .describe(description);
    if display.is_empty() {
        v
    } else {
        v.display_unit(display)
    }
}

const fn pose_param(
    name: &'static str,
    unit: &'static str,
    display: &'static str,
    description: &'static str,
) -> Variable {
    Variable::real(name, Parameter, Fixed)
        .start(0.0)
        .unit(unit)
        .display_unit(display)
        .describe(description)
}

fmi_export::variables! {
    pub static VARIABLES: [Variable]; pub enum V {
        X = output("x", "m", "mm", "Surge: centre of mass from its home position").depends_on(&crate::states::POSE),
        Y = output("y", "m", "mm", "Sway: centre of mass from its home position").depends_on(&crate::states::POSE),
        Z = output("z", "m", "mm", "Heave: centre of mass from its home position").depends_on(&crate::states::POSE),
        ROLL = output("roll", "rad", "deg", "Roll (R = Rz(yaw)·Ry(pitch)·Rx(roll))").depends_on(&crate::states::POSE),
        PITCH = output("pitch", "rad", "deg", "Pitch").depends_on(&crate::states::POSE),
        YAW = output("yaw", "rad", "deg", "Yaw").depends_on(&crate::states::POSE),
        V_X = state_output(&["v_x"], "m/s", "mm/s", 1e-3, "Velocity of the centre of mass, base x"),
        V_Y = state_output(&["v_y"], "m/s", "mm/s", 1e-3, "Velocity of the centre of mass, base y"),
        V_Z = state_output(&["v_z"], "m/s", "mm/s", 1e-3, "Velocity of the centre of mass, base z"),
        OMEGA_X = state_output(&["omega_x"], "rad/s", "deg/s", 1e-2, "Angular velocity, base x"),
        OMEGA_Y = state_output(&["omega_y"], "rad/s", "deg/s", 1e-2, "Angular velocity, base y"),
        OMEGA_Z = state_output(&["omega_z"], "rad/s", "deg/s", 1e-2, "Angular velocity, base z"),
        CAVITATING = Variable::boolean("cavitating", Output, Discrete).depends_on(&crate::states::CHAMBERS)
            .describe("True while a chamber of a leg is below p_cavitation (air comes out of solution)"),

        // The rigid body's position and attitude states (Model Exchange).
        R_1 = body_state("r[1]", "m", "mm", 1e-3, "Centre of mass position, base x (absolute)"),
        R_2 = body_state("r[2]", "m", "mm", 1e-3, "Centre of mass position, base y (absolute)"),
        R_3 = body_state("r[3]", "m", "mm", 1e-3, "Centre of mass position, base z (absolute, z_home at home)"),
        Q_1 = body_state("q[1]", "1", "", 0.1, "Attitude quaternion, w (its norm is held at 1: stewart.md)"),
        Q_2 = body_state("q[2]", "1", "", 0.1, "Attitude quaternion, x"),
        Q_3 = body_state("q[3]", "1", "", 0.1, "Attitude quaternion, y"),
        Q_4 = body_state("q[4]", "1", "", 0.1, "Attitude quaternion, z"),

        Z_HOME = Variable::real("z_home", CalculatedParameter, Fixed).unit("m").display_unit("mm")
            .describe("Height of the centre of mass above the base joint plane at home (every leg at mid-stroke)"),
        K_1 = Variable::real("K_1", CalculatedParameter, Fixed).unit("m3/(s.A.Pa0.5)")
            .describe("Valve gain Q_N/(i_N·sqrt(dp_N)) (eq. 5)"),
        TOLERANCE_IN_USE = integrator::tolerance_in_use(),
        FIXED_STEP_ERROR = integrator::fixed_step_error(),
        SOLVER_STEPS = integrator::SOLVER_COUNTS[0],
        SOLVER_REJECTED = integrator::SOLVER_COUNTS[1],
        SOLVER_JACOBIANS = integrator::SOLVER_COUNTS[2],
        SOLVER_FACTORISATIONS = integrator::SOLVER_COUNTS[3],

        X_0 = pose_param("x_0", "m", "mm", "Initial surge (static equilibrium)"),
        Y_0 = pose_param("y_0", "m", "mm", "Initial sway"),
        Z_0 = pose_param("z_0", "m", "mm", "Initial heave"),
        ROLL_0 = pose_param("roll_0", "rad", "deg", "Initial roll"),
        PITCH_0 = pose_param("pitch_0", "rad", "deg", "Initial pitch"),
        YAW_0 = pose_param("yaw_0", "rad", "deg", "Initial yaw"),
        TOLERANCE = integrator::tolerance(),
        FIXED_STEPS = integrator::fixed_steps(),
    }
}

// integrator::report_work writes the four solver counters right after fixed_step_error.
const _: () = assert!(V::SOLVER_FACTORISATIONS as usize == V::FIXED_STEP_ERROR as usize + 4);

/// The six-element arrays, in table order after [`VARIABLES`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Array {
    /// Inputs `i_v[k]`.
    IV,
    /// Outputs `x_p[k]`.
    XP,
    /// Outputs `v_p[k]`.
    VP,
    /// Outputs `p_1[k]`.
    P1,
    /// Outputs `p_2[k]`.
    P2,
    /// Outputs `F_leg[k]`.
    FLeg,
    /// Calculated parameters `i_hold[k]`.
    IHold,
    /// Locals `p_C11[k]`, `p_C12[k]`, `Q_11[k]`, `Q_12[k]`: the legs' hose states.
    PC11,
    PC12,
    Q11,
    Q12,
}

/// The element names of each array.
pub const I_V: [&str; 6] = names6!("i_v");
const X_P: [&str; 6] = names6!("x_p");
const V_P: [&str; 6] = names6!("v_p");
const P_1: [&str; 6] = names6!("p_1");
const P_2: [&str; 6] = names6!("p_2");
const F_LEG: [&str; 6] = names6!("F_leg");
const I_HOLD: [&str; 6] = names6!("i_hold");

/// Value reference of element `k` (0…5) of `array`.
pub const fn vr(array: Array, k: usize) -> usize {
    VARIABLES.len() + 6 * array as usize + k
}

/// Value reference of the first physical parameter.
pub const PARAM_BASE: usize = VARIABLES.len() + 11 * 6;

/// Value reference of the first state derivative (after the parameters).
pub const DER_BASE: usize = PARAM_BASE + <StewartParams as ParamSet>::LEN;

/// Length of the whole table ([`all`]).
pub const N_VARIABLES: usize = DER_BASE + servo_physics::platform::N_STATES;

/// The arrays' declarations (one template per array).
fn arrays() -> impl Iterator<Item = Variable> {
    let hose = |unit, display, nominal, description| {
        Variable::real("", Local, Continuous)
            .initial(Some(fmi_export::Initial::Calculated))
            .unit(unit)
            .display_unit(display)
            .nominal(nominal)
            .describe(description)
    };
    let templates: [(&'static [&'static str], Variable); 11] = [
        (
            &I_V,
            Variable::real("", Input, Continuous)
                .start(0.0)
                .unit("A")
                .display_unit("mA")
                .describe("Servovalve current of the leg (clamped to ±i_N by its valve)"),
        ),
        (
            &X_P,
            output(
                "",
                "m",
                "mm",
                "Piston displacement of the leg, 0 = fully retracted",
            ),
        ),
        (
            &V_P,
            output(
                "",
                "m/s",
                "mm/s",
                "Piston velocity of the leg, positive extending",
            ),
        ),
        (
            &P_1,
            output(
                "",
                "Pa",
                "bar",
                "Pressure in the leg's piston (cap) side chamber",
            ),
        ),
        (
            &P_2,
            output(
                "",
                "Pa",
                "bar",
                "Pressure in the leg's rod (annulus) side chamber",
            ),
        ),
        (
            &F_LEG,
            output(
                "",
                "N",
                "kN",
                "Force of the leg on the platform along the leg, A_1·p_1 − A_2·p_2 − F_fr + F_stop",
            ),
        ),
        (
            &I_HOLD,
            Variable::real("", CalculatedParameter, Fixed)
                .unit("A")
                .display_unit("mA")
                .describe(
                    "Current that holds the leg in the static equilibrium at the initial pose",
                ),
        ),
        (
            &crate::states::P_C11,
            hose(
                "Pa",
                "bar",
                1e5,
                "Pressure at the middle of the leg's supply hose",
            ),
        ),
        (
            &crate::states::P_C12,
            hose(
                "Pa",
                "bar",
                1e5,
                "Pressure at the middle of the leg's return hose",
            ),
        ),
        (
            &crate::states::Q_11,
            hose(
                "m3/s",
                "l/min",
                1e-4,
                "Flow in the leg's supply hose, towards the valve",
            ),
        ),
        (
            &crate::states::Q_12,
            hose(
                "m3/s",
                "l/min",
                1e-4,
                "Flow in the leg's return hose, towards the tank",
            ),
        ),
    ];
    templates
        .into_iter()
        .flat_map(|(names, t)| fmi_export::decl::elements(t, names))
        .map(|v| match crate::states::output_knowns(v.name) {
            Some(knowns) => v.depends_on(knowns),
            None => v,
        })
}

/// The whole table: the variables above, the arrays, then every physical parameter (fixed).
pub fn all() -> &'static [Variable] {
    static ALL: OnceLock<[Variable; N_VARIABLES]> = OnceLock::new();
    ALL.get_or_init(|| {
        let rows = servo_physics::param_table::declaration_rows::<StewartParams>();
        fmi_export::decl::table(
            VARIABLES,
            arrays()
                .chain(fmi_export::decl::parameters(rows, Fixed))
                .chain(crate::states::derivatives()),
        )
    })
}
