//! The controller's interface (`stewart.md` "Controller"): one declaration per variable,
//! index = value reference. The scalar variables come first, then the six-element arrays
//! (structured names `x_p[1]` … `x_p[6]`), then the controller's own copy of every plant
//! parameter, declared from [`servo_physics::StewartParams`]'s table (fixed).

use fmi_export::{names6, Causality::*, EnumerationType, Variability::*, Variable};
use servo_physics::{ParamSet, StewartParams};
use std::sync::OnceLock;

/// `TaskReference`: the source of the desired pose trajectory (items 1..4).
pub const TASK_REFERENCE: EnumerationType = EnumerationType {
    name: "TaskReference",
    description: "Source of the desired pose trajectory (task space)",
    items: &[
        ("external", "From the inputs x_des … yaw_des, their rates dx_des … and accelerations ddx_des …"),
        ("hold", "The start pose x_start … yaw_start"),
        ("quintic", "Each coordinate minimum-jerk from its start to its end value over duration from t_start"),
        ("sine", "Start pose plus amplitude_c·sin(2π·frequency·(t − t_start)) per coordinate c from t_start"),
    ],
};

const fn input(
    name: &'static str,
    unit: &'static str,
    display: &'static str,
    description: &'static str,
) -> Variable {
    Variable::real(name, Input, Continuous)
        .start(0.0)
        .unit(unit)
        .display_unit(display)
        .describe(description)
}

const fn fixed(
    name: &'static str,
    start: f64,
    unit: &'static str,
    display: &'static str,
    description: &'static str,
) -> Variable {
    Variable::real(name, Parameter, Fixed)
        .start(start)
        .unit(unit)
        .display_unit(display)
        .describe(description)
}

/// The measured legs.
pub const X_P: [&str; 6] = names6!("x_p");
const V_P: [&str; 6] = names6!("v_p");
const I_V: [&str; 6] = names6!("i_v");
const E: [&str; 6] = names6!("e");
const X_REF: [&str; 6] = names6!("x_ref");
const F_CMD: [&str; 6] = names6!("F_cmd");
const Z: [&str; 6] = names6!("z");
const DER_Z: [&str; 6] = [
    "der(z[1])",
    "der(z[2])",
    "der(z[3])",
    "der(z[4])",
    "der(z[5])",
    "der(z[6])",
];

/// The law's switching functions, three per leg ([`LawOutput::switching`]).
///
/// [`LawOutput::switching`]: servo_physics::control::LawOutput::switching
pub const EVENT_INDICATORS: usize = 3 * 6;
const POSE_REF: [&str; 6] = names6!("pose_ref");

/// The external pose inputs.
const POSE_DES: &[&str] = &[
    "x_des",
    "y_des",
    "z_des",
    "roll_des",
    "pitch_des",
    "yaw_des",
];

/// Every input (the law and the estimate read them all).
const ALL_INPUTS: &[&str] = &[
    "x_des",
    "y_des",
    "z_des",
    "roll_des",
    "pitch_des",
    "yaw_des",
    "dx_des",
    "dy_des",
    "dz_des",
    "droll_des",
    "dpitch_des",
    "dyaw_des",
    "ddx_des",
    "ddy_des",
    "ddz_des",
    "ddroll_des",
    "ddpitch_des",
    "ddyaw_des",
    "x_p[1]",
    "x_p[2]",
    "x_p[3]",
    "x_p[4]",
    "x_p[5]",
    "x_p[6]",
    "v_p[1]",
    "v_p[2]",
    "v_p[3]",
    "v_p[4]",
    "v_p[5]",
    "v_p[6]",
];

/// Leg k's current: every input and the leg's error integral z[k] (its flow velocity
/// `v_ref + K_v·e + K_p·z`; a continuous state, so a Known in Model Exchange).
const I_V_DEPENDS: [[&str; 31]; 6] = [
    with_integral(0),
    with_integral(1),
    with_integral(2),
    with_integral(3),
    with_integral(4),
    with_integral(5),
];

/// [`ALL_INPUTS`] and z[k].
const fn with_integral(k: usize) -> [&'static str; 31] {
    let mut out = [""; 31];
    let mut i = 0;
    while i < ALL_INPUTS.len() {
        out[i] = ALL_INPUTS[i];
        i += 1;
    }
    out[30] = Z[k];
    out
}

/// The saturation flag: every input and every error integral.
const SATURATED_DEPENDS: [&str; 36] = {
    let mut out = [""; 36];
    let mut i = 0;
    while i < ALL_INPUTS.len() {
        out[i] = ALL_INPUTS[i];
        i += 1;
    }
    while i < 36 {
        out[i] = Z[i - 30];
        i += 1;
    }
    out
};

