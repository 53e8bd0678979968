//! The plant parameters as a table: name, unit, display unit and description of every field
//! of [`PlantParams`], with its accessors. Both FMUs declare their parameters from this one
//! table (the controller carries its own copy of the plant model), so names, units and
//! defaults cannot drift apart.

use crate::params::PlantParams;

/// One parameter of `plant.md`.
#[derive(Clone, Copy, Debug)]
pub struct ParamField {
    pub name: &'static str,
    pub unit: &'static str,
    pub display_unit: Option<&'static str>,
    pub description: &'static str,
    pub get: fn(&PlantParams) -> f64,
    pub set: fn(&mut PlantParams, f64),
}

impl ParamField {
    /// The default value (`PlantParams::default()`).
    pub fn default_value(&self) -> f64 {
        (self.get)(&PlantParams::default())
    }
}

macro_rules! fields {
    ($($field:ident : $unit:literal, $display:expr, $description:literal;)*) => {
        /// Every plant parameter, in `plant.md`'s order.
        pub static FIELDS: &[ParamField] = &[$(
            ParamField {
                name: stringify!($field),
                unit: $unit,
                display_unit: $display,
                description: $description,
                get: |p| p.$field,
                set: |p, v| p.$field = v,
            }
        ),*];
    };
}

fields! {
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
    r_1: "m", Some("mm"), "Hinge A to rod eye C, along the beam";
    r_2: "m", Some("mm"), "Rod eye C below the beam axis";
    r_3: "m", Some("mm"), "Hinge A to the load";
    L_0: "m", Some("mm"), "Cylinder pin-to-pin length at x_p = 0";
    J_beam: "kg.m2", None, "Beam inertia about A";
    J_cyl: "kg.m2", None, "Cylinder inertia about B";
    m_load: "kg", None, "Load mass at r_3";
    m_p: "kg", None, "Piston mass";
    beam_moment: "kg.m", None, "First mass moment of the beam about A";
    cyl_moment: "kg.m", None, "First mass moment of the cylinder about B";
    b_pin: "N.m.s", None, "Viscous friction of the pin joints";
    F_c: "N", None, "Coulomb friction force";
    F_s: "N", None, "Static (breakaway) friction force";
    v_s: "m/s", Some("mm/s"), "Stribeck velocity";
    sigma: "N.s/m", None, "Viscous friction coefficient";
    v_th: "m/s", Some("mm/s"), "Velocity of the tanh smoothing of the friction sign";
    k_stop: "N/m", None, "End-stop stiffness";
    c_stop: "N.s/m", None, "End-stop damping";
    g: "m/s2", None, "Gravity";
}

/// The parameters read from `value(i)`, the value of `FIELDS[i]`.
pub fn params_from(value: impl Fn(usize) -> f64) -> PlantParams {
    let mut p = PlantParams::default();
    for (i, f) in FIELDS.iter().enumerate() {
        (f.set)(&mut p, value(i));
    }
    p
}

/// Checks `value` for the parameter `FIELDS[index]` against `current`: refused (with the
/// parameter's name and the rule) when the set with it fails [`PlantParams::validate`] for
/// that very parameter. `Ok` for an index that is not a parameter.
pub fn check_field(current: &PlantParams, index: usize, value: f64) -> Result<(), String> {
    let Some(field) = FIELDS.get(index) else { return Ok(()) };
    let mut p = *current;
    (field.set)(&mut p, value);
    match p.validate() {
        Err(e) if e.name == field.name => Err(e.to_string()),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_field_is_listed_once_and_accessors_match_names() {
        // Setting each field to a distinct value and reading all back shows that no two
        // entries share an accessor.
        let p = params_from(|i| 1000.0 + i as f64);
        for (i, f) in FIELDS.iter().enumerate() {
            assert_eq!((f.get)(&p), 1000.0 + i as f64, "{}", f.name);
        }
        assert_eq!(FIELDS.len(), 41);
        let debug = format!("{:?}", PlantParams::default());
        for f in FIELDS {
            assert!(debug.contains(&format!("{}: ", f.name)), "{} is not a field", f.name);
        }
        // The struct has exactly as many fields as the table.
        assert_eq!(debug.matches(": ").count(), FIELDS.len());
    }

    #[test]
    fn check_field_names_the_refused_parameter() {
        let p = PlantParams::default();
        let a_1 = FIELDS.iter().position(|f| f.name == "A_1").unwrap();
        let err = check_field(&p, a_1, -1.0).unwrap_err();
        assert!(err.contains("A_1"), "{err}");
        assert!(check_field(&p, a_1, 7e-4).is_ok());
        assert!(check_field(&p, FIELDS.len(), -1.0).is_ok());
    }
}
