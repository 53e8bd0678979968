//! The platform's continuous states as Model Exchange sees them (`stewart.md` "Model
//! Exchange"): the 49 states of `servo_physics::platform` in its order — each leg's six
//! hydraulic states, leg by leg, then the rigid body's position `r`, attitude quaternion `q`,
//! velocity and angular velocity — their names, and the `der(...)` declarations with the
//! Knowns each rate depends on.

use fmi_export::{names6, Causality::*, Variability::*, Variable};
use servo_physics::platform::N_STATES;

/// The legs' hose states (locals; p_1[k], p_2[k] are outputs).
pub const P_C11: [&str; 6] = names6!("p_C11");
pub const P_C12: [&str; 6] = names6!("p_C12");
pub const Q_11: [&str; 6] = names6!("Q_11");
pub const Q_12: [&str; 6] = names6!("Q_12");

/// The rigid body's position and attitude: what the legs' lengths are a function of.
pub const POSE: [&str; 7] = ["r[1]", "r[2]", "r[3]", "q[1]", "q[2]", "q[3]", "q[4]"];

/// The rigid body's 13 states: the pose and the twist (what the legs' rates depend on).
pub const BODY: [&str; 13] = [
    "r[1]", "r[2]", "r[3]", "q[1]", "q[2]", "q[3]", "q[4]", "v_x", "v_y", "v_z", "omega_x",
    "omega_y", "omega_z",
];

/// Every chamber pressure (the leg forces, the cavitation flag).
pub const CHAMBERS: [&str; 12] = [
    "p_1[1]", "p_1[2]", "p_1[3]", "p_1[4]", "p_1[5]", "p_1[6]", "p_2[1]", "p_2[2]", "p_2[3]",
    "p_2[4]", "p_2[5]", "p_2[6]",
];

/// The rigid body's accelerations: every leg force (its chambers, its friction and end stop
/// through the leg's motion) and the body's own states.
const ACCELERATION: [&str; 25] = [
    "p_1[1]", "p_1[2]", "p_1[3]", "p_1[4]", "p_1[5]", "p_1[6]", "p_2[1]", "p_2[2]", "p_2[3]",
    "p_2[4]", "p_2[5]", "p_2[6]", "r[1]", "r[2]", "r[3]", "q[1]", "q[2]", "q[3]", "q[4]", "v_x",
    "v_y", "v_z", "omega_x", "omega_y", "omega_z",
];

/// The quaternion's rate `½·q⊗ω` with the norm-restoring term: the quaternion and ω.
const QUATERNION: [&str; 7] = [
    "q[1]", "q[2]", "q[3]", "q[4]", "omega_x", "omega_y", "omega_z",
];