/// The estimate reads the measured displacements.
const LEGS_IN: &[&str] = &["x_p[1]", "x_p[2]", "x_p[3]", "x_p[4]", "x_p[5]", "x_p[6]"];

/// e[k] = x_ref[k] − x_p[k]: the external pose and leg k's displacement.
const E_DEPENDS: [&[&str]; 6] = [
    &[
        "x_des",
        "y_des",
        "z_des",
        "roll_des",
        "pitch_des",
        "yaw_des",
        "x_p[1]",
    ],
    &[
        "x_des",
        "y_des",
        "z_des",
        "roll_des",
        "pitch_des",
        "yaw_des",
        "x_p[2]",
    ],
    &[
        "x_des",
        "y_des",
        "z_des",
        "roll_des",
        "pitch_des",
        "yaw_des",
        "x_p[3]",
    ],
    &[
        "x_des",
        "y_des",
        "z_des",
        "roll_des",
        "pitch_des",
        "yaw_des",
        "x_p[4]",
    ],
    &[
        "x_des",
        "y_des",
        "z_des",
        "roll_des",
        "pitch_des",
        "yaw_des",
        "x_p[5]",
    ],
    &[
        "x_des",
        "y_des",
        "z_des",
        "roll_des",
        "pitch_des",
        "yaw_des",
        "x_p[6]",
    ],
];

const fn estimate(
    name: &'static str,
    unit: &'static str,
    display: &'static str,
    description: &'static str,
) -> Variable {
    Variable::real(name, Output, Continuous)
        .unit(unit)
        .display_unit(display)
        .describe(description)
        .depends_on(LEGS_IN)
}

