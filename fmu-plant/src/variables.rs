//! The plant's interface (`plant.md`, "Interface" and "Parameters"): one declaration per
//! variable. Index in the table = value reference. The physical parameters follow the
//! explicit variables, declared from [`servo_physics::PlantParams`]'s table (the actuator's
//! parameters, then the beam's).

use fmi_export::{Causality::*, Variability::*, Variable};
use servo_physics::{ParamSet, PlantParams};
use std::sync::OnceLock;

const fn length_param(name: &'static str, start: f64, description: &'static str) -> Variable {
    Variable::real(name, Parameter, Fixed)
        .start(start)
        .unit("m")
        .display_unit("mm")
        .describe(description)
}

const fn state_output(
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

/// An output that the valve's current feeds through directly (the port pressures).
const fn port_output(name: &'static str, description: &'static str) -> Variable {
    Variable::real(name, Output, Continuous)
        .unit("Pa")
        .display_unit("bar")
        .describe(description)
        .depends_on(&["i_v"])
}

fmi_export::variables! {
    pub static VARIABLES: [Variable]; pub enum V {
        I_V = Variable::real("i_v", Input, Continuous).start(0.0).unit("A").display_unit("mA")
            .describe("Servovalve current (clamped to ±i_N by the valve)"),

        X_P = state_output("x_p", "m", "mm", "Piston displacement, 0 = fully retracted"),
        V_P = state_output("v_p", "m/s", "mm/s", "Piston velocity, positive extending"),
        P_1 = state_output("p_1", "Pa", "bar", "Pressure in the piston (cap) side chamber"),
        P_2 = state_output("p_2", "Pa", "bar", "Pressure in the rod (annulus) side chamber"),
        P_C11 = state_output("p_C11", "Pa", "bar", "Pressure at the middle of the supply hose"),
        P_C12 = state_output("p_C12", "Pa", "bar", "Pressure at the middle of the return hose"),
        Q_11 = state_output("Q_11", "m3/s", "l/min", "Flow in the supply hose, towards the valve"),
        Q_12 = state_output("Q_12", "m3/s", "l/min", "Flow in the return hose, towards the tank"),
        Q_S = state_output("Q_s", "m3/s", "l/min", "Flow from the pump into the supply hose, (p_s − p_C11)/R_11"),
        Q_T = state_output("Q_T", "m3/s", "l/min", "Flow from the return hose into the tank, (p_C12 − p_T)/R_12"),
        P_P = port_output("p_P", "Pressure at the valve's supply port P"),
        P_R = port_output("p_R", "Pressure at the valve's return port (p_T')"),
        F_P = Variable::real("F_p", Output, Continuous).unit("N").depends_on(&[])
            .describe("Piston force A_1·p_1 − A_2·p_2 (eq. 2b)"),
        F_FR = Variable::real("F_fr", Output, Continuous).unit("N").depends_on(&[])
            .describe("Friction force F_fr(v_p) opposing the piston (eq. 16)"),
        PHI = state_output("phi", "rad", "deg", "Beam angle from the horizontal"),
        Y_TIP = state_output("y_tip", "m", "mm", "Load height r_3·sin(phi)"),
        CAVITATING = Variable::boolean("cavitating", Output, Discrete).depends_on(&[])
            .describe("True while p_1 or p_2 is below p_cavitation (air comes out of solution)"),

        K_1 = Variable::real("K_1", CalculatedParameter, Fixed).unit("m3/(s.A.Pa0.5)")
            .describe("Valve gain Q_N/(i_N·sqrt(dp_N)) (eq. 5)"),
        I_HOLD = Variable::real("i_hold", CalculatedParameter, Fixed).unit("A").display_unit("mA")
            .describe("Current that holds the piston in static equilibrium at x_0"),

        TOLERANCE_IN_USE = Variable::real("tolerance_in_use", CalculatedParameter, Fixed)
            .describe("Relative tolerance of the integrator: tolerance, or fmi2SetupExperiment's tolerance when the master gives a smaller one"),

        X_0 = length_param("x_0", 0.10, "Initial piston position (static equilibrium)"),
        TOLERANCE = Variable::real("tolerance", Parameter, Fixed).start(1e-6).min(1e-12).max(1e-2)
            .describe("Relative tolerance of the integrator inside fmi2DoStep"),
    }
}

/// Value reference of the first physical parameter.
pub const PARAM_BASE: usize = VARIABLES.len();

/// Length of the whole table ([`all`]).
pub const N_VARIABLES: usize = PARAM_BASE + <PlantParams as ParamSet>::LEN;

/// The whole table: the variables above, then every plant parameter (fixed).
pub fn all() -> &'static [Variable] {
    static ALL: OnceLock<[Variable; N_VARIABLES]> = OnceLock::new();
    ALL.get_or_init(|| {
        let rows = servo_physics::param_table::declaration_rows::<PlantParams>();
        let params = fmi_export::decl::parameters(rows, Fixed);
        fmi_export::decl::table(VARIABLES, params)
    })
}
