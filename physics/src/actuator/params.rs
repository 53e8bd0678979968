//! The hydraulic actuator's parameters (`plant.md` "Parameters": supply, cylinder, chambers,
//! hoses, servovalve, friction, end stops), under the spec's names. One set serves the
//! 1-dof servo's cylinder and each leg of the Stewart platform; the controllers carry their
//! own copy as their model of it.

use crate::param_table::{refuse, ParamError};

/// Every parameter of the actuator, SI units, absolute pressures.
#[allow(non_snake_case)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActuatorParams {
    /// Supply pressure, Pa.
    pub p_s: f64,
    /// Tank (return) pressure, Pa.
    pub p_T: f64,
    /// Piston (cap) side area, m² (paper-notes.md 1: swapped back from the print).
    pub A_1: f64,
    /// Rod (annulus) side area, m².
    pub A_2: f64,
    /// Cylinder stroke, m.
    pub stroke: f64,
    /// Dead volume of chamber 1 at x_p = 0, m³.
    pub V_01: f64,
    /// Dead volume of chamber 2 at x_p = stroke, m³.
    pub V_02: f64,
    /// Oil bulk modulus, Pa.
    pub beta: f64,
    /// Volume fraction of entrained air at atmospheric pressure, 1 (0: the paper's constant
    /// beta; `plant.md` "Entrained air and cavitation").
    pub air_fraction: f64,
    /// Absolute chamber pressure below which `cavitating` is raised, Pa.
    pub p_cavitation: f64,
    /// Internal (cross-piston) leakage coefficient, m³/(s·Pa).
    pub C_pin: f64,
    /// Supply hose resistance, N·s/m⁵.
    pub R_11: f64,
    /// Return hose resistance, N·s/m⁵.
    pub R_12: f64,
    /// Supply hose inertance, kg/m⁴.
    pub I_11: f64,
    /// Return hose inertance, kg/m⁴.
    pub I_12: f64,
    /// Supply hose capacitance, m⁵/N.
    pub C_11: f64,
    /// Return hose capacitance, m⁵/N.
    pub C_12: f64,
    /// Valve rated flow, m³/s.
    pub Q_N: f64,
    /// Valve rated pressure drop per land, Pa.
    pub dp_N: f64,
    /// Valve rated current, A.
    pub i_N: f64,
    /// Leakage conductance of a closed orifice, m³/(s·√Pa).
    pub K_0: f64,
    /// Regularisation pressure of the orifice root, Pa.
    pub dp_reg: f64,
    /// Coulomb friction force, N.
    pub F_c: f64,
    /// Static (breakaway) friction force, N.
    pub F_s: f64,
    /// Stribeck velocity, m/s.
    pub v_s: f64,
    /// Viscous friction coefficient, N·s/m.
    pub sigma: f64,
    /// Velocity of the tanh smoothing of the friction sign, m/s.
    pub v_th: f64,
    /// End-stop stiffness, N/m.
    pub k_stop: f64,
    /// End-stop damping, N·s/m.
    pub c_stop: f64,
}

impl Default for ActuatorParams {
    fn default() -> Self {
        ActuatorParams {
            p_s: 110e5,
            p_T: 1e5,
            A_1: 6.41e-4,
            A_2: 2.56e-4,
            stroke: 0.30,
            V_01: 2e-5,
            V_02: 2e-5,
            beta: 1.4e9,
            air_fraction: 1e-4,
            p_cavitation: 0.3e5,
            C_pin: 1e-13,
            R_11: 6.57e8,
            R_12: 6.57e8,
            I_11: 3.75e7,
            I_12: 3.75e7,
            C_11: 1.072e-12,
            C_12: 1.072e-12,
            Q_N: 38.0 / 60_000.0,
            dp_N: 35e5,
            i_N: 0.015,
            K_0: 1.0e-9,
            dp_reg: 1e4,
            F_c: 50.0,
            F_s: 80.0,
            v_s: 0.01,
            sigma: 300.0,
            v_th: 1e-3,
            k_stop: 1e8,
            c_stop: 1e5,
        }
    }
}

