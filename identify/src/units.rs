//! Units accepted in CSV headers: SI and the display units of the FMUs (bar, l/min, mA,
//! mm/s, …), each converted to SI by one factor.

/// The physical quantity a column holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    Time,
    Pressure,
    Flow,
    Current,
    Velocity,
    Force,
    Length,
}

impl Quantity {
    /// `(unit, factor to SI)` pairs; the first is the SI unit.
    fn table(self) -> &'static [(&'static str, f64)] {
        match self {
            Quantity::Time => &[("s", 1.0), ("ms", 1e-3)],
            Quantity::Pressure => &[
                ("Pa", 1.0),
                ("kPa", 1e3),
                ("MPa", 1e6),
                ("bar", 1e5),
                ("mbar", 1e2),
                ("psi", 6_894.757_293_168_361),
            ],
            Quantity::Flow => &[
                ("m3/s", 1.0),
                ("m^3/s", 1.0),
                ("l/min", 1e-3 / 60.0),
                ("L/min", 1e-3 / 60.0),
                ("l/s", 1e-3),
                ("L/s", 1e-3),
                ("cm3/s", 1e-6),
            ],
            Quantity::Current => &[("A", 1.0), ("mA", 1e-3)],
            Quantity::Velocity => &[("m/s", 1.0), ("mm/s", 1e-3), ("cm/s", 1e-2)],
            Quantity::Force => &[("N", 1.0), ("kN", 1e3)],
            Quantity::Length => &[("m", 1.0), ("mm", 1e-3), ("cm", 1e-2)],
        }
    }

    /// The SI unit, as written in a header.
    pub fn si(self) -> &'static str {
        self.table().first().map_or("", |(u, _)| u)
    }

    /// Every accepted spelling.
    pub fn accepted(self) -> Vec<&'static str> {
        self.table().iter().map(|(u, _)| *u).collect()
    }

    /// The factor that converts a value in `unit` to SI; `None` for a unit this quantity does
    /// not accept (the caller names the file and column).
    pub fn factor(self, unit: &str) -> Option<f64> {
        self.table()
            .iter()
            .find(|(u, _)| *u == unit.trim())
            .map(|(_, f)| *f)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn display_units_convert_to_si() {
        assert_eq!(Quantity::Pressure.factor("bar"), Some(1e5));
        assert!((Quantity::Flow.factor("l/min").unwrap() * 60_000.0 - 1.0).abs() < 1e-15);
        assert_eq!(Quantity::Current.factor(" mA "), Some(1e-3));
        assert_eq!(Quantity::Velocity.factor("mm/s"), Some(1e-3));
        assert_eq!(Quantity::Pressure.factor("atm"), None);
        assert!(Quantity::Pressure.accepted().contains(&"bar"));
    }
}
