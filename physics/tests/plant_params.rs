//! Parameter validation: every refused class names the parameter.

use servo_physics::params::ParamError;
use servo_physics::{BeamParams, ParamSet, PlantParams};

/// Set a parameter by its spec name (written out here, independent of `PlantParams::named`);
/// false for an unknown name.
fn set(p: &mut PlantParams, name: &str, v: f64) -> bool {
    match name {
        "p_s" => p.actuator.p_s = v,
        "p_T" => p.actuator.p_T = v,
        "A_1" => p.actuator.A_1 = v,
        "A_2" => p.actuator.A_2 = v,
        "stroke" => p.actuator.stroke = v,
        "V_01" => p.actuator.V_01 = v,
        "V_02" => p.actuator.V_02 = v,
        "beta" => p.actuator.beta = v,
        "air_fraction" => p.actuator.air_fraction = v,
        "p_cavitation" => p.actuator.p_cavitation = v,
        "C_pin" => p.actuator.C_pin = v,
        "R_11" => p.actuator.R_11 = v,
        "R_12" => p.actuator.R_12 = v,
        "I_11" => p.actuator.I_11 = v,
        "I_12" => p.actuator.I_12 = v,
        "C_11" => p.actuator.C_11 = v,
        "C_12" => p.actuator.C_12 = v,
        "Q_N" => p.actuator.Q_N = v,
        "dp_N" => p.actuator.dp_N = v,
        "i_N" => p.actuator.i_N = v,
        "K_0" => p.actuator.K_0 = v,
        "dp_reg" => p.actuator.dp_reg = v,
        "r_1" => p.beam.r_1 = v,
        "r_2" => p.beam.r_2 = v,
        "r_3" => p.beam.r_3 = v,
        "L_0" => p.beam.L_0 = v,
        "J_beam" => p.beam.J_beam = v,
        "J_cyl" => p.beam.J_cyl = v,
        "m_load" => p.beam.m_load = v,
        "m_p" => p.beam.m_p = v,
        "beam_moment" => p.beam.beam_moment = v,
        "cyl_moment" => p.beam.cyl_moment = v,
        "b_pin" => p.beam.b_pin = v,
        "F_c" => p.actuator.F_c = v,
        "F_s" => p.actuator.F_s = v,
        "v_s" => p.actuator.v_s = v,
        "sigma" => p.actuator.sigma = v,
        "v_th" => p.actuator.v_th = v,
        "k_stop" => p.actuator.k_stop = v,
        "c_stop" => p.actuator.c_stop = v,
        "g" => p.beam.g = v,
        _ => return false,
    }
    true
}

/// The 1-dof FMU's parameters in declaration order: the actuator's, then the beam's.
const ALL: [&str; 41] = [
    "p_s",
    "p_T",
    "A_1",
    "A_2",
    "stroke",
    "V_01",
    "V_02",
    "beta",
    "air_fraction",
    "p_cavitation",
    "C_pin",
    "R_11",
    "R_12",
    "I_11",
    "I_12",
    "C_11",
    "C_12",
    "Q_N",
    "dp_N",
    "i_N",
    "K_0",
    "dp_reg",
    "F_c",
    "F_s",
    "v_s",
    "sigma",
    "v_th",
    "k_stop",
    "c_stop",
    "r_1",
    "r_2",
    "r_3",
    "L_0",
    "J_beam",
    "J_cyl",
    "m_load",
    "m_p",
    "beam_moment",
    "cyl_moment",
    "b_pin",
    "g",
];

const POSITIVE: [&str; 21] = [
    "A_1", "A_2", "stroke", "V_01", "V_02", "beta", "R_11", "R_12", "I_11", "I_12", "C_11", "C_12",
    "Q_N", "dp_N", "i_N", "dp_reg", "r_1", "L_0", "m_p", "v_s", "v_th",
];

const NON_NEGATIVE: [&str; 15] = [
    "p_T",
    "air_fraction",
    "p_cavitation",
    "K_0",
    "C_pin",
    "F_c",
    "F_s",
    "sigma",
    "b_pin",
    "k_stop",
    "c_stop",
    "J_beam",
    "J_cyl",
    "m_load",
    "r_3",
];

/// The error for one modified parameter (a default error named "ACCEPTED" if it passed).
fn refused(name: &str, v: f64) -> ParamError {
    let mut p = PlantParams::default();
    assert!(set(&mut p, name, v), "unknown parameter {name}");
    p.validate().err().unwrap_or(ParamError {
        name: "ACCEPTED",
        reason: format!("{name} = {v}"),
    })
}

