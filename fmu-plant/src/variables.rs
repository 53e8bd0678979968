//! The plant's interface (`plant.md`, "Interface" and "Parameters"): one declaration per
//! variable. Index in the table = value reference. The physical parameters follow the
//! explicit variables, declared from [`servo_physics::PlantParams`]'s table (the actuator's
//! parameters, then the beam's).

use fmi_export::decl::integrator;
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

/// An output computed from the states `knowns` alone (no direct feedthrough of i_v).
const fn output(
    name: &'static str,
    unit: &'static str,
    display: &'static str,
    knowns: &'static [&'static str],
    description: &'static str,
) -> Variable {
    Variable::real(name, Output, Continuous)
        .unit(unit)
        .display_unit(display)
        .describe(description)
        .depends_on(knowns)
}

/// A continuous state as an output, with its nominal size for Model Exchange integrators
/// (its own Known: in Model Exchange the output is the state).
const fn state(
    name: &'static [&'static str; 1],
    unit: &'static str,
    display: &'static str,
    nominal: f64,
    description: &'static str,
) -> Variable {
    output(name[0], unit, display, name, description).nominal(nominal)
}

/// A port pressure: the valve's current feeds through directly, with the flows and chamber
/// pressures of the port's bridge.
const fn port_output(
    name: &'static str,
    knowns: &'static [&'static str],
    description: &'static str,
) -> Variable {
    output(name, "Pa", "bar", knowns, description)
}

/// The derivative `der(x)` of state `x`, a function of the Knowns `knowns` (states and the
/// input, `plant.md` "Equations of motion").
const fn derivative(
    name: &'static str,
    of: &'static str,
    unit: &'static str,
    display: Option<&'static str>,
    knowns: &'static [&'static str],
) -> Variable {
    let v = Variable::real(name, Local, Continuous)
        .unit(unit)
        .derivative_of(of)
        .depends_on(knowns);
    match display {
        Some(d) => v.display_unit(d),
        None => v,
    }
}

const BAR_S: Option<&str> = Some("bar/s");
const LPM_S: Option<&str> = Some("l/min/s");

/// Both chambers' pressure rates: the valve's four orifices (both port solves), leakage,
/// piston flow and the chamber volumes.
const CHAMBER_KNOWNS: &[&str] = &["i_v", "x_p", "v_p", "p_1", "p_2", "Q_11", "Q_12"];

/// The number of event indicators: the two end stops, the two chambers' cavitation.
pub const EVENT_INDICATORS: usize = 4;