fmi_export::variables! {
    pub static VARIABLES: [Variable]; pub enum V {
        X_DES = input("x_des", "m", "mm", "External desired surge (reference = external)"),
        Y_DES = input("y_des", "m", "mm", "External desired sway"),
        Z_DES = input("z_des", "m", "mm", "External desired heave"),
        ROLL_DES = input("roll_des", "rad", "deg", "External desired roll"),
        PITCH_DES = input("pitch_des", "rad", "deg", "External desired pitch"),
        YAW_DES = input("yaw_des", "rad", "deg", "External desired yaw"),
        DX_DES = input("dx_des", "m/s", "mm/s", "Rate of x_des"),
        DY_DES = input("dy_des", "m/s", "mm/s", "Rate of y_des"),
        DZ_DES = input("dz_des", "m/s", "mm/s", "Rate of z_des"),
        DROLL_DES = input("droll_des", "rad/s", "deg/s", "Rate of roll_des"),
        DPITCH_DES = input("dpitch_des", "rad/s", "deg/s", "Rate of pitch_des"),
        DYAW_DES = input("dyaw_des", "rad/s", "deg/s", "Rate of yaw_des"),
        DDX_DES = Variable::real("ddx_des", Input, Continuous).start(0.0).unit("m/s2").describe("Acceleration of x_des"),
        DDY_DES = Variable::real("ddy_des", Input, Continuous).start(0.0).unit("m/s2").describe("Acceleration of y_des"),
        DDZ_DES = Variable::real("ddz_des", Input, Continuous).start(0.0).unit("m/s2").describe("Acceleration of z_des"),
        DDROLL_DES = Variable::real("ddroll_des", Input, Continuous).start(0.0).unit("rad/s2").describe("Second derivative of roll_des"),
        DDPITCH_DES = Variable::real("ddpitch_des", Input, Continuous).start(0.0).unit("rad/s2").describe("Second derivative of pitch_des"),
        DDYAW_DES = Variable::real("ddyaw_des", Input, Continuous).start(0.0).unit("rad/s2").describe("Second derivative of yaw_des"),

        SATURATED = Variable::boolean("saturated", Output, Discrete).depends_on(&SATURATED_DEPENDS)
            .describe("True while a leg's force demand exceeds what it can make or its |i_v| is clamped to i_max"),
        X_EST = estimate("x_est", "m", "mm", "Estimated surge (forward kinematics of x_p[k])"),
        Y_EST = estimate("y_est", "m", "mm", "Estimated sway"),
        Z_EST = estimate("z_est", "m", "mm", "Estimated heave"),
        ROLL_EST = estimate("roll_est", "rad", "deg", "Estimated roll"),
        PITCH_EST = estimate("pitch_est", "rad", "deg", "Estimated pitch"),
        YAW_EST = estimate("yaw_est", "rad", "deg", "Estimated yaw"),

        OMEGA = law_fmu::omega(),
        ZETA = law_fmu::zeta(),
        I_MAX = law_fmu::i_max(),
        FLOW = law_fmu::flow_velocity(),
        LEAKAGE = law_fmu::leakage_compensation(),
        REFERENCE = Variable::enumeration("reference", "TaskReference", Parameter, Fixed).start_int(3)
            .describe("Source of the desired pose trajectory"),
        X_START = fixed("x_start", 0.0, "m", "mm", "Start surge of the reference (from home)"),
        Y_START = fixed("y_start", 0.0, "m", "mm", "Start sway"),
        Z_START = fixed("z_start", 0.0, "m", "mm", "Start heave"),
        ROLL_START = fixed("roll_start", 0.0, "rad", "deg", "Start roll"),
        PITCH_START = fixed("pitch_start", 0.0, "rad", "deg", "Start pitch"),
        YAW_START = fixed("yaw_start", 0.0, "rad", "deg", "Start yaw"),
        X_END = fixed("x_end", 0.0, "m", "mm", "End surge of the quintic"),
        Y_END = fixed("y_end", 0.0, "m", "mm", "End sway"),
        Z_END = fixed("z_end", 0.0, "m", "mm", "End heave"),
        ROLL_END = fixed("roll_end", 0.0, "rad", "deg", "End roll"),
        PITCH_END = fixed("pitch_end", 0.0, "rad", "deg", "End pitch"),
        YAW_END = fixed("yaw_end", 0.0, "rad", "deg", "End yaw"),
        T_START = Variable::real("t_start", Parameter, Fixed).start(0.1).unit("s").describe("Start time of the quintic or the sine"),
        DURATION = Variable::real("duration", Parameter, Fixed).start(0.5).unit("s").describe("Duration of the quintic"),
        AMPLITUDE_X = fixed("amplitude_x", 0.0, "m", "mm", "Amplitude of the surge sine"),
        AMPLITUDE_Y = fixed("amplitude_y", 0.0, "m", "mm", "Amplitude of the sway sine"),
        AMPLITUDE_Z = fixed("amplitude_z", 0.0, "m", "mm", "Amplitude of the heave sine"),
        AMPLITUDE_ROLL = fixed("amplitude_roll", 0.0, "rad", "deg", "Amplitude of the roll sine"),
        AMPLITUDE_PITCH = fixed("amplitude_pitch", 0.0, "rad", "deg", "Amplitude of the pitch sine"),
        AMPLITUDE_YAW = fixed("amplitude_yaw", 0.0, "rad", "deg", "Amplitude of the yaw sine"),
        FREQUENCY = Variable::real("frequency", Parameter, Fixed).start(1.0).unit("Hz").min(0.0).describe("Frequency of the sines"),
    }
}

/// The law's variables.
pub const LAW: law_fmu::LawVariables = law_fmu::law_variables!(V, PARAM_BASE);

/// The external reference's inputs: pose, rates, accelerations (six each).
pub const POSE_INPUTS: [[V; 6]; 3] = [
    [
        V::X_DES,
        V::Y_DES,
        V::Z_DES,
        V::ROLL_DES,
        V::PITCH_DES,
        V::YAW_DES,
    ],
    [
        V::DX_DES,
        V::DY_DES,
        V::DZ_DES,
        V::DROLL_DES,
        V::DPITCH_DES,
        V::DYAW_DES,
    ],
    [
        V::DDX_DES,
        V::DDY_DES,
        V::DDZ_DES,
        V::DDROLL_DES,
        V::DDPITCH_DES,
        V::DDYAW_DES,
    ],
];

/// The generator's per-coordinate parameters: start, end, amplitude.
pub const COORDINATE_PARAMS: [[V; 6]; 3] = [
    [
        V::X_START,
        V::Y_START,
        V::Z_START,
        V::ROLL_START,
        V::PITCH_START,
        V::YAW_START,
    ],
    [
        V::X_END,
        V::Y_END,
        V::Z_END,
        V::ROLL_END,
        V::PITCH_END,
        V::YAW_END,
    ],
    [
        V::AMPLITUDE_X,
        V::AMPLITUDE_Y,
        V::AMPLITUDE_Z,
        V::AMPLITUDE_ROLL,
        V::AMPLITUDE_PITCH,
        V::AMPLITUDE_YAW,
    ],
];

/// The estimate's outputs.
pub const ESTIMATE: [V; 6] = [
    V::X_EST,
    V::Y_EST,
    V::Z_EST,
    V::ROLL_EST,
    V::PITCH_EST,
    V::YAW_EST,
];

