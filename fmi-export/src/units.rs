//! The unit catalogue both FMUs draw on: SI units with their `BaseUnit` exponents and the
//! display units engineers read (bar, mm, l/min, mA, deg). A model description lists only
//! the units its variables use.

/// One `<Unit>`: SI base-unit exponents `[kg, m, s, A, K, mol, cd, rad]` (None: no
/// `BaseUnit`, as for units with fractional exponents like √Pa) and its display units
/// `(name, factor, offset)` with `display = factor·value + offset`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UnitDecl {
    pub name: &'static str,
    pub exponents: Option<[i32; 8]>,
    pub display: &'static [(&'static str, f64, f64)],
}

const RAD_TO_DEG: f64 = 180.0 / std::f64::consts::PI;

const fn u(
    name: &'static str,
    kg: i32,
    m: i32,
    s: i32,
    a: i32,
    rad: i32,
    display: &'static [(&'static str, f64, f64)],
) -> UnitDecl {
    UnitDecl {
        name,
        exponents: Some([kg, m, s, a, 0, 0, 0, rad]),
        display,
    }
}

/// Every unit a variable of this project may name.
pub static UNITS: &[UnitDecl] = &[
    // Dimensionless (fractions): a BaseUnit with every exponent 0.
    u("1", 0, 0, 0, 0, 0, &[("%", 100.0, 0.0)]),
    u("s", 0, 0, 1, 0, 0, &[("ms", 1e3, 0.0)]),
    u("m", 0, 1, 0, 0, 0, &[("mm", 1e3, 0.0)]),
    u("m/s", 0, 1, -1, 0, 0, &[("mm/s", 1e3, 0.0)]),
    u("m/s2", 0, 1, -2, 0, 0, &[]),
    u("m.s", 0, 1, 1, 0, 0, &[("mm.s", 1e3, 0.0)]),
    u("m2", 0, 2, 0, 0, 0, &[("mm2", 1e6, 0.0)]),
    u("m3", 0, 3, 0, 0, 0, &[("l", 1e3, 0.0), ("cm3", 1e6, 0.0)]),
    u("Pa", 1, -1, -2, 0, 0, &[("bar", 1e-5, 0.0)]),
    u("Pa/s", 1, -1, -3, 0, 0, &[("bar/s", 1e-5, 0.0)]),
    u("m3/s", 0, 3, -1, 0, 0, &[("l/min", 6e4, 0.0)]),
    u("m3/s2", 0, 3, -2, 0, 0, &[("l/min/s", 6e4, 0.0)]),
    u("A", 0, 0, 0, 1, 0, &[("mA", 1e3, 0.0)]),
    u("rad", 0, 0, 0, 0, 1, &[("deg", RAD_TO_DEG, 0.0)]),
    u(
        "rad/s",
        0,
        0,
        -1,
        0,
        1,
        &[
            ("deg/s", RAD_TO_DEG, 0.0),
            ("Hz", 1.0 / (2.0 * std::f64::consts::PI), 0.0),
        ],
    ),
    u("rad/s2", 0, 0, -2, 0, 1, &[("deg/s2", RAD_TO_DEG, 0.0)]),
    u("Hz", 0, 0, -1, 0, 0, &[]),
    u("1/s", 0, 0, -1, 0, 0, &[]),
    u("kg", 1, 0, 0, 0, 0, &[]),
    u("kg.m", 1, 1, 0, 0, 0, &[]),
    u("kg.m2", 1, 2, 0, 0, 0, &[]),
    u("N", 1, 1, -2, 0, 0, &[("kN", 1e-3, 0.0)]),
    u("N/m", 1, 0, -2, 0, 0, &[]),
    u("N.s/m", 1, 0, -1, 0, 0, &[]),
    u("N.m.s", 1, 2, -1, 0, 0, &[]),
    u("m3/(s.Pa)", -1, 4, 1, 0, 0, &[]),
    u("N.s/m5", 1, -4, -1, 0, 0, &[]),
    u("kg/m4", 1, -4, 0, 0, 0, &[]),
    u("m5/N", -1, 4, 2, 0, 0, &[]),
    // Orifice conductances: flow per √pressure has fractional exponents, so no BaseUnit.
    UnitDecl {
        name: "m3/(s.Pa0.5)",
        exponents: None,
        display: &[],
    },
    UnitDecl {
        name: "m3/(s.A.Pa0.5)",
        exponents: None,
        display: &[],
    },
];

/// The catalogue entry of `name`.
pub fn find(name: &str) -> Option<&'static UnitDecl> {
    UNITS.iter().find(|u| u.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_names_are_unique() {
        for (i, a) in UNITS.iter().enumerate() {
            assert!(
                UNITS[i + 1..].iter().all(|b| b.name != a.name),
                "duplicate unit {}",
                a.name
            );
        }
    }

    #[test]
    fn display_factors_convert_known_values() {
        let bar = find("Pa")
            .and_then(|u| u.display.iter().find(|d| d.0 == "bar"))
            .map(|d| d.1);
        assert!(bar.is_some_and(|f| (f * 110e5 - 110.0).abs() < 1e-12));
        let lpm = find("m3/s").and_then(|u| u.display.first()).map(|d| d.1);
        // 38 l/min is 6.3333e-4 m³/s
        assert!((lpm.unwrap_or(0.0) * 38.0 / 60_000.0 - 38.0).abs() < 1e-12);
        let deg = find("rad")
            .and_then(|u| u.display.first())
            .map(|d| d.1)
            .unwrap_or(0.0);
        assert!((deg * std::f64::consts::FRAC_PI_2 - 90.0).abs() < 1e-12);
    }

    #[test]
    fn pressure_base_unit_is_newton_per_square_metre() {
        // Pa = N/m² = kg·m⁻¹·s⁻²: N exponents minus 2 in m.
        let pa = find("Pa").and_then(|u| u.exponents);
        let n = find("N").and_then(|u| u.exponents);
        let (Some(pa), Some(n)) = (pa, n) else {
            unreachable!("catalogue lacks Pa or N")
        };
        assert_eq!(pa[0], n[0]);
        assert_eq!(pa[1], n[1] - 2);
        assert_eq!(pa[2], n[2]);
    }
}