crate::param_fields! {
    /// Every actuator parameter, in `plant.md`'s order.
    pub const ACTUATOR_FIELDS: ActuatorParams {
        p_s: "Pa", Some("bar"), "Supply pressure";
        p_T: "Pa", Some("bar"), "Tank pressure";
        A_1: "m2", Some("mm2"), "Piston (cap) side area";
        A_2: "m2", Some("mm2"), "Rod (annulus) side area";
        stroke: "m", Some("mm"), "Cylinder stroke";
        V_01: "m3", Some("l"), "Dead volume of chamber 1 at x_p = 0";
        V_02: "m3", Some("l"), "Dead volume of chamber 2 at x_p = stroke";
        beta: "Pa", Some("bar"), "Oil bulk modulus";
        air_fraction: "1", Some("%"), "Volume fraction of entrained air at atmospheric pressure (0: constant beta)";
        p_cavitation: "Pa", Some("bar"), "Absolute chamber pressure below which cavitating is raised";
        C_pin: "m3/(s.Pa)", None, "Internal leakage coefficient of the piston";
        R_11: "N.s/m5", None, "Supply hose resistance";
        R_12: "N.s/m5", None, "Return hose resistance";
        I_11: "kg/m4", None, "Supply hose inertance";
        I_12: "kg/m4", None, "Return hose inertance";
        C_11: "m5/N", None, "Supply hose capacitance";
        C_12: "m5/N", None, "Return hose capacitance";
        Q_N: "m3/s", Some("l/min"), "Valve rated flow";
        dp_N: "Pa", Some("bar"), "Valve rated pressure drop per land";
        i_N: "A", Some("mA"), "Valve rated current";
        K_0: "m3/(s.Pa0.5)", None, "Leakage conductance of a closed orifice";
        dp_reg: "Pa", Some("bar"), "Regularisation pressure of the orifice root";
        F_c: "N", None, "Coulomb friction force";
        F_s: "N", None, "Static (breakaway) friction force";
        v_s: "m/s", Some("mm/s"), "Stribeck velocity";
        sigma: "N.s/m", None, "Viscous friction coefficient";
        v_th: "m/s", Some("mm/s"), "Velocity of the tanh smoothing of the friction sign";
        k_stop: "N/m", None, "End-stop stiffness";
        c_stop: "N.s/m", None, "End-stop damping";
    }
}

impl ActuatorParams {
    /// Valve gain from the data sheet, `K_1 = Q_N / (i_N·√dp_N)` (plant.md, eq. 5), m³/(s·A·√Pa).
    pub fn k_1(&self) -> f64 {
        self.Q_N / (self.i_N * self.dp_N.sqrt())
    }

    /// Parameters that must be strictly positive: areas, stroke, volumes, bulk modulus, hose
    /// R/I/C, valve rating, regularisation, and the Stribeck and tanh velocities (divisors).
    pub const POSITIVE: [&'static str; 18] = [
        "A_1", "A_2", "stroke", "V_01", "V_02", "beta", "R_11", "R_12", "I_11", "I_12", "C_11",
        "C_12", "Q_N", "dp_N", "i_N", "dp_reg", "v_s", "v_th",
    ];

    /// Parameters that must not be negative: leakages, friction and end-stop coefficients,
    /// the (absolute) tank pressure, the air fraction and the cavitation threshold.
    pub const NON_NEGATIVE: [&'static str; 10] = [
        "p_T",
        "air_fraction",
        "p_cavitation",
        "K_0",
        "C_pin",
        "F_c",
        "F_s",
        "sigma",
        "k_stop",
        "c_stop",
    ];

    /// Checks the parameters against what the model needs: everything finite;
    /// [`Self::POSITIVE`] > 0; [`Self::NON_NEGATIVE`] ≥ 0; `air_fraction < 1`; `p_s > p_T`.
    pub fn validate(&self) -> Result<(), ParamError> {
        crate::param_table::check_ranges(
            self,
            ACTUATOR_FIELDS,
            &Self::POSITIVE,
            &Self::NON_NEGATIVE,
        )?;
        if self.air_fraction >= 1.0 {
            return refuse(
                "air_fraction",
                format!(
                    "is a volume fraction of the oil at p_atm and must be < 1, is {}",
                    self.air_fraction
                ),
            );
        }
        if self.p_s <= self.p_T {
            return refuse(
                "p_s",
                format!(
                    "supply pressure {} Pa must exceed the tank pressure p_T = {} Pa",
                    self.p_s, self.p_T
                ),
            );
        }
        Ok(())
    }

    /// Checks a piston position: finite and within `[0, stroke]`; `name` is the parameter
    /// that holds it (`x_0`).
    pub fn validate_position(&self, name: &'static str, x: f64) -> Result<(), ParamError> {
        if x.is_finite() && (0.0..=self.stroke).contains(&x) {
            Ok(())
        } else {
            refuse(
                name,
                format!("must lie in [0, stroke] = [0, {}] m, is {x}", self.stroke),
            )
        }
    }
}
