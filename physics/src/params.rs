//! The plant's physical parameters (`plant.md`, "Parameters"), under the spec's names.
//!
//! The controller carries its own copy of this struct (its model of the plant).

/// Every physical parameter of `plant.md`, SI units, absolute pressures.
#[allow(non_snake_case)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantParams {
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
    /// Beam: hinge A to rod eye C, along the beam, m.
    pub r_1: f64,
    /// Beam: rod eye C below the beam axis, m.
    pub r_2: f64,
    /// Beam: hinge A to the load, m.
    pub r_3: f64,
    /// Cylinder pin-to-pin length at x_p = 0, m.
    pub L_0: f64,
    /// Beam inertia about A (I_b + m_b·a_b²), kg·m².
    pub J_beam: f64,
    /// Cylinder inertia about B, kg·m².
    pub J_cyl: f64,
    /// Load mass at r_3, kg.
    pub m_load: f64,
    /// Piston mass, kg.
    pub m_p: f64,
    /// Beam first mass moment about A (m_b·a_b), kg·m.
    pub beam_moment: f64,
    /// Cylinder first mass moment about B, kg·m.
    pub cyl_moment: f64,
    /// Viscous friction of the pin joints, N·m·s.
    pub b_pin: f64,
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
    /// Gravity, m/s².
    pub g: f64,
}

impl Default for PlantParams {
    fn default() -> Self {
        PlantParams {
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
            r_1: 1.04,
            r_2: 0.08,
            r_3: 1.64,
            L_0: 0.55,
            J_beam: 11.93,
            J_cyl: 61.15,
            m_load: 60.0,
            m_p: 5.0,
            beam_moment: 10.91,
            cyl_moment: 0.0,
            b_pin: 1.44e-7,
            F_c: 50.0,
            F_s: 80.0,
            v_s: 0.01,
            sigma: 300.0,
            v_th: 1e-3,
            k_stop: 1e8,
            c_stop: 1e5,
            g: 9.81,
        }
    }
}

impl PlantParams {
    /// Valve gain from the data sheet, `K_1 = Q_N / (i_N·√dp_N)` (plant.md, eq. 5), m³/(s·A·√Pa).
    pub fn k_1(&self) -> f64 {
        self.Q_N / (self.i_N * self.dp_N.sqrt())
    }
}

/// A refused parameter value (`PlantParams::validate`): which parameter, and why.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ParamError {
    /// The parameter's `plant.md` name.
    pub name: &'static str,
    /// What is wrong with its value.
    pub reason: String,
}

impl std::fmt::Display for ParamError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "parameter `{}`: {}", self.name, self.reason)
    }
}

impl std::error::Error for ParamError {}

fn refuse(name: &'static str, reason: String) -> Result<(), ParamError> {
    Err(ParamError { name, reason })
}