#[test]
fn defaults_are_valid() {
    assert_eq!(PlantParams::default().validate(), Ok(()));
}

#[test]
fn the_table_lists_every_parameter_under_its_name() {
    let p = PlantParams::default();
    assert_eq!(PlantParams::LEN, ALL.len());
    for (j, name) in ALL.iter().enumerate() {
        assert_eq!(PlantParams::meta(j).name, *name);
        let v = p.get(j);
        let mut q = p;
        assert!(set(&mut q, name, v + 1.0));
        assert_eq!(q.get(j), v + 1.0, "{name}");
        let mut r = p;
        r.set(j, v + 2.0);
        let mut s = p;
        assert!(set(&mut s, name, v + 2.0));
        assert_eq!(r, s, "{name}");
    }
}

#[test]
fn non_finite_values_are_refused_by_name() {
    for name in ALL {
        for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let e = refused(name, v);
            assert_eq!(e.name, name);
            assert!(
                e.to_string().contains(name) && e.to_string().contains("finite"),
                "{e}"
            );
        }
    }
}

#[test]
fn non_positive_values_are_refused_where_required() {
    for name in POSITIVE {
        for v in [0.0, -1.0] {
            assert_eq!(refused(name, v).name, name, "{name} = {v}");
        }
    }
}

#[test]
fn negative_values_are_refused_where_required() {
    for name in NON_NEGATIVE {
        assert_eq!(refused(name, -1e-20).name, name, "{name}");
        let mut p = PlantParams::default();
        assert!(set(&mut p, name, 0.0));
        // p_T = 0 (vacuum tank) and every other zero of this class is admissible.
        assert_eq!(p.validate(), Ok(()), "{name} = 0");
    }
}

#[test]
fn either_sign_allowed_where_physical() {
    for name in ["r_2", "beam_moment", "cyl_moment", "g"] {
        for v in [-0.01, 0.0, 0.02] {
            let mut p = PlantParams::default();
            assert!(set(&mut p, name, v));
            assert_eq!(p.validate(), Ok(()), "{name} = {v}");
        }
    }
}

#[test]
fn the_air_fraction_is_a_fraction() {
    for v in [1.0, 2.5] {
        let e = refused("air_fraction", v);
        assert_eq!(e.name, "air_fraction");
        assert!(e.to_string().contains("< 1"), "{e}");
    }
    let mut p = PlantParams::default();
    assert!(set(&mut p, "air_fraction", 0.05));
    assert_eq!(p.validate(), Ok(()));
}

#[test]
fn supply_must_exceed_tank() {
    assert_eq!(refused("p_s", 1e5).name, "p_s");
    assert_eq!(refused("p_T", 200e5).name, "p_s");
}

#[test]
fn mechanism_must_assemble_over_the_stroke() {
    // The beam is horizontal at mid-stroke by construction; the ends must stay within
    // |b| − |c| < L < |b| + |c|. A 3 m stroke passes |b| + |c| ≈ 3.41 m at its top.
    let e = refused("stroke", 3.0);
    assert_eq!(e.name, "stroke");
    assert!(e.to_string().contains("assembled"), "{e}");
    // A short lever r_1 = 0.1: |b| − |c| ≈ 0.658 m > L_0 = 0.55 m at the bottom.
    assert_eq!(refused("r_1", 0.1).name, "stroke");
    let mut p = PlantParams {
        beam: BeamParams {
            r_1: 0.2,
            ..Default::default()
        },
        ..Default::default()
    }; // |b| − |c| ≈ 0.59 m > 0.55 m: still refused
    assert!(p.validate().is_err());
    p.beam.r_1 = 0.5; // ≈ 0.40 m: fine
    assert_eq!(p.validate(), Ok(()));
    p.beam.L_0 = 2.2; // moves B down with it: still assembles
    assert_eq!(p.validate(), Ok(()));
}

#[test]
fn x_0_within_the_stroke() {
    let p = PlantParams::default();
    for x in [0.0, 0.1, 0.3] {
        assert_eq!(p.validate_x0(x), Ok(()));
    }
    for x in [-1e-12, 0.3000001, f64::NAN, f64::INFINITY] {
        let e = p.validate_x0(x).err().map(|e| e.name);
        assert_eq!(e, Some("x_0"), "{x}");
    }
}