/// One leg's names and the Knowns of its rates (`plant.md` "Equations of motion", the leg's
/// displacement and velocity from the pose and twist).
pub struct Leg {
    /// der(p_1), der(p_2), der(p_C11), der(p_C12), der(Q_11), der(Q_12).
    pub rates: [&'static str; 6],
    /// Both chambers: the valve's current, both port solves, the leg's motion.
    pub chamber: [&'static str; 18],
    pub supply_hose: [&'static str; 2],
    pub return_hose: [&'static str; 2],
    pub supply_flow: [&'static str; 5],
    pub return_flow: [&'static str; 5],
    /// The leg's force on the platform: its chambers, friction and end stop.
    pub force: [&'static str; 15],
    /// p_1[k], p_2[k] as their own Knowns.
    pub p_1: [&'static str; 1],
    pub p_2: [&'static str; 1],
}

macro_rules! leg {
    ($k:literal) => {
        Leg {
            rates: [
                concat!("der(p_1[", $k, "])"),
                concat!("der(p_2[", $k, "])"),
                concat!("der(p_C11[", $k, "])"),
                concat!("der(p_C12[", $k, "])"),
                concat!("der(Q_11[", $k, "])"),
                concat!("der(Q_12[", $k, "])"),
            ],
            chamber: [
                concat!("i_v[", $k, "]"),
                concat!("p_1[", $k, "]"),
                concat!("p_2[", $k, "]"),
                concat!("Q_11[", $k, "]"),
                concat!("Q_12[", $k, "]"),
                "r[1]",
                "r[2]",
                "r[3]",
                "q[1]",
                "q[2]",
                "q[3]",
                "q[4]",
                "v_x",
                "v_y",
                "v_z",
                "omega_x",
                "omega_y",
                "omega_z",
            ],
            supply_hose: [concat!("p_C11[", $k, "]"), concat!("Q_11[", $k, "]")],
            return_hose: [concat!("p_C12[", $k, "]"), concat!("Q_12[", $k, "]")],
            supply_flow: [
                concat!("i_v[", $k, "]"),
                concat!("p_1[", $k, "]"),
                concat!("p_2[", $k, "]"),
                concat!("p_C11[", $k, "]"),
                concat!("Q_11[", $k, "]"),
            ],
            return_flow: [
                concat!("i_v[", $k, "]"),
                concat!("p_1[", $k, "]"),
                concat!("p_2[", $k, "]"),
                concat!("p_C12[", $k, "]"),
                concat!("Q_12[", $k, "]"),
            ],
            force: [
                concat!("p_1[", $k, "]"),
                concat!("p_2[", $k, "]"),
                "r[1]",
                "r[2]",
                "r[3]",
                "q[1]",
                "q[2]",
                "q[3]",
                "q[4]",
                "v_x",
                "v_y",
                "v_z",
                "omega_x",
                "omega_y",
                "omega_z",
            ],
            p_1: [concat!("p_1[", $k, "]")],
            p_2: [concat!("p_2[", $k, "]")],
        }
    };
}

/// The six legs.
pub static LEGS: [Leg; 6] = [
    leg!("1"),
    leg!("2"),
    leg!("3"),
    leg!("4"),
    leg!("5"),
    leg!("6"),
];

/// The rigid body's 13 derivatives: (name, unit, display unit, Knowns).
const BODY_RATES: [(&str, &str, &str, &[&str]); 13] = [
    ("der(r[1])", "m/s", "mm/s", &["v_x"]),
    ("der(r[2])", "m/s", "mm/s", &["v_y"]),
    ("der(r[3])", "m/s", "mm/s", &["v_z"]),
    ("der(q[1])", "1/s", "", &QUATERNION),
    ("der(q[2])", "1/s", "", &QUATERNION),
    ("der(q[3])", "1/s", "", &QUATERNION),
    ("der(q[4])", "1/s", "", &QUATERNION),
    ("der(v_x)", "m/s2", "", &ACCELERATION),
    ("der(v_y)", "m/s2", "", &ACCELERATION),
    ("der(v_z)", "m/s2", "", &ACCELERATION),
    ("der(omega_x)", "rad/s2", "deg/s2", &ACCELERATION),
    ("der(omega_y)", "rad/s2", "deg/s2", &ACCELERATION),
    ("der(omega_z)", "rad/s2", "deg/s2", &ACCELERATION),
];

fn rate(name: &'static str, unit: &'static str, display: &'static str) -> Variable {
    let v = Variable::real(name, Local, Continuous).unit(unit);
    if display.is_empty() {
        v
    } else {
        v.display_unit(display)
    }
}

/// The 49 `der(...)` declarations in the physics' state order (each names its state: the
/// name inside `der(...)`).
pub fn derivatives() -> impl Iterator<Item = Variable> {
    let legs = LEGS.iter().flat_map(|leg| {
        let knowns: [&'static [&'static str]; 6] = [
            &leg.chamber,
            &leg.chamber,
            &leg.supply_hose,
            &leg.return_hose,
            &leg.supply_flow,
            &leg.return_flow,
        ];
        let units = [
            ("Pa/s", "bar/s"),
            ("Pa/s", "bar/s"),
            ("Pa/s", "bar/s"),
            ("Pa/s", "bar/s"),
            ("m3/s2", "l/min/s"),
            ("m3/s2", "l/min/s"),
        ];
        (0..6).map(move |i| {
            let name = leg.rates[i];
            rate(name, units[i].0, units[i].1)
                .derivative_of(state_of(name))
                .depends_on(knowns[i])
        })
    });
    let body = BODY_RATES.iter().map(|&(name, unit, display, knowns)| {
        rate(name, unit, display)
            .derivative_of(state_of(name))
            .depends_on(knowns)
    });
    let all = legs.chain(body);
    debug_assert_eq!(LEGS.len() * 6 + BODY_RATES.len(), N_STATES);
    all
}

/// `x` of `der(x)`.
fn state_of(derivative: &'static str) -> &'static str {
    derivative
        .strip_prefix("der(")
        .and_then(|n| n.strip_suffix(')'))
        .unwrap_or(derivative)
}

/// The Knowns of the per-leg outputs in Model Exchange (their states): `x_p[k]` the pose,
/// `v_p[k]` the pose and twist, `p_1[k]`, `p_2[k]` themselves, `F_leg[k]` the leg's force.
pub fn output_knowns(name: &str) -> Option<&'static [&'static str]> {
    let (base, index) = name.strip_suffix(']')?.split_once('[')?;
    let leg = LEGS.get(index.parse::<usize>().ok()?.checked_sub(1)?)?;
    Some(match base {
        "x_p" => &POSE,
        "v_p" => &BODY,
        "p_1" => &leg.p_1,
        "p_2" => &leg.p_2,
        "F_leg" => &leg.force,
        _ => return None,
    })
}