impl PlantParams {
    /// Every parameter with its `plant.md` name, in declaration order.
    pub fn named(&self) -> [(&'static str, f64); 41] {
        [
            ("p_s", self.p_s),
            ("p_T", self.p_T),
            ("A_1", self.A_1),
            ("A_2", self.A_2),
            ("stroke", self.stroke),
            ("V_01", self.V_01),
            ("V_02", self.V_02),
            ("beta", self.beta),
            ("air_fraction", self.air_fraction),
            ("p_cavitation", self.p_cavitation),
            ("C_pin", self.C_pin),
            ("R_11", self.R_11),
            ("R_12", self.R_12),
            ("I_11", self.I_11),
            ("I_12", self.I_12),
            ("C_11", self.C_11),
            ("C_12", self.C_12),
            ("Q_N", self.Q_N),
            ("dp_N", self.dp_N),
            ("i_N", self.i_N),
            ("K_0", self.K_0),
            ("dp_reg", self.dp_reg),
            ("r_1", self.r_1),
            ("r_2", self.r_2),
            ("r_3", self.r_3),
            ("L_0", self.L_0),
            ("J_beam", self.J_beam),
            ("J_cyl", self.J_cyl),
            ("m_load", self.m_load),
            ("m_p", self.m_p),
            ("beam_moment", self.beam_moment),
            ("cyl_moment", self.cyl_moment),
            ("b_pin", self.b_pin),
            ("F_c", self.F_c),
            ("F_s", self.F_s),
            ("v_s", self.v_s),
            ("sigma", self.sigma),
            ("v_th", self.v_th),
            ("k_stop", self.k_stop),
            ("c_stop", self.c_stop),
            ("g", self.g),
        ]
    }

    /// Parameters that must be strictly positive: areas, stroke, volumes, bulk modulus, hose
    /// R/I/C, valve rating, regularisation, mechanism lengths r_1 and L_0, piston mass (keeps
    /// M > 0), and the Stribeck and tanh velocities (divisors).
    pub const POSITIVE: [&'static str; 21] = [
        "A_1", "A_2", "stroke", "V_01", "V_02", "beta", "R_11", "R_12", "I_11", "I_12", "C_11",
        "C_12", "Q_N", "dp_N", "i_N", "dp_reg", "r_1", "L_0", "m_p", "v_s", "v_th",
    ];

    /// Parameters that must not be negative: leakages, friction and end-stop coefficients,
    /// inertias and masses, the load lever r_3, the (absolute) tank pressure, the air
    /// fraction and the cavitation threshold (absolute pressures).
    pub const NON_NEGATIVE: [&'static str; 15] = [
        "p_T", "air_fraction", "p_cavitation", "K_0", "C_pin", "F_c", "F_s", "sigma", "b_pin", "k_stop", "c_stop", "J_beam",
        "J_cyl", "m_load", "r_3",
    ];

    /// Check the parameters against what the model needs (`plant.md` "Parameters"):
    /// everything finite; [`Self::POSITIVE`] > 0; [`Self::NON_NEGATIVE`] ≥ 0; `air_fraction < 1`;
    /// `p_s > p_T`; and
    /// the mechanism assemblable over the whole stroke (`|cos α| < 1` at x_p = 0 and at
    /// x_p = stroke in the law of cosines of `plant.md`; cos α is monotone in x_p; it always
    /// assembles at mid-stroke, so a failure is reported against `stroke`).
    /// r_2, beam_moment, cyl_moment and g may have either sign.
    pub fn validate(&self) -> Result<(), ParamError> {
        let named = self.named();
        for (name, v) in named {
            if !v.is_finite() {
                return refuse(name, format!("must be finite, is {v}"));
            }
        }
        let value = |n: &str| named.iter().find(|(m, _)| *m == n).map_or(f64::NAN, |(_, v)| *v);
        for name in Self::POSITIVE {
            let v = value(name);
            if v <= 0.0 {
                return refuse(name, format!("must be > 0, is {v}"));
            }
        }
        for name in Self::NON_NEGATIVE {
            let v = value(name);
            if v < 0.0 {
                return refuse(name, format!("must be >= 0, is {v}"));
            }
        }
        if self.air_fraction >= 1.0 {
            return refuse(
                "air_fraction",
                format!("is a volume fraction of the oil at p_atm and must be < 1, is {}", self.air_fraction),
            );
        }
        if self.p_s <= self.p_T {
            return refuse(
                "p_s",
                format!("supply pressure {} Pa must exceed the tank pressure p_T = {} Pa", self.p_s, self.p_T),
            );
        }
        // Law of cosines of plant.md with b = (r_1, −r_2 − (L_0 + stroke/2)), c = (r_1, −r_2).
        let b_y = -self.r_2 - (self.L_0 + 0.5 * self.stroke);
        let bb = self.r_1 * self.r_1 + b_y * b_y;
        let cc = self.r_1 * self.r_1 + self.r_2 * self.r_2;
        let two_bc = 2.0 * (bb * cc).sqrt();
        let lim = 1.0 - 1e-9;
        for (end, l) in [("x_p = 0", self.L_0), ("x_p = stroke", self.L_0 + self.stroke)] {
            let u = (bb + cc - l * l) / two_bc;
            if u.abs() >= lim {
                return refuse(
                    "stroke",
                    format!(
                        "the mechanism cannot be assembled at {end}: pin-to-pin length {l} m \
                         outside (|b| - |c|, |b| + |c|) = ({}, {}) m (stroke too long for \
                         r_1, r_2, L_0)",
                        bb.sqrt() - cc.sqrt(),
                        bb.sqrt() + cc.sqrt()
                    ),
                );
            }
        }
        Ok(())
    }

    /// Check an initial piston position: finite and within `[0, stroke]` (`plant.md`
    /// "Initialisation").
    pub fn validate_x0(&self, x_0: f64) -> Result<(), ParamError> {
        if x_0.is_finite() && (0.0..=self.stroke).contains(&x_0) {
            Ok(())
        } else {
            refuse("x_0", format!("must lie in [0, stroke] = [0, {}] m, is {x_0}", self.stroke))
        }
    }
}
