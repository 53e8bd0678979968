//! The controller's interface (`controller.md`, "Parameters and interface"): one
//! declaration per variable; index = value reference. The controller's model of the plant
//! follows, declared from [`servo_physics::PlantParams`]'s table (same names and defaults as
//! the plant's, fixed).

use fmi_export::{Causality::*, EnumerationType, Variability::*, Variable};
use servo_physics::{ParamSet, PlantParams};
use std::sync::OnceLock;

/// `Reference`: the source of the desired trajectory (items 1..5).
pub const REFERENCE: EnumerationType = EnumerationType {
    name: "Reference",
    description: "Source of the desired actuator trajectory",
    items: &[
        (
            "external",
            "From the inputs x_des, v_des, a_des (joint space)",
        ),
        ("hold", "Constant x_start"),
        ("step", "x_start before t_start, x_end from t_start on"),
        (
            "quintic",
            "Minimum-jerk move from x_start to x_end over duration from t_start",
        ),
        (
            "sine",
            "x_start + amplitude·sin(2π·frequency·(t − t_start)) from t_start",
        ),
    ],
};

/// `ReferenceSpace`: the coordinates of the generator's numbers (items 1..3).
pub const REFERENCE_SPACE: EnumerationType = EnumerationType {
    name: "ReferenceSpace",
    description: "Coordinates of the reference generator's numbers",
    items: &[
        ("joint", "Piston displacement x_p, m"),
        (
            "beam",
            "Beam angle phi, rad (mapped by the inverse kinematics)",
        ),
        (
            "tip",
            "Load height y = r_3·sin(phi), m (mapped by the inverse kinematics)",
        ),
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

const fn tunable(name: &'static str, start: f64, description: &'static str) -> Variable {
    Variable::real(name, Parameter, Tunable)
        .start(start)
        .describe(description)
}

const ALL_INPUTS: &[&str] = &["x_p", "v_p", "x_des", "v_des", "a_des"];

/// The current and the saturation flag: every input and the error integral z (its flow
/// velocity `v_ref + K_v·e + K_p·z`, a continuous state and so a Known in Model Exchange).
const LAW_KNOWNS: &[&str] = &["x_p", "v_p", "x_des", "v_des", "a_des", "z"];

fmi_export::variables! {
    pub static VARIABLES: [Variable]; pub enum V {
        X_P = input("x_p", "m", "mm", "Measured piston displacement"),
        V_P = input("v_p", "m/s", "mm/s", "Measured piston velocity"),
        X_DES = input("x_des", "m", "mm", "External desired piston displacement (reference = external)"),
        V_DES = Variable::real("v_des", Input, Continuous).start(0.0).unit("m/s").display_unit("mm/s")
            .describe("External desired piston velocity"),
        A_DES = Variable::real("a_des", Input, Continuous).start(0.0).unit("m/s2")
            .describe("External desired piston acceleration"),

        I_V = Variable::real("i_v", Output, Continuous).unit("A").display_unit("mA").depends_on(LAW_KNOWNS)
            .describe("Servovalve current command (eq. 14/20, four-quadrant)"),
        X_REF = Variable::real("x_ref", Output, Continuous).unit("m").display_unit("mm").depends_on(&["x_des"])
            .describe("Desired piston displacement (joint space)"),
        V_REF = Variable::real("v_ref", Output, Continuous).unit("m/s").display_unit("mm/s").depends_on(&["v_des"])
            .describe("Desired piston velocity (joint space)"),
        A_REF = Variable::real("a_ref", Output, Continuous).unit("m/s2").depends_on(&["a_des"])
            .describe("Desired piston acceleration (joint space)"),
        E = Variable::real("e", Output, Continuous).unit("m").display_unit("mm").depends_on(&["x_p", "x_des"])
            .describe("Position error x_ref − x_p"),
        F_CMD = Variable::real("F_cmd", Output, Continuous).unit("N").depends_on(ALL_INPUTS)
            .describe("Force demand F of eq. (15)/(21)"),
        SATURATED = Variable::boolean("saturated", Output, Discrete).depends_on(LAW_KNOWNS)
            .describe("True while the force demand exceeds the actuator's capability or |i_v| is clamped to i_max"),

        OMEGA = law_fmu::omega(),
        ZETA = law_fmu::zeta(),
        I_MAX = law_fmu::i_max(),
        FLOW = law_fmu::flow_velocity(),
        LEAKAGE = law_fmu::leakage_compensation(),
        REFERENCE = Variable::enumeration("reference", "Reference", Parameter, Tunable).start_int(4)
            .describe("Source of the desired trajectory"),
        SPACE = Variable::enumeration("reference_space", "ReferenceSpace", Parameter, Tunable).start_int(1)
            .describe("Coordinates of x_start, x_end, amplitude: joint (m), beam (rad) or tip (m)"),
        X_START = tunable("x_start", 0.10, "Start of the reference (m, or rad in beam space)"),
        X_END = tunable("x_end", 0.20, "End of the reference move (m, or rad in beam space)"),
        T_START = tunable("t_start", 0.1, "Start time of the move or the sine").unit("s"),
        DURATION = tunable("duration", 0.5, "Duration of the quintic move").unit("s"),
        AMPLITUDE = tunable("amplitude", 0.05, "Amplitude of the sine (m, or rad in beam space)"),
        FREQUENCY = tunable("frequency", 1.0, "Frequency of the sine").unit("Hz").min(0.0),
        Z = Variable::real("z", Local, Continuous).initial(Some(fmi_export::Initial::Calculated)).unit("m.s")
            .nominal(1e-4).describe("Integral of the position error (corrected law)"),
        DER_Z = Variable::real("der(z)", Local, Continuous).unit("m").display_unit("mm")
            .derivative_of("z").depends_on(&["x_p", "x_des"])
            .describe("The position error e, the rate of z (Model Exchange: z = ∫e dt exactly)"),
    }
}

/// The law's switching functions for its one actuator ([`LawOutput::switching`]).
///
/// [`LawOutput::switching`]: servo_physics::control::LawOutput::switching
pub const EVENT_INDICATORS: usize = 3;

/// The law's variables.
pub const LAW: law_fmu::LawVariables = law_fmu::law_variables!(V, PARAM_BASE);

/// Value reference of the first model parameter.
pub const PARAM_BASE: usize = VARIABLES.len();

/// Length of the whole table ([`all`]).
pub const N_VARIABLES: usize = PARAM_BASE + <PlantParams as ParamSet>::LEN;

/// The whole table: the variables above, then the controller's copy of every plant
/// parameter (fixed).
pub fn all() -> &'static [Variable] {
    static ALL: OnceLock<[Variable; N_VARIABLES]> = OnceLock::new();
    ALL.get_or_init(|| {
        let rows = servo_physics::param_table::declaration_rows::<PlantParams>();
        fmi_export::decl::table(VARIABLES, fmi_export::decl::parameters(rows, Fixed))
    })
}