/// The six-element arrays, in table order after [`VARIABLES`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Array {
    /// Inputs `x_p[k]`.
    XP,
    /// Inputs `v_p[k]`.
    VP,
    /// Outputs `i_v[k]`.
    IV,
    /// Outputs `e[k]`.
    E,
    /// Outputs `x_ref[k]`.
    XRef,
    /// Outputs `F_cmd[k]`.
    FCmd,
    /// Locals `z[k]`, the error integrals.
    Z,
    /// Outputs `pose_ref[c]`: the task reference x, y, z, roll, pitch, yaw.
    PoseRef,
    /// Locals `der(z[k])`, the rates of the error integrals (Model Exchange).
    DerZ,
}

/// Value reference of element `k` (0…5) of `array`.
pub const fn vr(array: Array, k: usize) -> usize {
    VARIABLES.len() + 6 * array as usize + k
}

/// Value reference of the first model parameter.
pub const PARAM_BASE: usize = VARIABLES.len() + 9 * 6;

/// Length of the whole table ([`all`]).
pub const N_VARIABLES: usize = PARAM_BASE + <StewartParams as ParamSet>::LEN;

fn arrays() -> impl Iterator<Item = Variable> {
    let legs = [
        (
            &X_P,
            input("", "m", "mm", "Measured piston displacement of the leg"),
        ),
        (
            &V_P,
            input("", "m/s", "mm/s", "Measured piston velocity of the leg"),
        ),
    ];
    let errors = (0..6).map(|k| {
        Variable::real(E[k], Output, Continuous)
            .unit("m")
            .display_unit("mm")
            .depends_on(E_DEPENDS[k])
            .describe("Leg error x_ref − x_p")
    });
    let rest = [
        (
            &X_REF,
            Variable::real("", Output, Continuous)
                .unit("m")
                .display_unit("mm")
                .depends_on(POSE_DES)
                .describe(
                    "Desired piston displacement of the leg (inverse kinematics of the reference)",
                ),
        ),
        (
            &F_CMD,
            Variable::real("", Output, Continuous)
                .unit("N")
                .display_unit("kN")
                .depends_on(ALL_INPUTS)
                .describe("Force demand of the leg, F of eq. (15) for six legs"),
        ),
        (
            &Z,
            Variable::real("", Local, Continuous)
                .initial(Some(fmi_export::Initial::Calculated))
                .unit("m.s")
                .nominal(1e-4)
                .describe("Integral of the leg error (corrected law)"),
        ),
    ];
    // The task reference pose: x, y, z in m (display mm), roll, pitch, yaw in rad (deg).
    let pose_ref = (0..6).map(|c| {
        let (unit, display) = if c < 3 { ("m", "mm") } else { ("rad", "deg") };
        Variable::real(POSE_REF[c], Output, Continuous)
            .unit(unit)
            .display_unit(display)
            .depends_on(POSE_DES)
            .describe(
                "Task reference pose: x, y, z (m, from home), roll, pitch, yaw (rad) for index 1…6",
            )
    });
    let each =
        |(names, t): (&'static [&'static str; 6], Variable)| fmi_export::decl::elements(t, names);
    // ż_k = e_k (Model Exchange): the dependencies of e[k].
    let rates = (0..6).map(|k| {
        Variable::real(DER_Z[k], Local, Continuous)
            .unit("m")
            .display_unit("mm")
            .derivative_of(Z[k])
            .depends_on(E_DEPENDS[k])
            .describe("Rate of z[k], the leg error e[k]")
    });
    let currents = (0..6).map(|k| {
        Variable::real(I_V[k], Output, Continuous)
            .unit("A")
            .display_unit("mA")
            .depends_on(&I_V_DEPENDS[k])
            .describe("Servovalve current command of the leg (eq. 14, four-quadrant)")
    });
    legs.into_iter()
        .flat_map(each)
        .chain(currents)
        .chain(errors)
        .chain(rest.into_iter().flat_map(each))
        .chain(pose_ref)
        .chain(rates)
}

/// The whole table: the variables above, the arrays, then the model's parameters (fixed).
pub fn all() -> &'static [Variable] {
    static ALL: OnceLock<[Variable; N_VARIABLES]> = OnceLock::new();
    ALL.get_or_init(|| {
        let rows = servo_physics::param_table::declaration_rows::<StewartParams>();
        fmi_export::decl::table(
            VARIABLES,
            arrays().chain(fmi_export::decl::parameters(rows, Fixed)),
        )
    })
}
