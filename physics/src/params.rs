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