fmi_export::variables! {
    pub static VARIABLES: [Variable]; pub enum V {
        I_V = Variable::real("i_v", Input, Continuous).start(0.0).unit("A").display_unit("mA")
            .describe("Servovalve current (clamped to ±i_N by the valve)"),

        X_P = state(&["x_p"], "m", "mm", 1e-3, "Piston displacement, 0 = fully retracted"),
        V_P = state(&["v_p"], "m/s", "mm/s", 1e-3, "Piston velocity, positive extending"),
        P_1 = state(&["p_1"], "Pa", "bar", 1e5, "Pressure in the piston (cap) side chamber"),
        P_2 = state(&["p_2"], "Pa", "bar", 1e5, "Pressure in the rod (annulus) side chamber"),
        P_C11 = state(&["p_C11"], "Pa", "bar", 1e5, "Pressure at the middle of the supply hose"),
        P_C12 = state(&["p_C12"], "Pa", "bar", 1e5, "Pressure at the middle of the return hose"),
        Q_11 = state(&["Q_11"], "m3/s", "l/min", 1e-4, "Flow in the supply hose, towards the valve"),
        Q_12 = state(&["Q_12"], "m3/s", "l/min", 1e-4, "Flow in the return hose, towards the tank"),
        Q_S = output("Q_s", "m3/s", "l/min", &["p_C11"], "Flow from the pump into the supply hose, (p_s − p_C11)/R_11"),
        Q_T = output("Q_T", "m3/s", "l/min", &["p_C12"], "Flow from the return hose into the tank, (p_C12 − p_T)/R_12"),
        P_P = port_output("p_P", &["i_v", "p_1", "p_2", "Q_11"], "Pressure at the valve's supply port P"),
        P_R = port_output("p_R", &["i_v", "p_1", "p_2", "Q_12"], "Pressure at the valve's return port (p_T')"),
        F_P = Variable::real("F_p", Output, Continuous).unit("N").depends_on(&["p_1", "p_2"])
            .describe("Piston force A_1·p_1 − A_2·p_2 (eq. 2b)"),
        F_FR = Variable::real("F_fr", Output, Continuous).unit("N").depends_on(&["x_p", "v_p"])
            .describe("Friction force F_fr(v_p) opposing the piston (eq. 16)"),
        PHI = output("phi", "rad", "deg", &["x_p"], "Beam angle from the horizontal"),
        Y_TIP = output("y_tip", "m", "mm", &["x_p"], "Load height r_3·sin(phi)"),
        // Discrete: changes only at the events of the chambers' cavitation indicators.
        CAVITATING = Variable::boolean("cavitating", Output, Discrete).depends_on(&["p_1", "p_2"])
            .describe("True while p_1 or p_2 is below p_cavitation (air comes out of solution)"),

        K_1 = Variable::real("K_1", CalculatedParameter, Fixed).unit("m3/(s.A.Pa0.5)")
            .describe("Valve gain Q_N/(i_N·sqrt(dp_N)) (eq. 5)"),
        I_HOLD = Variable::real("i_hold", CalculatedParameter, Fixed).unit("A").display_unit("mA")
            .describe("Current that holds the piston in static equilibrium at x_0"),

        TOLERANCE_IN_USE = integrator::tolerance_in_use(),
        FIXED_STEP_ERROR = integrator::fixed_step_error(),
        SOLVER_STEPS = integrator::SOLVER_COUNTS[0],
        SOLVER_REJECTED = integrator::SOLVER_COUNTS[1],
        SOLVER_JACOBIANS = integrator::SOLVER_COUNTS[2],
        SOLVER_FACTORISATIONS = integrator::SOLVER_COUNTS[3],

        X_0 = length_param("x_0", 0.10, "Initial piston position (static equilibrium)"),
        TOLERANCE = integrator::tolerance(),
        FIXED_STEPS = integrator::fixed_steps(),

        // Model Exchange: the state derivatives, in the physics' state order (plant.md).
        DER_P_1 = derivative("der(p_1)", "p_1", "Pa/s", BAR_S, CHAMBER_KNOWNS),
        DER_P_2 = derivative("der(p_2)", "p_2", "Pa/s", BAR_S, CHAMBER_KNOWNS),
        DER_P_C11 = derivative("der(p_C11)", "p_C11", "Pa/s", BAR_S, &["p_C11", "Q_11"]),
        DER_P_C12 = derivative("der(p_C12)", "p_C12", "Pa/s", BAR_S, &["p_C12", "Q_12"]),
        DER_Q_11 = derivative("der(Q_11)", "Q_11", "m3/s2", LPM_S, &["i_v", "p_1", "p_2", "p_C11", "Q_11"]),
        DER_Q_12 = derivative("der(Q_12)", "Q_12", "m3/s2", LPM_S, &["i_v", "p_1", "p_2", "p_C12", "Q_12"]),
        DER_V_P = derivative("der(v_p)", "v_p", "m/s2", None, &["x_p", "v_p", "p_1", "p_2"]),
        DER_X_P = derivative("der(x_p)", "x_p", "m/s", Some("mm/s"), &["v_p"]),
    }
}

// integrator::report_work writes the four solver counters right after fixed_step_error.
const _: () = assert!(V::SOLVER_FACTORISATIONS as usize == V::FIXED_STEP_ERROR as usize + 4);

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
